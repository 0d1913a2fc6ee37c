// The robustness panel: each start's controller held fixed and simulated N times under seeded
// perturbations (POST /api/v1/robustness, a background job on the server). Per start it shows
// the success rate with its Wilson 95% interval, the clearance and reach-time quantiles and a
// histogram; "replay" reruns the start's worst run from its seed and draws it in the arena. A
// study answers the design it was asked for: after an edit it is faded and says so.
import uPlot from 'uplot';
import { state } from './state.js';
import { $, clone, COLORS, fmt } from './util.js';
import { cancelJob, etaText, runJob } from './jobs.js';

// The form's inputs and the request's fields they fill.
const FIELDS = [
  ['rb-disturbance', 'disturbance'], ['rb-noise', 'noise'], ['rb-gain', 'gain_error'], ['rb-start', 'start_error'],
];
const HISTOGRAMS = { clearance: 'clearance', reach_time: 'reach time (s)', max_input: 'largest |u|' };

let study = null;   // { doc, scenario, key, perturbations, seed }
let replay = null;  // { t, x, start, seed, status, stale }
let job = null;
let chosen = 0;     // the start whose histogram is drawn
let chart = null;
let redraw = () => {};

// What a study depends on: the whole design but its name.
function designKey(sc) {
  const { name, ...rest } = sc;
  return JSON.stringify(rest);
}

function show(text, error = false) {
  const out = $('rb-status');
  out.textContent = text;
  out.classList.toggle('error', error);
}

function markInvalid(pointer) {
  for (const [id, field] of FIELDS) {
    $(id).setAttribute('aria-invalid', String(pointer === `/perturbations/${field}`));
  }
  $('rb-seed').setAttribute('aria-invalid', String(pointer === '/seed'));
}

function request() {
  const perturbations = {};
  for (const [id, field] of FIELDS) perturbations[field] = Number($(id).value);
  return { runs: Number($('rb-runs').value), seed: $('rb-seed').value.trim() || '1', perturbations };
}

const pct = (v) => `${(100 * v).toFixed(1)}%`;

function renderTable() {
  const table = $('rb-table');
  table.innerHTML = '';
  if (!study) { table.hidden = true; return; }
  table.hidden = false;
  const head = table.createTHead().insertRow();
  for (const h of ['start', 'succeeded', 'rate (Wilson 95%)', 'clearance median (min)', 'worst']) {
    const th = document.createElement('th'); th.textContent = h; head.appendChild(th);
  }
  const body = table.createTBody();
  study.doc.starts.forEach((entry, i) => {
    const row = body.insertRow();
    row.dataset.start = i;
    row.classList.toggle('chosen', i === chosen);
    const cell = (text, title = '') => { const c = row.insertCell(); c.textContent = text; if (title) c.title = title; return c; };
    cell(`T${i + 1}`).style.color = COLORS[i % COLORS.length];
    const s = entry.summary;
    if (!s) { const c = cell(`skipped: ${entry.skipped}`); c.colSpan = 4; return; }
    cell(`${s.success} / ${s.attempted}`, `${s.runs} runs, ${s.attempted} attempted`);
    cell(s.success_rate == null ? '—' : `${pct(s.success_rate)} [${pct(s.wilson95[0])}, ${pct(s.wilson95[1])}]`);
    const q = s.clearance && s.clearance.quantiles;
    cell(q ? `${fmt(q.median)} (${fmt(q.min)})` : '—');
    const w = row.insertCell();
    if (s.worst) {
      const b = document.createElement('button');
      b.type = 'button'; b.className = 'small'; b.textContent = 'replay';
      b.title = `${s.worst.why}: seed ${s.worst.seed}, ${s.worst.status}${s.worst.reason ? ` (${s.worst.reason})` : ''}`;
      b.dataset.testid = `rb-replay-${i}`;
      b.addEventListener('click', (e) => { e.stopPropagation(); replayWorst(i); });
      w.appendChild(b);
    }
    row.addEventListener('click', () => { chosen = i; renderTable(); renderHistogram(); });
  });
}

// The chosen start's histogram of the chosen quantity, as bars.
function renderHistogram() {
  const box = $('rb-hist');
  if (chart) { chart.destroy(); chart = null; }
  box.innerHTML = '';
  const entry = study && study.doc.starts[chosen];
  const what = $('rb-quantity').value;
  const d = entry && entry.summary && entry.summary[what];
  $('rb-hist-tools').hidden = !study;
  if (!d) { if (study) box.textContent = `no ${HISTOGRAMS[what]} values for T${chosen + 1}`; return; }
  const { edges, counts } = d.histogram;
  const mids = counts.map((_, k) => (edges[k] + edges[k + 1]) / 2);
  const width = Math.max(220, box.getBoundingClientRect().width || 260);
  chart = new uPlot({
    width, height: 130, legend: { show: false }, cursor: { show: false },
    scales: { x: { time: false, range: [edges[0], edges[edges.length - 1] + (edges[0] === edges[edges.length - 1] ? 1e-9 : 0)] } },
    axes: [{ label: `${HISTOGRAMS[what]}, T${chosen + 1}`, size: 34 }, { label: 'runs', size: 40 }],
    series: [{}, { stroke: COLORS[chosen % COLORS.length], fill: `${COLORS[chosen % COLORS.length]}66`,
      paths: uPlot.paths.bars({ size: [1, Infinity], align: 0 }), points: { show: false } }],
  }, [mids, counts], box);
  box.dataset.counts = counts.join(',');
}

async function runStudy() {
  if (job) await cancelStudy();
  const sc = clone(state.scenario);
  const body = { scenario: sc, ...request() };
  const current = { url: null, cancelled: false };
  job = current;
  $('btn-robust-cancel').hidden = false;
  markInvalid(null);
  show(`robustness: starting ${body.runs} runs a start…`);
  try {
    const done = await runJob('/api/v1/robustness', body, current,
      (s) => show(`robustness: ${s.done} of ${s.total} runs${etaText(s)}`));
    if (!done) return;
    study = { doc: done.result, scenario: sc, key: designKey(sc), perturbations: body.perturbations, seed: body.seed };
    replay = null;
    chosen = Math.min(chosen, study.doc.starts.length - 1);
    const tested = study.doc.starts.filter((e) => e.summary);
    show(`robustness (${body.runs} runs a start${done.state === 'cancelled' ? ', cancelled' : ''}): ` +
      `${tested.reduce((a, e) => a + e.summary.success, 0)} of ${tested.reduce((a, e) => a + e.summary.attempted, 0)} runs succeeded`);
    renderTable(); renderHistogram(); redraw();
  } catch (err) {
    if (current.cancelled) return;
    const pointer = (err.message.match(/^(\/[^:]*):/) || [])[1];
    markInvalid(pointer);
    show(`robustness: ${err.message}`, true);
  } finally {
    if (job === current) { job = null; $('btn-robust-cancel').hidden = true; }
  }
}

async function cancelStudy() {
  const current = job;
  job = null;
  $('btn-robust-cancel').hidden = true;
  show('robustness: cancelled');
  await cancelJob(current);
}

// Reruns start i's worst run from its seed (on the server) and draws it in the arena.
async function replayWorst(i) {
  const worst = study.doc.starts[i].summary.worst;
  const current = { url: null, cancelled: false };
  show(`robustness: replaying T${i + 1}'s worst run (seed ${worst.seed})…`);
  try {
    const done = await runJob('/api/v1/robustness', { scenario: study.scenario, perturbations: study.perturbations,
      replay: { start: i, seed: worst.seed } }, current, () => {});
    if (!done) return;
    const doc = done.result;
    replay = { t: doc.trajectory.map((s) => s.t), x: doc.trajectory.map((s) => s.x), start: i, seed: worst.seed,
      status: doc.replay.status, stale: false };
    show(`robustness: T${i + 1}'s worst run (${worst.why}, seed ${worst.seed}): ${doc.replay.status}` +
      `${doc.replay.reason ? ` (${doc.replay.reason})` : ''}, clearance ${fmt(doc.replay.clearance)}, drawn dotted in the arena`);
    $('btn-replay-hide').hidden = false;
    redraw();
  } catch (err) {
    show(`robustness: the replay failed: ${err.message}`, true);
  }
}

/// The arena's hook: the replayed run to draw (null for none), faded once the design changed;
/// also fades the table of an earlier design.
export function getOverlay() {
  if (!study) return null;
  const stale = designKey(state.scenario) !== study.key;
  $('robust-panel').classList.toggle('stale', stale);
  $('rb-stale').hidden = !stale;
  if (replay) replay.stale = stale;
  return replay;
}

/// `render` redraws the arena.
export function wireRobustness(render) {
  redraw = render;
  $('btn-robust').addEventListener('click', runStudy);
  $('btn-robust-cancel').addEventListener('click', cancelStudy);
  $('rb-quantity').addEventListener('change', renderHistogram);
  $('btn-replay-hide').addEventListener('click', () => { replay = null; $('btn-replay-hide').hidden = true; redraw(); });
}
