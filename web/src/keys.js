// Keyboard shortcuts: undo and redo, Delete, Space to play, arrows to scrub, Esc, tool keys; the
// polygon tool's Enter (finish), Escape (cancel) and Backspace (take the last vertex back); the
// arena's view: + and - zoom about its middle, F fits; M maximises the views pane or restores it;
// [ and ] step the iteration inspector (the Iterations tab).
import { state, tMax } from './state.js';
import { redo, undo } from './history.js';
import { select } from './panels/selection.js';
import { setTime, togglePlay } from './playback.js';
import { deleteSelection, setTool } from './tools.js';
import { arena } from './views.js';
import { maximised, setMaximised } from './pane.js';
import { stepIteration } from './panels/iterations.js';

function isTyping(e) {
  const t = e.target;
  return t && (t.tagName === 'INPUT' && t.type !== 'range' && t.type !== 'checkbox' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable);
}
export function wireKeys() {
  document.addEventListener('keydown', (e) => {
    const mod = e.ctrlKey || e.metaKey;
    if (mod && (e.key === 'z' || e.key === 'Z')) { if (isTyping(e)) return; e.preventDefault(); if (e.shiftKey) redo(); else undo(); return; }
    if (mod && (e.key === 'y' || e.key === 'Y')) { if (isTyping(e)) return; e.preventDefault(); redo(); return; }
    if (isTyping(e) || mod || e.altKey) return;
    const onSlider = e.target && e.target.type === 'range' && e.target.id !== 'time';
    if (e.key === 'Enter' && arena.draft && arena.draft.length) { e.preventDefault(); arena.closeDraft(); return; }
    if ((e.key === 'Delete' || e.key === 'Backspace') && arena.dropDraftVertex()) { e.preventDefault(); return; }
    if (e.key === 'Delete' || e.key === 'Backspace') { if (state.selection) { e.preventDefault(); deleteSelection(); } return; }
    // Space plays / pauses everywhere but on a button that Space would press (tabs and the play button excepted)
    if (e.key === ' ' && !(e.target && e.target.tagName === 'BUTTON' && e.target.getAttribute('role') !== 'tab' && e.target.id !== 'btn-play')) {
      e.preventDefault(); togglePlay(); return;
    }
    if ((e.key === 'ArrowLeft' || e.key === 'ArrowRight') && !onSlider && e.target.id !== 'time') {
      e.preventDefault();
      const tm = tMax() || 1;
      const d = (e.shiftKey ? tm / 1000 : tm / 100) * (e.key === 'ArrowLeft' ? -1 : 1);
      setTime(state.time + d); return;
    }
    if (e.key === 'Escape') { if (!arena.cancelDraft()) { setTool('select'); select(null); } return; }
    if (e.key === 'f' && e.target.tagName !== 'INPUT') { arena.fitView(); return; }
    if (e.key === 'm' && e.target.tagName !== 'INPUT') { setMaximised(!maximised()); return; }
    if ((e.key === '+' || e.key === '=' || e.key === '-') && e.target.tagName !== 'INPUT') { arena.zoomBy(e.key === '-' ? 1 / 1.25 : 1.25); return; }
    if ((e.key === '[' || e.key === ']') && state.tab === 'iterations') { e.preventDefault(); stepIteration(e.key === '[' ? -1 : 1); return; }
    const toolKeys = { b: 'box', d: 'disc', p: 'polygon', s: 'start', t: 'target' };
    if (toolKeys[e.key] && e.target.tagName !== 'INPUT') setTool(toolKeys[e.key]);
  });
}
