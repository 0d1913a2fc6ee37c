// The server's errors next to their fields: a parameter's row, the arena (obstacles, starts,
// target) or the general list under the parameters.
import { state } from './state.js';
import { $, setTextWithLinks } from './util.js';
import { arena } from './views.js';
import { renderSelection } from './panels/selection.js';
import { applyFix, openGroupOf, paramLabel } from './panels/parameters.js';

export function markPointer(pointer) {
  const m = pointer.match(/^\/(obstacles|starts)\/(\d+)/);
  if (m) (m[1] === 'obstacles' ? arena.highlight.obstacles : arena.highlight.starts).add(Number(m[2]));
}
export function showErrors(errors) {
  state.errors = errors;
  document.querySelectorAll('.has-error').forEach((e) => e.classList.remove('has-error'));
  document.querySelectorAll('[data-error-for]').forEach((e) => { e.textContent = ''; });
  arena.highlight = { obstacles: new Set(), starts: new Set() };
  const general = [], arenaMsgs = [];
  for (const e of errors) {
    const p = e.pointer || '';
    const text = (p ? p + ': ' : '') + e.message;
    const pm = p.match(/^\/params\/([^/]+)(?:\/([^/]+))?/);
    if (pm) {
      const slot = document.querySelector(`[data-error-for="/params/${pm[1]}/${pm[2] || ''}"]`);
      if (slot) {
        const msg = document.createElement('span'); msg.className = 'msg'; setTextWithLinks(msg, e.message);
        slot.appendChild(msg);
        if (typeof e.fix === 'number') {
          const b = document.createElement('button');
          b.type = 'button'; b.className = 'fix';
          b.textContent = `set ${paramLabel(p)} = ${e.fix}`;
          b.addEventListener('click', () => applyFix(p, e.fix));
          slot.appendChild(document.createTextNode(' '));
          slot.appendChild(b);
        }
        const row = slot.closest('.prow');
        if (row) row.classList.add('has-error');
        openGroupOf(slot);
        continue;
      }
      general.push(text); continue;
    }
    const om = p.match(/^\/(obstacles|starts)\/(\d+)/);
    if (om) { markPointer(p); arenaMsgs.push(text); continue; }
    if (/^\/(target|state_space|obstacles|starts)/.test(p)) { arenaMsgs.push(text); continue; }
    general.push(text);
  }
  setTextWithLinks($('general-errors'), general.join('\n'));
  const ae = $('arena-error');
  ae.hidden = arenaMsgs.length === 0;
  setTextWithLinks(ae, arenaMsgs.join(' · '));
  renderSelection();
}
