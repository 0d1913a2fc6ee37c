// The runs panel and the run picker: a row per run with its status and figures of merit.
import { state } from '../state.js';
import { $, COLORS, fmt, setTextWithLinks } from '../util.js';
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
    if (i) p.append(i === others.length - 1 ? ' or ' : ', ');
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

// An obstacle's size: its smallest extent (a box's shortest side, a disc's diameter, a convex
// polygon's width: the least over its edges of the farthest vertex from the edge's line).
function obstacleSize(o) {
  if (o.shape === 'box') return Math.min(...o.upper.map((u, i) => u - o.lower[i]));
  if (o.shape === 'ball') return 2 * o.radius;
  if (o.shape === 'polygon') {
    const v = o.vertices;
    return Math.min(...v.map((a, i) => {
      const b = v[(i + 1) % v.length], len = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
      return Math.max(...v.map((p) => Math.abs((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / len));
    }));
  }
  return Infinity;
}
// The median over the run's samples of the input's magnitude max_k |u_k| (what max_abs_input
// is the largest of); null without inputs.
function medianInput(tj) {
  const mags = ((tj && tj.u) || []).filter((u) => u && u.length).map((u) => Math.max(...u.map(Math.abs))).sort((a, b) => a - b);
  if (!mags.length) return null;
  const h = mags.length >> 1;
  return mags.length % 2 ? mags[h] : (mags[h - 1] + mags[h]) / 2;
}
const INPUT_OVER_MEDIAN = 100, CLEARANCE_OF_SIZE = 0.01;

// Why a run's largest input and its clearance deserve a second look, in words: { input, clearance },
// each '' when it does not. An input peak over the scenario's limit (when one is set) or above
// 100 × the run's median input; a clearance under 1 % of the smallest obstacle's size.
export function runWarnings(run, sc) {
  const m = run.metrics || {}, out = { input: '', clearance: '' };
  const set = sc && sc.params && sc.params.controller && sc.params.controller.input_limit;
  const limit = run.input_limit ? run.input_limit.limit : set > 0 ? set : 0;
  const peak = m.max_abs_input, median = medianInput(run.trajectory);
  if (typeof peak === 'number') {
    if (limit > 0 && peak > limit) out.input = `input peak ${fmt(peak)} is over the input limit ${fmt(limit)}`;
    else if (median !== null && peak > INPUT_OVER_MEDIAN * median) {
      out.input = `input peak ${fmt(peak)} is ${median > 0 ? `${fmt(peak / median)} times` : 'far above'} the run's median input ${fmt(median)} ` +
        `(over ${INPUT_OVER_MEDIAN}×): a short spike a real actuator may not follow; a larger smoothness (Circumvent) or an input limit (Controller) lowers it`;
    }
  }
  const sizes = ((sc && sc.obstacles) || []).map(obstacleSize).filter(Number.isFinite);
  if (typeof m.min_clearance === 'number' && sizes.length) {
    const smallest = Math.min(...sizes);
    if (m.min_clearance < CLEARANCE_OF_SIZE * smallest) {
      out.clearance = `clearance ${fmt(m.min_clearance)} is under 1% of the smallest obstacle's size ${fmt(smallest)} ` +
        `(${fmt(CLEARANCE_OF_SIZE * smallest)}): the path grazes an obstacle; a larger clearance (Verdict) keeps it farther`;
    }
  }
  return out;
}
// A warning sign with its reason shown on hover and focus (style.css) and read by screen
// readers, '' without a reason.
function warnIcon(why, key, k) {
  if (!why) return '';
  const text = why.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');
  return ` <span class="run-warn" role="img" tabindex="0" aria-label="warning: ${text}" data-why="${text}" data-testid="warn-${key}-${k}">⚠</span>`;
}

// "· 18 legs" after a guided run's iterations (its chain of legs, issue 19), '' for a run without.
function legsBadge(run, k) {
  const n = run.legs ? run.legs.length : 0;
  if (!n) return '';
  return ` <span class="run-legs" title="guided: a chain of ${n} leg${n > 1 ? 's' : ''}, each a funnel problem of its own" ` +
    `data-testid="legs-${k}">· ${n} leg${n > 1 ? 's' : ''}</span>`;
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
    const warn = runWarnings(r, state.scenario);
    const cells = [`<span class="swatch" style="background:${COLORS[k % COLORS.length]}"></span>T${k + 1}`,
      `<span class="st-${r.status}">${r.status.replace('_', ' ')}</span>`, `${r.iterations}${r.attempts > 1 ? ` (${r.attempts})` : ''}${legsBadge(r, k)}`,
      m.reach_time == null ? '—' : fmt(m.reach_time) + ' s', fmt(m.min_clearance) + warnIcon(warn.clearance, 'clearance', k),
      fmt(m.max_abs_input) + inputLimitBadge(r.input_limit) + warnIcon(warn.input, 'input', k)];
    tr.innerHTML = cells.map((c) => `<td>${c}</td>`).join('');
    const notes = [r.reason, warn.clearance, warn.input].filter(Boolean);
    tr.setAttribute('aria-label', `run T${k + 1}: ${r.status}${notes.length ? ', ' + notes.join('; ') : ''}`);
    const pickRun = () => { state.run = k; state.iter = 0; redrawResult(); };
    tr.addEventListener('click', pickRun);
    tr.addEventListener('keydown', (e) => { if (e.key === 'Enter') pickRun(); });
    tb.appendChild(tr);
    if (r.reason) {
      const rr = document.createElement('tr');
      const td = document.createElement('td'); td.colSpan = 6; td.className = 'reason'; setTextWithLinks(td, r.reason);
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
