// FunnelRAS studio: state, synthesis (one request in flight, newest edit wins), undo/redo,
// panels, tabs, scrubber, import/export, URL fragment and localStorage.
import { Arena, pick, round } from './arena.js';
import { Plots } from './plots.js';
import { PARAM_GROUPS, toSlider, fromSlider, defaultOf } from './params.js';
import { COLORS, download, fmt, b64encode, b64decode } from './util.js';

const $ = (id) => document.getElementById(id);
const clone = (v) => JSON.parse(JSON.stringify(v));
const STORE_KEY = 'funnelras.scenario.v1';

const state = {
  scenario: null,
  result: null,          // last successful result
  resultVersion: -1,
  version: 0,            // bumps on every change of the scenario
  undo: [], redo: [],
  editBase: null,        // scenario before a continuous edit (drag, slider)
  selection: null,
  run: 0,
  time: 0, playing: false,
  tab: 'funnels',
  errors: [],
  iter: 0,
};
// Test and debugging hooks (read-only use).
const probe = window.__funnelras = {
  requests: 0, draws: 0, drawnVersion: -1, lastLatencyMs: null, latencies: [],
  editAt: new Map(), getScenario: () => clone(state.scenario), getResult: () => state.result,
  get version() { return state.version; }, inFlight: false, maxInFlight: 0, openRequests: 0,
};

// ---------- synthesis: at most one request in flight, the newest edit wins ----------
let inFlight = false, pending = false, spinnerTimer = 0;
function scheduleSynthesis() {
  if (inFlight) { pending = true; return; }
  runSynthesis();
}
async function runSynthesis() {
  inFlight = true; probe.inFlight = true; pending = false;
  const version = state.version;
  const body = JSON.stringify(state.scenario);
  clearTimeout(spinnerTimer);
  spinnerTimer = setTimeout(() => { $('spinner').hidden = false; }, 150);
  const t0 = performance.now();
  probe.requests++;
  probe.openRequests++;
  probe.maxInFlight = Math.max(probe.maxInFlight, probe.openRequests);
  try {
    const res = await fetch('/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
    const text = await res.text();
    let json = null;
    try { json = JSON.parse(text); } catch { /* not JSON */ }
    const rtt = performance.now() - t0;
    if (res.ok && json && json.runs) onResult(json, version, rtt);
    else onProblem(json, res.status, text, version);
  } catch (err) {
    setStatus(`synthesis request failed: ${err.message}`, true);
  } finally {
    probe.openRequests--;
    inFlight = false; probe.inFlight = false;
    if (pending || state.version !== version) runSynthesis();
    else { clearTimeout(spinnerTimer); $('spinner').hidden = true; }
  }
}

function onResult(result, version, rtt) {
  state.result = result; state.resultVersion = version;
  state.stale = false;
  showErrors([]);
  const runs = result.runs;
  const ok = runs.filter((r) => r.status === 'success').length;
  const ms = result.timing && typeof result.timing.total_ms === 'number' ? result.timing.total_ms : rtt;
  setStatus(`last synthesis took ${ms.toFixed(1)} ms, ${ok}/${runs.length} runs succeeded` +
    (result.warnings && result.warnings.length ? ` · ${result.warnings.length} warning(s): ${result.warnings.join('; ')}` : ''));
  // highlight rejected starts where the run names a pointer
  for (const r of runs) if (r.pointer) markPointer(r.pointer);
  if (state.run >= runs.length) state.run = 0;
  // show a run that has a trajectory when the chosen one has none (e.g. a rejected start)
  const drawable = (r) => r && r.trajectory && r.trajectory.t.length > 1;
  if (!drawable(runs[state.run])) { const k = runs.findIndex(drawable); if (k >= 0) state.run = k; }
  const r0 = performance.now();
  redrawResult();
  probe.lastRenderMs = performance.now() - r0;
  probe.lastRoundTripMs = rtt;
  const at = probe.editAt.get(version);
  if (at !== undefined) {
    probe.lastLatencyMs = performance.now() - at;
    probe.latencies.push(probe.lastLatencyMs);
    for (const k of probe.editAt.keys()) if (k <= version) probe.editAt.delete(k);
  }
  probe.draws++; probe.drawnVersion = version;
}

function onProblem(json, status, text, version) {
  state.stale = true;
  const errors = json && Array.isArray(json.errors) && json.errors.length ? json.errors
    : [{ pointer: '', message: (json && (json.detail || json.title)) || text || `HTTP ${status}` }];
  showErrors(errors);
  setStatus(`the server rejected the scenario (${status}): ${errors.map((e) => (e.pointer ? e.pointer + ': ' : '') + e.message).join('; ')}`, true);
  arena.stale = true;
  arena.render();
  probe.draws++; probe.drawnVersion = version;
}

function setStatus(text, error = false) { const s = $('status'); s.textContent = text; s.title = text; s.classList.toggle('error', error); }

// ---------- errors next to their fields ----------
function markPointer(pointer) {
  const m = pointer.match(/^\/(obstacles|starts)\/(\d+)/);
  if (m) (m[1] === 'obstacles' ? arena.highlight.obstacles : arena.highlight.starts).add(Number(m[2]));
}
function showErrors(errors) {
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
      if (slot) { slot.textContent = e.message; slot.closest('.prow').classList.add('has-error'); continue; }
      general.push(text); continue;
    }
    const om = p.match(/^\/(obstacles|starts)\/(\d+)/);
    if (om) { markPointer(p); arenaMsgs.push(text); continue; }
    if (/^\/(target|state_space|obstacles|starts)/.test(p)) { arenaMsgs.push(text); continue; }
    general.push(text);
  }
  $('general-errors').textContent = general.join('\n');
  const ae = $('arena-error');
  ae.hidden = arenaMsgs.length === 0;
  ae.textContent = arenaMsgs.join(' · ');
  renderSelection();
}

// ---------- edits and history ----------
function markEdit() {
  state.version++;
  probe.editAt.set(state.version, performance.now());
  persist();
  scheduleSynthesis();
}
function commit(mutator) {            // one discrete, undoable edit
  const before = clone(state.scenario);
  mutator(state.scenario);
  if (JSON.stringify(before) === JSON.stringify(state.scenario)) return;
  state.undo.push(before); state.redo = [];
  afterChange();
}
function beginEdit() { if (!state.editBase) state.editBase = clone(state.scenario); }
function liveEdit(mutator) { mutator(state.scenario); arena.render(); renderSelection(); markEdit(); }
function endEdit() {
  if (!state.editBase) return;
  if (JSON.stringify(state.editBase) !== JSON.stringify(state.scenario)) { state.undo.push(state.editBase); state.redo = []; }
  state.editBase = null;
  updateHistoryButtons(); renderParams();
}
function afterChange() {
  document.title = `${(state.scenario && state.scenario.name) || 'untitled'} · FunnelRAS studio`;
  updateHistoryButtons();
  validateSelection();
  arena.render(); renderSelection(); renderParams();
  markEdit();
}
function undo() {
  if (state.editBase) endEdit();
  if (!state.undo.length) return;
  state.redo.push(clone(state.scenario));
  state.scenario = state.undo.pop();
  afterChange();
}
function redo() {
  if (!state.redo.length) return;
  state.undo.push(clone(state.scenario));
  state.scenario = state.redo.pop();
  afterChange();
}
function updateHistoryButtons() {
  $('btn-undo').disabled = state.undo.length === 0;
  $('btn-redo').disabled = state.redo.length === 0;
  $('btn-delete').disabled = !state.selection || state.selection.kind === 'target';
}
function loadScenario(sc, { undoable = true } = {}) {
  if (undoable && state.scenario) { state.undo.push(clone(state.scenario)); state.redo = []; }
  state.scenario = sc;
  state.selection = null; state.run = 0; state.iter = 0;
  state.result = null;
  afterChange();
}

// ---------- persistence: URL fragment and localStorage ----------
function persist() {
  const text = JSON.stringify(state.scenario);
  try { localStorage.setItem(STORE_KEY, text); } catch { /* storage full or disabled */ }
  history.replaceState(null, '', '#s=' + b64encode(text));
}
function fromFragment() {
  const m = location.hash.match(/[#&]s=([A-Za-z0-9_-]+)/);
  if (!m) return null;
  try { return JSON.parse(b64decode(m[1])); } catch { return null; }
}

// ---------- selection panel ----------
function validateSelection() {
  const s = state.selection;
  if (s && !pick(state.scenario, s)) state.selection = null;
}
function select(sel) {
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
function renderSelection() {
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

// ---------- parameters panel ----------
function paramValue(group, f) {
  const g = state.scenario && state.scenario.params && state.scenario.params[group];
  return g && g[f.name] !== undefined ? g[f.name] : defaultOf(f, state.scenario);
}
function setParam(group, name, v, live) {
  const m = (s) => { s.params = s.params || {}; s.params[group] = s.params[group] || {}; s.params[group][name] = v; };
  if (live) { beginEdit(); liveEdit(m); } else if (state.editBase) { m(state.scenario); endEdit(); markEdit(); } else commit(m);
}
function buildParams() {
  const root = $('params');
  root.innerHTML = '';
  for (const g of PARAM_GROUPS) {
    const sec = document.createElement('fieldset');
    sec.className = 'pgroup';
    sec.style.border = '0'; sec.style.padding = '0'; sec.style.margin = '0';
    const h = document.createElement('h3'); h.textContent = g.title; sec.appendChild(h);
    for (const f of g.fields) {
      const row = document.createElement('div');
      row.className = 'prow';
      row.dataset.param = `${g.group}.${f.name}`;
      const id = `p-${g.group}-${f.name}`;
      const defText = f.defText || f.def;
      const tip = `${g.group}.${f.name}: ${f.help}${f.unit ? ` [${f.unit}]` : ''}; default ${defText}`;
      row.title = tip;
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
function renderParams() {
  for (const g of PARAM_GROUPS) for (const f of g.fields) {
    const row = document.querySelector(`[data-param="${g.group}.${f.name}"]`);
    const v = paramValue(g.group, f);
    const n = row.querySelector(`#p-${g.group}-${f.name}`);
    if (document.activeElement !== n) n.value = v;
    const r = row.querySelector('input[type=range]');
    if (r && document.activeElement !== r) r.value = toSlider(f, Number(v));
    const def = defaultOf(f, state.scenario);
    const op = row.querySelector('datalist option');
    if (op) op.value = toSlider(f, def);
    row.classList.toggle('is-default', v === def);
    row.classList.toggle('changed', v !== def);
  }
}

// ---------- runs panel, run picker ----------
// "/ limit" after the largest input when the scenario sets one: green when met, red when not.
function inputLimitBadge(limit) {
  if (!limit) return '';
  const title = `input limit ${fmt(limit.limit)} ${limit.met ? 'met' : 'not met'} with smoothness k = ${fmt(limit.smoothness)}, ` +
    `margin δt = ${fmt(limit.margin_time)} s (${limit.tried} settings tried, ${limit.succeeded} succeeded)`;
  return ` <span class="${limit.met ? 'limit-met' : 'limit-over'}" title="${title}">/ ${fmt(limit.limit)}</span>`;
}

function renderRuns() {
  const box = $('runs');
  const res = state.result;
  const picker = $('run-picker');
  picker.innerHTML = '';
  if (!res) { box.innerHTML = '<p class="hint">no result yet</p>'; return; }
  const t = document.createElement('table');
  t.className = 'runs';
  t.innerHTML = '<thead><tr><th>run</th><th>status</th><th title="iterations of Algorithm 1 (attempts)">iter.</th><th title="reach time [s]">reach</th><th title="smallest signed distance to an obstacle">clearance</th><th title="largest |u_k|">max |u|</th></tr></thead>';
  const tb = document.createElement('tbody');
  res.runs.forEach((r, k) => {
    const tr = document.createElement('tr');
    tr.tabIndex = 0; tr.dataset.run = k;
    if (k === state.run) tr.className = 'active';
    const m = r.metrics || {};
    const cells = [`<span class="swatch" style="background:${COLORS[k % COLORS.length]}"></span>T${k + 1}`,
      `<span class="st-${r.status}">${r.status}</span>`, `${r.iterations}${r.attempts > 1 ? ` (${r.attempts})` : ''}`,
      m.reach_time == null ? '—' : fmt(m.reach_time) + ' s', fmt(m.min_clearance),
      fmt(m.max_abs_input) + inputLimitBadge(r.input_limit)];
    tr.innerHTML = cells.map((c) => `<td>${c}</td>`).join('');
    tr.setAttribute('aria-label', `run T${k + 1}: ${r.status}${r.reason ? ', ' + r.reason : ''}`);
    const pickRun = () => { state.run = k; state.iter = 0; redrawResult(); };
    tr.addEventListener('click', pickRun);
    tr.addEventListener('keydown', (e) => { if (e.key === 'Enter') pickRun(); });
    tb.appendChild(tr);
    if (r.reason) {
      const rr = document.createElement('tr');
      const td = document.createElement('td'); td.colSpan = 6; td.className = 'reason'; td.textContent = r.reason;
      td.dataset.testid = `reason-${k}`;
      rr.appendChild(td); tb.appendChild(rr);
    }
    const op = document.createElement('option'); op.value = k; op.textContent = `T${k + 1} (${r.status})`; picker.appendChild(op);
  });
  t.appendChild(tb);
  box.innerHTML = '';
  box.appendChild(t);
  picker.value = String(state.run);
}

// ---------- iterations inspector ----------
function renderIterations() {
  const box = $('iterations');
  const run = state.result && state.result.runs[state.run];
  arena.iterHit = null;
  if (!run) { box.innerHTML = '<p class="hint">no result yet</p>'; return; }
  const log = run.log || [];
  box.innerHTML = '';
  const nav = document.createElement('div'); nav.className = 'iter-nav';
  const prev = document.createElement('button'); prev.type = 'button'; prev.textContent = '◀ previous'; prev.id = 'iter-prev';
  const next = document.createElement('button'); next.type = 'button'; next.textContent = 'next ▶'; next.id = 'iter-next';
  const lab = document.createElement('span');
  state.iter = Math.min(state.iter, Math.max(0, log.length - 1));
  lab.textContent = log.length ? `entry ${state.iter + 1} of ${log.length} · run T${state.run + 1}: ${run.status}, ${run.iterations} iterations, ${run.attempts} attempt(s), end: ${run.end}`
    : `run T${state.run + 1}: ${run.status}; the log is empty (no obstacle was hit)`;
  prev.disabled = state.iter <= 0; next.disabled = state.iter >= log.length - 1;
  prev.addEventListener('click', () => { state.iter--; renderIterations(); arena.render(); });
  next.addEventListener('click', () => { state.iter++; renderIterations(); arena.render(); });
  nav.append(prev, next, lab); box.appendChild(nav);
  if (!log.length) return;
  // circumvents of the final attempt, in the order the log added them
  const lastAttempt = Math.max(...log.map((e) => e.attempt || 0));
  let ci = 0;
  const added = log.map((e) => ((e.attempt || 0) === lastAttempt && /^added/.test(e.outcome || '') ? (run.circumvents || [])[ci++] : null));
  const cur = log[state.iter];
  const det = document.createElement('p');
  const c = added[state.iter];
  det.textContent = `hit: ${cur.hit ? `obstacle "${cur.hit.obstacle}" over t ∈ [${fmt(cur.hit.t_enter)}, ${fmt(cur.hit.t_exit)}] s` : 'none'}` +
    ` · choice: ${cur.choice ? `component ${cur.choice.dim}, ${cur.choice.side} side — ${cur.choice.why}` : '—'}` +
    ` · outcome: ${cur.outcome || '—'}` +
    (c ? ` · circumvent: centre ${fmt(c.center)} s, radius ${fmt(c.radius)} s, height ${fmt(c.height)}` : '');
  box.appendChild(det);
  if (cur.hit && state.tab === 'iterations') arena.iterHit = cur.hit.obstacle;
  const t = document.createElement('table'); t.className = 'iter-list';
  t.innerHTML = '<thead><tr><th>attempt</th><th>iter.</th><th>hit obstacle</th><th>window [s]</th><th>choice</th><th>outcome</th></tr></thead>';
  const tb = document.createElement('tbody');
  log.forEach((e, k) => {
    const tr = document.createElement('tr');
    if (k === state.iter) tr.className = 'active';
    const cells = [e.attempt ?? 0, e.iteration, e.hit ? e.hit.obstacle : '—', e.hit ? `${fmt(e.hit.t_enter)} – ${fmt(e.hit.t_exit)}` : '—',
      e.choice ? `x${e.choice.dim + 1} ${e.choice.side}` : '—', e.outcome || ''];
    for (const c2 of cells) { const td = document.createElement('td'); td.textContent = String(c2); tr.appendChild(td); }
    tr.addEventListener('click', () => { state.iter = k; renderIterations(); arena.render(); });
    tb.appendChild(tr);
  });
  t.appendChild(tb); box.appendChild(t);
}

// ---------- result views ----------
function tMax() {
  const r = state.result;
  let m = 0;
  if (r) for (const run of r.runs) if (run.trajectory && run.trajectory.t.length) m = Math.max(m, run.trajectory.t[run.trajectory.t.length - 1]);
  return m;
}
function redrawResult() {
  arena.result = state.result; arena.stale = false;
  const tm = tMax();
  const slider = $('time');
  slider.max = String(tm || 1);
  slider.step = String((tm || 1) / 1000);
  if (state.time > tm) state.time = tm;
  arena.time = state.time;
  renderRuns();
  renderIterations();
  arena.render();
  plots.update(state.result, state.run, tm);
  if (tube && state.tab === 'tube') tube.update(state.scenario, state.result, state.run, tm);
  else tubeDirty = true;
  setTime(state.time);
}
function setTime(t) {
  const tm = tMax();
  state.time = Math.max(0, Math.min(tm, t));
  $('time').value = String(state.time);
  $('time-label').textContent = `t = ${state.time.toFixed(2)} s`;
  arena.time = state.time;
  arena.render();
  plots.setTime(state.time);
  if (tube && state.tab === 'tube') tube.setTime(state.time);
}
let playHandle = 0, playLast = 0;
function togglePlay(force) {
  state.playing = force !== undefined ? force : !state.playing;
  $('btn-play').textContent = state.playing ? '❚❚' : '▶';
  $('btn-play').setAttribute('aria-label', state.playing ? 'Pause' : 'Play');
  cancelAnimationFrame(playHandle);
  if (!state.playing) return;
  if (state.time >= tMax()) setTime(0);
  playLast = performance.now();
  const step = (now) => {
    const dt = (now - playLast) / 1000; playLast = now;
    const tm = tMax();
    setTime(state.time + dt * Math.max(0.5, tm / 8));
    if (state.time >= tm) { togglePlay(false); return; }
    playHandle = requestAnimationFrame(step);
  };
  playHandle = requestAnimationFrame(step);
}

// ---------- tabs ----------
let tube = null, tubeDirty = true;
async function showTab(name) {
  state.tab = name;
  for (const t of ['funnels', 'input', 'tube', 'iterations']) {
    const on = t === name;
    $('tab-' + t).setAttribute('aria-selected', String(on));
    $('tab-' + t).tabIndex = on ? 0 : -1;
    $('view-' + t).hidden = !on;
  }
  if (name === 'tube') {
    if (!tube) { const { Tube } = await import('./tube.js'); tube = new Tube($('tube')); }
    tube.resize();
    if (tubeDirty) { tube.update(state.scenario, state.result, state.run, tMax()); tubeDirty = false; }
    tube.setTime(state.time);
  }
  if (name === 'funnels' || name === 'input') { plots.resize(); plots.setTime(state.time); }
  renderIterations();
  arena.render();
}

// ---------- import / export ----------
function csvOfResult() {
  const r = state.result;
  if (!r) return '';
  const run0 = r.runs.find((x) => x.trajectory && x.trajectory.t.length);
  const n = run0 ? run0.trajectory.x[0].length : 0, m = run0 && run0.trajectory.u[0] ? run0.trajectory.u[0].length : 0;
  const head = ['run', 't', ...Array.from({ length: n }, (_, i) => `x${i + 1}`), ...Array.from({ length: m }, (_, i) => `u${i + 1}`)];
  const lines = [head.join(',')];
  r.runs.forEach((run, k) => {
    const tj = run.trajectory;
    for (let j = 0; j < tj.t.length; j++) lines.push([k + 1, tj.t[j], ...tj.x[j], ...(tj.u[j] || [])].join(','));
  });
  return lines.join('\n') + '\n';
}
async function arenaPng() {
  const svg = $('arena');
  const r = svg.getBoundingClientRect();
  const copy = svg.cloneNode(true);
  copy.setAttribute('xmlns', 'http://www.w3.org/2000/svg');
  copy.setAttribute('width', r.width); copy.setAttribute('height', r.height);
  const css = await (await fetch('/style.css')).text();
  const style = document.createElementNS('http://www.w3.org/2000/svg', 'style');
  style.textContent = css.split('\n').filter((l) => l.startsWith('.a-')).join('\n').replace(/var\(--[a-z]+\)/g, '#444');
  copy.insertBefore(style, copy.firstChild);
  const url = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(new XMLSerializer().serializeToString(copy));
  const img = new Image();
  await new Promise((ok, bad) => { img.onload = ok; img.onerror = bad; img.src = url; });
  const c = document.createElement('canvas');
  c.width = r.width * 2; c.height = r.height * 2;
  const ctx = c.getContext('2d');
  ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, c.width, c.height);
  ctx.scale(2, 2); ctx.drawImage(img, 0, 0);
  return new Promise((ok) => c.toBlob(ok, 'image/png'));
}
async function doExport(kind) {
  const name = (state.scenario && state.scenario.name) || 'scenario';
  if (kind === 'scenario') download(`${name}.json`, JSON.stringify(state.scenario, null, 2) + '\n', 'application/json');
  else if (kind === 'result') { if (state.result) download(`${name}.result.json`, JSON.stringify(state.result, null, 2) + '\n', 'application/json'); }
  else if (kind === 'csv') { if (state.result) download(`${name}.trajectories.csv`, csvOfResult(), 'text/csv'); }
  else if (kind === 'arena-png') download(`${name}.arena.png`, await arenaPng());
  else if (kind === 'plots-png') {
    if (state.tab === 'tube' && tube && tube.ok) { const d = tube.toDataURL(); download(`${name}.tube.png`, await (await fetch(d)).blob()); }
    else {
      const c = plots.toCanvas($(state.tab === 'input' ? 'view-input' : 'view-funnels'));
      if (c) c.toBlob((b) => download(`${name}.${state.tab === 'input' ? 'input' : 'funnels'}.png`, b), 'image/png');
    }
  }
}
async function importFile(file) {
  try {
    const sc = JSON.parse(await file.text());
    if (!sc || typeof sc !== 'object' || !sc.state_space) throw new Error('not a funnel-ras/1 scenario (no state_space)');
    loadScenario(sc);
    setStatus(`imported ${file.name}`);
  } catch (e) { setStatus(`import failed: ${e.message}`, true); }
}

// ---------- toolbar tools ----------
function setTool(tool) {
  arena.tool = tool;
  document.querySelectorAll('[data-tool]').forEach((b) => b.setAttribute('aria-pressed', String(b.dataset.tool === tool)));
  $('arena').style.cursor = tool === 'select' ? '' : 'crosshair';
}
function snapValue(v) {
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
function addAt(tool, p) {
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
function deleteSelection() {
  const sel = state.selection;
  if (!sel || sel.kind === 'target') return;
  commit((s) => { if (sel.kind === 'obstacle') s.obstacles.splice(sel.index, 1); else s.starts.splice(sel.index, 1); });
  select(null);
}

// ---------- wiring ----------
const arena = new Arena($('arena'), {
  getScenario: () => state.scenario, beginEdit, liveEdit, endEdit, select, addAt,
  snapValue, snapPoint: (p) => [snapValue(p[0]), snapValue(p[1])],
});
const plots = new Plots($('view-funnels'), $('view-input'));

function isTyping(e) {
  const t = e.target;
  return t && (t.tagName === 'INPUT' && t.type !== 'range' && t.type !== 'checkbox' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable);
}
document.addEventListener('keydown', (e) => {
  const mod = e.ctrlKey || e.metaKey;
  if (mod && (e.key === 'z' || e.key === 'Z')) { if (isTyping(e)) return; e.preventDefault(); if (e.shiftKey) redo(); else undo(); return; }
  if (mod && (e.key === 'y' || e.key === 'Y')) { if (isTyping(e)) return; e.preventDefault(); redo(); return; }
  if (isTyping(e) || mod || e.altKey) return;
  const onSlider = e.target && e.target.type === 'range' && e.target.id !== 'time';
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
  if (e.key === 'Escape') { setTool('select'); select(null); return; }
  const toolKeys = { b: 'box', d: 'disc', s: 'start', t: 'target' };
  if (toolKeys[e.key] && e.target.tagName !== 'INPUT') setTool(toolKeys[e.key]);
});
document.querySelectorAll('[data-tool]').forEach((b) => b.addEventListener('click', () => setTool(b.dataset.tool)));
$('btn-undo').addEventListener('click', undo);
$('btn-redo').addEventListener('click', redo);
$('btn-delete').addEventListener('click', deleteSelection);
$('btn-defaults').addEventListener('click', () => commit((s) => { delete s.params; }));
$('btn-import').addEventListener('click', () => $('import-file').click());
$('import-file').addEventListener('change', (e) => { const f = e.target.files[0]; if (f) importFile(f); e.target.value = ''; });
$('export-picker').addEventListener('change', (e) => { const k = e.target.value; e.target.value = ''; if (k) doExport(k); });
$('btn-share').addEventListener('click', async () => {
  history.replaceState(null, '', '#s=' + b64encode(JSON.stringify(state.scenario)));
  let note = 'link in the address bar';
  try { await navigator.clipboard.writeText(location.href); note = 'link copied'; } catch { /* clipboard not allowed */ }
  $('share-note').textContent = note;
  setTimeout(() => { $('share-note').textContent = ''; }, 2500);
});
$('time').addEventListener('input', (e) => setTime(Number(e.target.value)));
$('btn-play').addEventListener('click', () => togglePlay());
$('run-picker').addEventListener('change', (e) => { state.run = Number(e.target.value); state.iter = 0; redrawResult(); });
const tabs = ['funnels', 'input', 'tube', 'iterations'];
for (const t of tabs) {
  $('tab-' + t).addEventListener('click', () => showTab(t));
  $('tab-' + t).addEventListener('keydown', (e) => {
    if (e.key !== 'ArrowLeft' && e.key !== 'ArrowRight') return;
    e.preventDefault(); e.stopPropagation();
    const k = (tabs.indexOf(t) + (e.key === 'ArrowRight' ? 1 : tabs.length - 1)) % tabs.length;
    showTab(tabs[k]); $('tab-' + tabs[k]).focus();
  });
}
document.querySelectorAll('[data-view]').forEach((b) => b.addEventListener('click', () => tube && tube.preset(b.dataset.view)));
$('btn-tube-png').addEventListener('click', async () => {
  if (!tube || !tube.ok) return;
  download(`${(state.scenario && state.scenario.name) || 'scenario'}.tube.png`, await (await fetch(tube.toDataURL())).blob());
});
$('example-picker').addEventListener('change', async (e) => {
  const name = e.target.value;
  if (!name) return;
  try {
    const res = await fetch(`/api/v1/examples/${encodeURIComponent(name)}`);
    if (!res.ok) throw new Error(`HTTP ${res.status}`);
    loadScenario(await res.json());
  } catch (err) { setStatus(`could not load example ${name}: ${err.message}`, true); }
  e.target.value = '';  // a load action: picking the same example again reloads it
});
window.addEventListener('hashchange', () => {
  const sc = fromFragment();
  if (sc && JSON.stringify(sc) !== JSON.stringify(state.scenario)) loadScenario(sc);
});

async function start() {
  buildParams();
  setTool('select');
  const list = fetch('/api/v1/examples').then((r) => r.json()).then((ex) => {
    const p = $('example-picker');
    p.innerHTML = '<option value="">choose…</option>';
    for (const x of ex) { const o = document.createElement('option'); o.value = x.name; o.textContent = x.name; o.title = x.description || ''; p.appendChild(o); }
  }).catch(() => {});
  let sc = fromFragment();
  if (!sc) { try { const t = localStorage.getItem(STORE_KEY); if (t) sc = JSON.parse(t); } catch { sc = null; } }
  if (!sc) {
    try { const r = await fetch('/api/v1/examples/paper-fig'); if (r.ok) sc = await r.json(); } catch { /* below */ }
  }
  if (!sc) { setStatus('could not load the paper-fig example', true); return; }
  state.scenario = sc;
  afterChange();
  await list;
}
start();
