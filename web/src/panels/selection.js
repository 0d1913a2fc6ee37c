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
// The panel is drawn again whenever a result arrives (the selection's errors are drawn in it),
// and it may be while the user types in one of its fields. The same panel is not rebuilt: the
// field keeps its text, its caret and its focus. A panel that changed is rebuilt without
// committing what was typed (a field removed while focused reports a change; it is ignored).
// The field of the same label gets the focus back when the panel shows the same object, and the
// typed text unless an edit (a drag, an undo) changed that field's value meanwhile. A field
// commits on Enter, on leaving it and on a change, when its text is not the value it was drawn
// with (a text put back is no change to the browser). A field's own commit on Enter ends the
// typing: the panel drawn after it has no focus.
let committing = null, rebuilding = false;
function onCommit(input, fn) {
  let queued = false;
  const run = () => {
    queued = false;
    committing = input;
    try { fn(); } finally { committing = null; }
  };
  const done = (e) => {
    if (queued || rebuilding || !input.isConnected || input.value === input.dataset.drawn) return;
    // The focus is leaving the field (Tab, a click elsewhere): committed once it has moved, so
    // that the panel drawn after the commit gives the focus to the field it moved to (a commit
    // during the move removed that field before it could take the focus).
    if (e.type !== 'keydown' && document.activeElement !== input) { queued = true; setTimeout(run, 0); return; }
    run();
  };
  input.addEventListener('change', done);
  input.addEventListener('blur', done);
  input.addEventListener('keydown', (e) => { if (e.key === 'Enter') done(e); });
}
function typing(box) {
  const a = document.activeElement;
  if (!a || a.tagName !== 'INPUT' || a === committing || !box.contains(a)) return null;
  return { label: a.getAttribute('aria-label'), text: a.value, drawn: a.dataset.drawn, sel: box.dataset.sel };
}
function keepTyping(box, t, sel) {
  if (!t || t.sel !== sel) return;
  const i = [...box.querySelectorAll('input')].find((e) => e.getAttribute('aria-label') === t.label);
  if (!i) return;
  if (t.text !== t.drawn && i.dataset.drawn === t.drawn) i.value = t.text;  // not when an edit (a drag, an undo) changed it
  i.focus();
}
function numInput(value, onSet, label, attrs = {}) {
  const i = document.createElement('input');
  i.type = 'number'; i.step = attrs.step || 'any'; i.value = i.dataset.drawn = String(value);
  i.setAttribute('aria-label', label);
  if (attrs.min !== undefined) i.min = attrs.min;
  onCommit(i, () => {
    const v = Number(i.value);
    if (i.value.trim() === '' || !Number.isFinite(v) || v === value) { i.value = String(value); return; }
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
// `force`: rebuilt even when it would read the same (a refused edit puts the drawn values back).
export function renderSelection(force = false) {
  const box = $('selection');
  const sc = state.scenario, sel = state.selection, key = JSON.stringify(sel);
  const next = document.createElement('div');
  const obj = sc && pick(sc, sel);
  if (obj) fillSelection(next, sel, obj);
  else next.innerHTML = '<p class="hint">Click an obstacle, the target or a start; drag to move, drag a handle to resize.</p>';
  // the fields' drawn values are in their data-drawn attributes, so the markup says it all
  const drawn = key + next.innerHTML;
  if (!force && box.dataset.drawn === drawn) return;
  const typed = typing(box);
  rebuilding = true;
  try { box.replaceChildren(...next.childNodes); } finally { rebuilding = false; }
  box.dataset.drawn = drawn; box.dataset.sel = key;
  keepTyping(box, typed, key);
}
function fillSelection(box, sel, obj) {
  const set = (path, v) => commit((s) => { const o = pick(s, sel); path(o, v); });
  // a vertex typed in: refused, with the reason, where the polygon would not be convex
  const setVertex = (j, k, x) => {
    const vs = obj.vertices.map((v) => [...v]);
    vs[j][k] = x;
    const why = polygonProblem(vs);
    setNote(why ? `vertex ${j + 1} was not changed: ${why}` : '');
    if (why) renderSelection(true); else set((o) => { o.vertices = vs; });
  };
  const errorsFor = (prefix) => state.errors.filter((e) => (e.pointer || '').startsWith(prefix));
  let prefix = '';
  if (sel.kind === 'obstacle') {
    prefix = `/obstacles/${sel.index}`;
    const h = document.createElement('p'); h.className = 'hint'; h.textContent = `obstacle ${sel.index} (${obj.shape})`; box.appendChild(h);
    const idIn = document.createElement('input'); idIn.type = 'text'; idIn.value = idIn.dataset.drawn = obj.id || ''; idIn.setAttribute('aria-label', 'obstacle id');
    onCommit(idIn, () => set((o, v) => { o.id = v; }, idIn.value));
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
