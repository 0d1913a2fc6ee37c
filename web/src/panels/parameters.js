// The parameters panel: a collapsible group per section of params.js, a row per parameter
// (slider, number, reset to default), each with its error slot.
import { PARAM_GROUPS, toSlider, fromSlider, defaultOf, sliderMax } from '../params.js';
import { state } from '../state.js';
import { $ } from '../util.js';
import { beginEdit, commit, endEdit, liveEdit, markEdit } from '../history.js';

function paramValue(group, f) {
  const g = state.scenario && state.scenario.params && state.scenario.params[group];
  return g && g[f.name] !== undefined ? g[f.name] : defaultOf(f, state.scenario);
}
function setParam(group, name, v, live) {
  const m = (s) => { s.params = s.params || {}; s.params[group] = s.params[group] || {}; s.params[group][name] = v; };
  if (live) { beginEdit(); liveEdit(m); } else if (state.editBase) { m(state.scenario); endEdit(); markEdit(); } else commit(m);
}
// Which groups are open: the reader's last choice in this browser, else OPEN_BY_DEFAULT, so that
// the selection and the runs stay in view below them on a laptop screen.
const OPEN_BY_DEFAULT = new Set(['funnel', 'controller']);
const GROUPS_KEY = 'funnelras.param-groups.v1';
function openGroups() {
  try { const v = JSON.parse(localStorage.getItem(GROUPS_KEY)); if (Array.isArray(v)) return new Set(v); } catch { /* below */ }
  return OPEN_BY_DEFAULT;
}
function keepOpenGroups() {
  const open = [...document.querySelectorAll('#params details.pgroup[open]')].map((d) => d.dataset.group);
  try { localStorage.setItem(GROUPS_KEY, JSON.stringify(open)); } catch { /* storage full or disabled */ }
}
export function buildParams() {
  const root = $('params');
  root.innerHTML = '';
  const open = openGroups();
  for (const g of PARAM_GROUPS) {
    const sec = document.createElement('details');
    sec.className = 'pgroup';
    sec.dataset.group = g.group;
    sec.open = open.has(g.group);
    sec.addEventListener('toggle', keepOpenGroups);
    const h = document.createElement('summary'); h.textContent = g.title;
    const mark = document.createElement('span'); mark.className = 'pgroup-changed'; h.appendChild(mark);
    sec.appendChild(h);
    for (const f of g.fields) {
      const row = document.createElement('div');
      row.className = 'prow';
      row.dataset.param = `${g.group}.${f.name}`;
      const id = `p-${g.group}-${f.name}`;
      const defText = f.defText || f.def;
      const tip = `${g.group}.${f.name}: ${f.help}${f.unit ? ` [${f.unit}]` : ''}; default ${defText}`;
      row.title = tip;
      row.dataset.tip = tip;
      const lab = document.createElement('label'); lab.htmlFor = id; lab.textContent = f.label; row.appendChild(lab);
      if (f.options) {
        const s = document.createElement('select'); s.id = id; s.title = tip;
        for (const o of f.options) { const op = document.createElement('option'); op.value = op.textContent = o; s.appendChild(op); }
        s.addEventListener('change', () => setParam(g.group, f.name, s.value, false));
        s.style.gridColumn = '2 / 4';
        row.appendChild(s);
      } else {
        const r = document.createElement('input');
        r.type = 'range'; r.min = 0; r.max = 1000; r.step = 1;
        r.setAttribute('aria-label', `${f.label} slider`); r.title = tip;
        const dl = document.createElement('datalist'); dl.id = id + '-def';
        const op = document.createElement('option'); op.value = toSlider(f, f.def); dl.appendChild(op);
        r.setAttribute('list', dl.id);
        const n = document.createElement('input');
        n.type = 'number'; n.id = id; n.step = f.integer ? 1 : 'any'; n.title = tip;
        n.setAttribute('aria-describedby', id + '-err');
        r.addEventListener('input', () => { const v = fromSlider(f, Number(r.value)); n.value = v; setParam(g.group, f.name, v, true); });
        r.addEventListener('change', () => { if (state.editBase) { endEdit(); } });
        n.addEventListener('change', () => {
          const v = Number(n.value);
          if (n.value.trim() === '' || Number.isNaN(v)) { n.value = paramValue(g.group, f); return; }
          setParam(g.group, f.name, v, false);
        });
        row.appendChild(r); row.appendChild(n); row.appendChild(dl);
      }
      const d = document.createElement('button');
      d.type = 'button'; d.className = 'default'; d.textContent = '↺';
      d.title = `reset to the default ${defText}`; d.setAttribute('aria-label', `reset ${f.label} to default ${defText}`);
      d.addEventListener('click', () => commit((s) => { if (s.params && s.params[g.group]) { delete s.params[g.group][f.name]; if (!Object.keys(s.params[g.group]).length) delete s.params[g.group]; } }));
      row.appendChild(d);
      const err = document.createElement('div');
      err.className = 'field-error'; err.id = id + '-err'; err.dataset.errorFor = `/params/${g.group}/${f.name}`;
      err.setAttribute('role', 'alert');
      row.appendChild(err);
      sec.appendChild(row);
    }
    const gerr = document.createElement('div'); gerr.className = 'field-error'; gerr.dataset.errorFor = `/params/${g.group}/`;
    sec.appendChild(gerr);
    root.appendChild(sec);
  }
}
export function renderParams() {
  for (const g of PARAM_GROUPS) for (const f of g.fields) {
    const row = document.querySelector(`[data-param="${g.group}.${f.name}"]`);
    const v = paramValue(g.group, f);
    const n = row.querySelector(`#p-${g.group}-${f.name}`);
    if (document.activeElement !== n) n.value = v;
    const r = row.querySelector('input[type=range]');
    if (r && document.activeElement !== r) r.value = toSlider(f, Number(v));
    if (r) {
      // the arena's bound, when it is what stops the slider, in the row's words
      const bound = f.arena && sliderMax(f) < f.max
        ? `; this arena stops it at ${sliderMax(f)}: it must stay below ${Number(f.arena.below.toPrecision(4))}, because ${f.arena.why} (${f.arena.see})` : '';
      r.title = row.dataset.tip + bound;
      r.dataset.max = String(sliderMax(f));
    }
    const def = defaultOf(f, state.scenario);
    const op = row.querySelector('datalist option');
    if (op) op.value = toSlider(f, def);
    row.classList.toggle('is-default', v === def);
    row.classList.toggle('changed', v !== def);
  }
  // a group says how many of its values differ from their defaults, so a closed one hides none
  for (const sec of document.querySelectorAll('#params details.pgroup')) {
    const n = sec.querySelectorAll('.prow.changed').length;
    sec.querySelector('.pgroup-changed').textContent = n ? ` · ${n} changed` : '';
  }
}
// A refusal's fix (the server's errors[].fix) for the parameter at `pointer`, as one undoable edit.
export function applyFix(pointer, value) {
  const m = pointer.match(/^\/params\/([^/]+)\/([^/]+)$/);
  if (m) setParam(m[1], m[2], value, false);
}
export function paramLabel(pointer) {
  for (const g of PARAM_GROUPS) for (const f of g.fields) if (f.pointer === pointer) return f.label;
  return pointer;
}
// Opens the group of a parameter that has an error, so the error is seen.
export function openGroupOf(row) { const sec = row.closest('details.pgroup'); if (sec) sec.open = true; }
