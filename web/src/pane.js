// The views pane (the tabs and what they show): maximised over the arena with a toggle, or made
// taller or shorter by dragging its top edge (or ↑ ↓ on it). The views follow their containers'
// sizes (ResizeObserver), so the plots and the 3D renderer are redrawn at the new size.
import { $ } from './util.js';

const MIN_PANE = 160, MIN_ARENA = 160, STEP = 24;

function paneHeight() { return document.querySelector('.bottom').getBoundingClientRect().height; }

// The tallest the pane may be: what leaves the arena room.
function maxPane() {
  const fixed = document.querySelector('.toolbar').offsetHeight + document.querySelector('.scrubber').offsetHeight;
  return Math.max(MIN_PANE, window.innerHeight - fixed - MIN_ARENA);
}
// The edge's value for assistive technology: the pane's height within its range, in pixels.
function announce(px) {
  const edge = $('pane-edge');
  edge.setAttribute('aria-valuemin', String(MIN_PANE));
  edge.setAttribute('aria-valuemax', String(Math.round(maxPane())));
  edge.setAttribute('aria-valuenow', String(Math.round(px)));
}
// The pane `h` CSS pixels tall, within its range.
function setPaneHeight(h) {
  const px = Math.round(Math.max(MIN_PANE, Math.min(maxPane(), h)));
  document.body.style.gridTemplateRows = `auto minmax(0, 1fr) ${px}px auto`;
  announce(px);
}

export function setMaximised(on) {
  document.body.classList.toggle('pane-max', on);
  $('btn-maximise').setAttribute('aria-pressed', String(on));
  $('btn-maximise').textContent = on ? 'Restore' : 'Maximise';
}
export const maximised = () => document.body.classList.contains('pane-max');

export function wirePane() {
  $('btn-maximise').addEventListener('click', () => setMaximised(!maximised()));
  const edge = $('pane-edge');
  announce(paneHeight());
  edge.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    edge.setPointerCapture(e.pointerId);
    const y0 = e.clientY, h0 = paneHeight();
    const move = (m) => setPaneHeight(h0 + y0 - m.clientY);
    const up = () => { edge.removeEventListener('pointermove', move); edge.removeEventListener('pointerup', up); };
    edge.addEventListener('pointermove', move);
    edge.addEventListener('pointerup', up);
  });
  edge.addEventListener('keydown', (e) => {
    if (e.key !== 'ArrowUp' && e.key !== 'ArrowDown') return;
    e.preventDefault(); e.stopPropagation();
    setPaneHeight(paneHeight() + (e.key === 'ArrowUp' ? STEP : -STEP));
  });
}
