// The selection panel: the selected obstacle's, target's or start's numbers, editable, with
// their errors.
import { state } from '../state.js';
import { $ } from '../util.js';
import { pick } from '../arena.js';
import { arena } from '../views.js';
import { commit, updateHistoryButtons } from '../history.js';
import { polygonProblem } from '../polygon.js';
import { setNote } from '../note.js';

// An obstacle's id (the codec's default when it has none: "obstacle-k").
const idOf = (o, k) => (o && o.id) || `obstacle-${k}`;
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

// The selection after an edit that keeps every index (a move, a field, a drag): still on its
// object, with that object's id; cleared when it is gone.
export function validateSelection() {
  const s = state.selection;
  if (s && !pick(state.scenario, s)) { state.selection = null; return; }
  if (s && s.kind === 'obstacle') s.id = idOf(state.scenario.obstacles[s.index], s.index);
  if (s && s.vertex !== undefined && !(pick(state.scenario, s).vertices || [])[s.vertex]) s.vertex = undefined;
}
// The selection across an undo or redo from scenario `before` to `after`: the same object, an
// obstacle by its id, else (a start, or an obstacle whose id the step changed) by lining the two
// lists up (a step adds, removes or changes one item, or loads another scenario); null when the
// object is not in `after`.
export function followSelection(before, after) {
  const s = state.selection;
  if (!s || s.kind === 'target') return;
  const list = (sc) => (s.kind === 'obstacle' ? sc.obstacles : sc.starts) || [];
  const a = list(before), b = list(after);
  let k = -1;
  if (s.kind === 'obstacle') k = b.findIndex((o, j) => idOf(o, j) === s.id && o.id !== undefined);
  if (k < 0) k = alignedIndex(a, b, s.index);
  state.selection = k < 0 ? null : { ...s, index: k };
  if (k >= 0 && (a[s.index].vertices || []).length !== (b[k].vertices || []).length) state.selection.vertex = undefined;
}
// Where item i of list a stands in list b, b being a with one run of items changed: the common
// head and tail keep their items; an item in between is the same only where the lengths agree.
function alignedIndex(a, b, i) {
  let head = 0;
  while (head < a.length && head < b.length && same(a[head], b[head])) head++;
  let tail = 0;
  while (tail < a.length - head && tail < b.length - head && same(a[a.length - 1 - tail], b[b.length - 1 - tail])) tail++;
  if (i < head) return i;
  if (i >= a.length - tail) return i + b.length - a.length;
  return a.length === b.length ? i : -1;
}
export function select(sel) {
  state.selection = sel;
  validateSelection();
  updateHistoryButtons();
  arena.render(); renderSelection();
}
function numInput(value, onSet, label, attrs = {}) {
  const i = document.createElement('input');
  i.type = 'number'; i.step = attrs.step || 'any'; i.value = String(value);
  i.setAttribute('aria-label', label);
  if (attrs.min !== undefined) i.min = attrs.min;
  i.addEventListener('change', () => {
    const v = Number(i.value);
    if (i.value.trim() === '' || !Number.isFinite(v)) { i.value = String(value); return; }
    onSet(v);
  });
  return i;
}
function propRow(parent, label, inputs) {
  const row = document.createElement('div');
  row.className = 'prop';
  const s = document.createElement('span'); s.textContent = label; row.appendChild(s);
  for (const i of inputs) row.appendChild(i);
  if (inputs.length === 1) inputs[0].style.gridColumn = '2 / 4';
  parent.appendChild(row);
}
export function renderSelection() {
  const box = $('selection');
  box.innerHTML = '';
  const sc = state.scenario, sel = state.selection;
  const obj = sc && pick(sc, sel);
  if (!obj) { box.innerHTML = '<p class="hint">Click an obstacle, the target or a start; drag to move, drag a handle to resize.</p>'; return; }
  const set = (path, v) => commit((s) => { const o = pick(s, sel); path(o, v); });
  // a vertex typed in: refused, with the reason, where the polygon would not be convex
  const setVertex = (j, k, x) => {
    const vs = obj.vertices.map((v) => [...v]);
    vs[j][k] = x;
    const why = polygonProblem(vs);
    setNote(why ? `vertex ${j + 1} was not changed: ${why}` : '');
    if (why) renderSelection(); else set((o) => { o.vertices = vs; });
  };
  const errorsFor = (prefix) => state.errors.filter((e) => (e.pointer || '').startsWith(prefix));
  let prefix = '';
  if (sel.kind === 'obstacle') {
    prefix = `/obstacles/${sel.index}`;
    const h = document.createElement('p'); h.className = 'hint'; h.textContent = `obstacle ${sel.index} (${obj.shape})`; box.appendChild(h);
    const idIn = document.createElement('input'); idIn.type = 'text'; idIn.value = obj.id || ''; idIn.setAttribute('aria-label', 'obstacle id');
    idIn.addEventListener('change', () => set((o, v) => { o.id = v; }, idIn.value));
    propRow(box, 'id', [idIn]);
    if (obj.shape === 'box') {
      propRow(box, 'lower', obj.lower.map((v, k) => numInput(v, (x) => set((o) => { o.lower[k] = x; }), `lower x${k + 1}`)));
      propRow(box, 'upper', obj.upper.map((v, k) => numInput(v, (x) => set((o) => { o.upper[k] = x; }), `upper x${k + 1}`)));
    } else if (obj.shape === 'ball') {
      propRow(box, 'center', obj.center.map((v, k) => numInput(v, (x) => set((o) => { o.center[k] = x; }), `center x${k + 1}`)));
      propRow(box, 'radius', [numInput(obj.radius, (x) => set((o) => { o.radius = x; }), 'radius')]);
    } else if (obj.shape === 'polygon') {
      obj.vertices.forEach((vx, j) => {
        propRow(box, `vertex ${j + 1}`, vx.map((v, k) => numInput(v, (x) => setVertex(j, k, x), `vertex ${j + 1} x${k + 1}`)));
        if (sel.vertex === j) box.lastChild.classList.add('on');
      });
      const h2 = document.createElement('p'); h2.className = 'hint';
      h2.textContent = 'drag a vertex to move it, an edge\'s middle to add one; Alt+click, right-click or Delete on a selected vertex removes it';
      box.appendChild(h2);
    }
  } else if (sel.kind === 'target') {
    prefix = '/target';
    propRow(box, 'lower', obj.lower.map((v, k) => numInput(v, (x) => set((o) => { o.lower[k] = x; }), `target lower x${k + 1}`)));
    propRow(box, 'upper', obj.upper.map((v, k) => numInput(v, (x) => set((o) => { o.upper[k] = x; }), `target upper x${k + 1}`)));
  } else if (sel.kind === 'start') {
    prefix = `/starts/${sel.index}`;
    const h = document.createElement('p'); h.className = 'hint'; h.textContent = `start T${sel.index + 1} (full model state)`; box.appendChild(h);
    const names = state.scenario.model && state.scenario.model.kind && state.scenario.model.kind.startsWith('omni') ? ['x', 'y', 'θ'] : [];
    obj.forEach((v, k) => propRow(box, names[k] || `x${k + 1}`, [numInput(v, (x) => set((o) => { o[k] = x; }), `start T${sel.index + 1} ${names[k] || 'x' + (k + 1)}`)]));
  }
  const errs = errorsFor(prefix);
  const run = sel.kind === 'start' && state.result ? state.result.runs[sel.index] : null;
  if (run && run.pointer) errs.push({ pointer: run.pointer, message: run.reason });
  if (errs.length) {
    const e = document.createElement('div'); e.className = 'field-error'; e.setAttribute('role', 'alert');
    e.textContent = errs.map((x) => `${x.pointer}: ${x.message}`).join('\n'); box.appendChild(e);
  }
}
