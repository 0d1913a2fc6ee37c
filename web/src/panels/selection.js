// The selection panel: the selected obstacle's, target's or start's numbers, editable, with
// their errors.
import { state } from '../state.js';
import { $ } from '../util.js';
import { pick } from '../arena.js';
import { arena } from '../views.js';
import { commit, updateHistoryButtons } from '../history.js';

export function validateSelection() {
  const s = state.selection;
  if (s && !pick(state.scenario, s)) state.selection = null;
}
export function select(sel) {
  state.selection = sel;
  arena.selection = sel;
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
      obj.vertices.forEach((vx, j) => propRow(box, `vertex ${j}`, vx.map((v, k) => numInput(v, (x) => set((o) => { o.vertices[j][k] = x; }), `vertex ${j} x${k + 1}`))));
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
