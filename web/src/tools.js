// The toolbar's arena tools: select, add a box, a disc or a start, move the target; snapping;
// deleting the selection.
import { state } from './state.js';
import { $ } from './util.js';
import { round } from './arena.js';
import { arena } from './views.js';
import { commit } from './history.js';
import { select } from './panels/selection.js';

export function setTool(tool) {
  arena.tool = tool;
  document.querySelectorAll('[data-tool]').forEach((b) => b.setAttribute('aria-pressed', String(b.dataset.tool === tool)));
  $('arena').style.cursor = tool === 'select' ? '' : 'crosshair';
}
export function snapValue(v) {
  if (!$('snap').checked) return round(v);
  const s = Number($('snap-step').value);
  return round(Math.round(v / s) * s);
}
function uniqueId(prefix) {
  const ids = new Set((state.scenario.obstacles || []).map((o) => o.id));
  let k = 1;
  while (ids.has(`${prefix}-${k}`)) k++;
  return `${prefix}-${k}`;
}
export function addAt(tool, p) {
  const sc = state.scenario;
  if (tool === 'box') {
    const id = uniqueId('box');
    commit((s) => { s.obstacles = s.obstacles || []; s.obstacles.push({ id, shape: 'box', lower: [round(p[0] - 0.25), round(p[1] - 0.25)], upper: [round(p[0] + 0.25), round(p[1] + 0.25)] }); });
    select({ kind: 'obstacle', index: sc.obstacles.length - 1 });
  } else if (tool === 'disc') {
    const id = uniqueId('disc');
    commit((s) => { s.obstacles = s.obstacles || []; s.obstacles.push({ id, shape: 'ball', center: [p[0], p[1]], radius: 0.3 }); });
    select({ kind: 'obstacle', index: sc.obstacles.length - 1 });
  } else if (tool === 'start') {
    const n = sc.starts.length ? sc.starts[0].length : 2;
    commit((s) => { const st = [p[0], p[1]]; while (st.length < n) st.push(0); s.starts.push(st); });
    select({ kind: 'start', index: sc.starts.length - 1 });
  } else if (tool === 'target') {
    commit((s) => {
      const w = s.target.upper[0] - s.target.lower[0], h = s.target.upper[1] - s.target.lower[1];
      s.target.lower = [round(p[0] - w / 2), round(p[1] - h / 2), ...s.target.lower.slice(2)];
      s.target.upper = [round(p[0] + w / 2), round(p[1] + h / 2), ...s.target.upper.slice(2)];
      delete s.target.eta;
    });
    select({ kind: 'target' });
  }
  setTool('select');
}
export function deleteSelection() {
  const sel = state.selection;
  if (!sel || sel.kind === 'target') return;
  commit((s) => { if (sel.kind === 'obstacle') s.obstacles.splice(sel.index, 1); else s.starts.splice(sel.index, 1); });
  select(null);
}
