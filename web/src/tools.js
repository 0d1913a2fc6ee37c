// The toolbar's arena tools: select, add a box, a disc, a polygon or a start, move the target;
// snapping; deleting the selection (or the selected vertex of a polygon).
import { state } from './state.js';
import { $ } from './util.js';
import { round } from './arena.js';
import { placeShift } from './bounds.js';
import { polygonProblem } from './polygon.js';
import { arena } from './views.js';
import { setNote } from './note.js';
import { commit } from './history.js';
import { select } from './panels/selection.js';

export function setTool(tool) {
  arena.setTool(tool);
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
function addObstacle(o) {
  commit((s) => { s.obstacles = s.obstacles || []; s.obstacles.push(o); });
  select({ kind: 'obstacle', index: state.scenario.obstacles.length - 1 });
}
// A box of half-sizes [hx, hy] centred at p, moved to lie inside the state space.
function centredBox(p, [hx, hy]) {
  const [lo, up] = [[p[0] - hx, p[1] - hy], [p[0] + hx, p[1] + hy]];
  const sh = placeShift(state.scenario, lo, up);
  return [[lo[0] + sh[0], lo[1] + sh[1]].map(round), [up[0] + sh[0], up[1] + sh[1]].map(round)];
}
export function addAt(tool, p) {
  const sc = state.scenario;
  if (tool === 'box') {
    const [lower, upper] = centredBox(p, [0.25, 0.25]);
    addObstacle({ id: uniqueId('box'), shape: 'box', lower, upper });
  } else if (tool === 'disc') {
    const [lower] = centredBox(p, [0.3, 0.3]);
    addObstacle({ id: uniqueId('disc'), shape: 'ball', center: [round(lower[0] + 0.3), round(lower[1] + 0.3)], radius: 0.3 });
  } else if (tool === 'start') {
    const n = sc.starts.length ? sc.starts[0].length : 2;
    commit((s) => { const st = [p[0], p[1]]; while (st.length < n) st.push(0); s.starts.push(st); });
    select({ kind: 'start', index: sc.starts.length - 1 });
  } else if (tool === 'target') {
    commit((s) => {
      const [lower, upper] = centredBox(p, [0, 1].map((k) => (s.target.upper[k] - s.target.lower[k]) / 2));
      s.target.lower = [...lower, ...s.target.lower.slice(2)];
      s.target.upper = [...upper, ...s.target.upper.slice(2)];
      delete s.target.eta;
    });
    select({ kind: 'target' });
  }
  setTool('select');
}
// The polygon tool's finished polygon (convex: the arena refuses any other).
export function addPolygon(vertices) {
  addObstacle({ id: uniqueId('polygon'), shape: 'polygon', vertices });
  setTool('select');
}
// Removes vertex j of the polygon `sel` selects, keeping at least three.
export function deleteVertex(sel, j) {
  const o = sel && sel.kind === 'obstacle' && state.scenario.obstacles[sel.index];
  if (!o || o.shape !== 'polygon') return;
  const vs = o.vertices.filter((_, k) => k !== j);
  const why = polygonProblem(vs);
  if (why) { setNote(`vertex ${j + 1} was not deleted: ${why}`); return; }
  commit((s) => { s.obstacles[sel.index].vertices = vs; });
  select({ ...sel, vertex: undefined });
}
export function deleteSelection() {
  const sel = state.selection;
  if (!sel || sel.kind === 'target') return;
  if (sel.vertex !== undefined) { deleteVertex(sel, sel.vertex); return; }
  commit((s) => { if (sel.kind === 'obstacle') s.obstacles.splice(sel.index, 1); else s.starts.splice(sel.index, 1); });
  select(null);
}
