// The runs panel and the run picker: a row per run with its status and figures of merit.
import { state } from '../state.js';
import { $, COLORS, fmt } from '../util.js';
import { redrawResult } from '../results.js';
import { commit } from '../history.js';
import { PARAM_GROUPS, defaultOf } from '../params.js';

const STRATEGY = PARAM_GROUPS.flatMap((g) => g.group === 'algorithm' ? g.fields : []).find((f) => f.name === 'strategy');
const strategyOf = (sc) => (sc && sc.params && sc.params.algorithm && sc.params.algorithm.strategy) || defaultOf(STRATEGY, sc);

// When a run failed: one button per other strategy, the tool's default first; a click is one
// undoable edit that reruns Algorithm 1 with it.
function otherStrategies(res) {
  const failed = res.runs.filter((r) => r.status === 'failed').length;
  if (!failed || !STRATEGY) return null;
  const current = strategyOf(state.scenario);
  const others = [STRATEGY.def, ...STRATEGY.options].filter((o, i, all) => o !== current && all.indexOf(o) === i);
  if (!others.length) return null;
  const p = document.createElement('p');
  p.className = 'try-strategy';
  p.append(`${failed} run${failed > 1 ? 's' : ''} failed with the ${current} strategy. Try `);
  others.forEach((name, i) => {
    if (i) p.append(' or ');
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = name;
    b.dataset.testid = `try-strategy-${name}`;
    b.title = `rerun with params.algorithm.strategy = "${name}" (undo returns to ${current})`;
    b.addEventListener('click', () => commit((sc) => {
      sc.params = sc.params || {};
      sc.params.algorithm = { ...(sc.params.algorithm || {}), strategy: name };
    }));
    p.appendChild(b);
  });
  p.append('.');
  return p;
}

// "/ limit" after the largest input when the scenario sets one: green when met, red when not.
function inputLimitBadge(limit) {
  if (!limit) return '';
  const title = `input limit ${fmt(limit.limit)} ${limit.met ? 'met' : 'not met'} with smoothness k = ${fmt(limit.smoothness)}, ` +
    `margin δt = ${fmt(limit.margin_time)} s (${limit.tried} settings tried, ${limit.succeeded} succeeded)`;
  return ` <span class="${limit.met ? 'limit-met' : 'limit-over'}" title="${title}">/ ${fmt(limit.limit)}</span>`;
}

export function renderRuns() {
  const box = $('runs');
  const res = state.result;
  const picker = $('run-picker');
  picker.innerHTML = '';
  if (!res) {
    box.innerHTML = state.stale ? '<p class="hint">no result: the server rejected the scenario (see the errors)</p>' : '<p class="hint">no result yet</p>';
    return;
  }
  const t = document.createElement('table');
  t.className = 'runs';
  t.innerHTML = '<thead><tr><th>run</th><th>status</th><th title="iterations of Algorithm 1 (attempts)">iter.</th><th title="reach time [s]">reach</th><th title="smallest signed distance to an obstacle">clearance</th><th title="largest |u_k|">max |u|</th></tr></thead>';
  const tb = document.createElement('tbody');
  res.runs.forEach((r, k) => {
    const tr = document.createElement('tr');
    tr.tabIndex = 0; tr.dataset.run = k;
    if (k === state.run) tr.className = 'active';
    if (r.pending) tr.classList.add('pending');  // a streamed run still to come
    const m = r.metrics || {};
    const cells = [`<span class="swatch" style="background:${COLORS[k % COLORS.length]}"></span>T${k + 1}`,
      `<span class="st-${r.status}">${r.status.replace('_', ' ')}</span>`, `${r.iterations}${r.attempts > 1 ? ` (${r.attempts})` : ''}`,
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
    const op = document.createElement('option'); op.value = k; op.textContent = `T${k + 1} (${r.status.replace('_', ' ')})`; picker.appendChild(op);
  });
  t.appendChild(tb);
  box.innerHTML = '';
  const offer = otherStrategies(res);
  if (offer) box.appendChild(offer);
  box.appendChild(t);
  picker.value = String(state.run);
}
