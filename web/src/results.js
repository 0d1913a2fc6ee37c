// A synthesis answer shown: a result in every view, or the server's problem next to its fields;
// a result drawn for an older version shown as pending or stale (faded), never another
// scenario's result.
import { state, probe, tMax } from './state.js';
import { $ } from './util.js';
import { arena, plots, updateTube } from './views.js';
import { setStatus } from './status.js';
import { markPointer, showErrors } from './errors.js';
import { renderRuns } from './panels/runs.js';
import { renderIterations } from './panels/iterations.js';
import { setTime } from './playback.js';
import { viewOnResult } from './view-state.js';

// Answers to requests sent before the last load are another scenario's: not drawn.
const fromAnotherScenario = (version) => version < state.loadVersion;

// A streamed run's line arrived: the runs in so far are drawn (once a frame), the others shown
// pending: the drawn result's run of that start, faded, or a pending placeholder. Not before the
// request is PARTIAL_AFTER_MS old: an answer that comes whole by then is drawn once, not once a
// run (each draw holds the page for about 15 ms, and the answer's last line waits behind it).
const PARTIAL_AFTER_MS = 150;
let partialFrame = 0, partialTimer = 0, partial = null;
export function onRunArrived(result, index, version, sentAt = -Infinity) {
  if (fromAnotherScenario(version)) return;
  partial = { result, version };
  probe.runsArrived.push({ version, index, at: performance.now() });
  if (partialFrame || partialTimer) return;
  const wait = sentAt + PARTIAL_AFTER_MS - performance.now();
  if (wait > 0) partialTimer = setTimeout(() => { partialTimer = 0; partialFrame = requestAnimationFrame(drawPartial); }, wait);
  else partialFrame = requestAnimationFrame(drawPartial);
}
function cancelPartial() {
  if (partialFrame) { cancelAnimationFrame(partialFrame); partialFrame = 0; }
  if (partialTimer) { clearTimeout(partialTimer); partialTimer = 0; }
  partial = null;
}
function drawPartial() {
  partialFrame = 0;
  if (!partial || fromAnotherScenario(partial.version)) return;
  const { result, version } = partial;
  partial = null;
  const old = state.result && state.result.runs;
  const starts = (state.scenario && state.scenario.starts) || [];
  const runs = result.runs.map((r, k) => r || (old && old[k] && !old[k].pendingPlaceholder
    ? { ...old[k], pending: true }
    : { start: starts[k] || [], status: 'pending', pending: true, pendingPlaceholder: true, reason: null, iterations: 0,
      attempts: 0, circumvents: [], trajectory: { t: [], x: [], u: [] }, funnel: { t: [], lower: [], upper: [] }, metrics: {}, log: [] }));
  const arrived = result.runs.filter(Boolean);
  state.result = { ...result, runs, partial: true }; state.resultVersion = version;
  const ok = arrived.filter((r) => r.status === 'success').length;
  setPending(false);
  document.body.classList.add('result-partial');
  setStatus(`synthesizing… ${arrived.length}/${runs.length} runs in, ${ok} succeeded`);
  const drawable = (r) => r && !r.pending && r.trajectory && r.trajectory.t.length > 1;
  if (state.run >= runs.length) state.run = 0;
  if (!drawable(runs[state.run]) && !runs[state.run].pending) { const k = runs.findIndex(drawable); if (k >= 0) state.run = k; }
  const r0 = performance.now();
  redrawResult();
  probe.lastRenderMs = performance.now() - r0;
  probe.partialDraws++;
}
// The plots and the tube show one run: faded while that run is still to come.
function markShownPending() {
  const r = state.result && state.result.runs[state.run];
  document.body.classList.toggle('run-pending', Boolean(r && r.pending));
}

// `quickMs`: the answer was cut short by the edit's quick budget of that many ms, and the same
// version is being asked for again with the server's whole budget (scheduler.js).
export function onResult(result, version, rtt, quickMs = 0) {
  if (fromAnotherScenario(version)) return;
  cancelPartial();
  document.body.classList.remove('result-partial');
  state.result = result; state.resultVersion = version;
  markStale(false);
  showErrors([]);
  const runs = result.runs;
  const ok = runs.filter((r) => r.status === 'success').length;
  const ms = result.timing && typeof result.timing.total_ms === 'number' ? result.timing.total_ms : rtt;
  if (quickMs) {
    // The runs the quick budget cut short are not failures but still to come: drawn faded as
    // pending, without a failure's ring, until the whole budget's answer replaces them.
    const cut = runs.filter((r) => r.stopped || r.status === 'not_attempted');
    for (const r of cut) { r.pending = true; r.unfinished = true; }
    const stopped = cut.length;
    answerStatus(`first answer within ${(quickMs / 1000).toFixed(1)} s: ${ok}/${runs.length} runs succeeded, ${stopped} stopped; synthesizing on with the server's whole budget…`, false, version);
  } else {
    answerStatus(`last synthesis took ${ms.toFixed(1)} ms, ${ok}/${runs.length} runs succeeded` +
      (result.warnings && result.warnings.length ? ` · ${result.warnings.length} warning(s): ${result.warnings.join('; ')}` : ''), false, version);
  }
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
  viewOnResult(result);
}

export function onProblem(json, status, text, version) {
  if (fromAnotherScenario(version)) return;
  cancelPartial();
  document.body.classList.remove('result-partial', 'run-pending');
  if (state.result && state.result.partial) state.result = null;  // a stream cut short: nothing of it stays
  markStale(true);
  const errors = json && Array.isArray(json.errors) && json.errors.length ? json.errors
    : [{ pointer: '', message: (json && (json.detail || json.title)) || text || `HTTP ${status}` }];
  showErrors(errors);
  answerStatus(`the server rejected the scenario (${status}): ${errors.map((e) => (e.pointer ? e.pointer + ': ' : '') + e.message).join('; ')}`, true, version);
  if (state.result) arena.render(); else redrawResult();  // a loaded scenario rejected: the empty views say so
  probe.draws++; probe.drawnVersion = version;
}

export function redrawResult() {
  markShownPending();
  arena.result = state.result;
  arena.run = state.run;
  const tm = tMax();
  const slider = $('time');
  slider.max = String(tm || 1);
  slider.step = String((tm || 1) / 1000);
  if (state.time > tm) state.time = tm;
  arena.time = state.time;
  renderRuns();
  renderIterations();
  plots.update(state.result, state.run, tm);
  updateTube(tm);
  setTime(state.time);  // draws the arena too
}

// A new scenario (a load): nothing of the previous one's result stays drawn.
export function clearResult() {
  cancelPartial();
  document.body.classList.remove('result-partial', 'run-pending');
  state.result = null; state.resultVersion = -1;
  markStale(false);
  showErrors([]);
  redrawResult();
}

// The drawn result is for an older version: pending (a request out for a while) or stale (the
// newest version was rejected). Both fade the runs in the arena, the plots, the tube and the
// runs table (style.css).
function markStale(on) { state.stale = on; document.body.classList.toggle('result-stale', on); }
// `say`: whether the status line says "synthesizing…" (not when it already says why the drawn
// answer is being asked for again).
export function setPending(on, say = true) {
  // the newest edit's runs are streaming in: those still to come are faded, not the rest
  if (on && state.result && state.result.partial && state.resultVersion === state.version) return;
  probe.pending = on;
  document.body.classList.toggle('result-pending', on);
  $('spinner').hidden = !on;
  if (on && say) setStatus('synthesizing…');
}
// An answer to an older version while the newest is pending does not claim the status line.
function answerStatus(text, error, version) {
  if (probe.pending && version !== state.version) setStatus('synthesizing…');
  else setStatus(text, error);
}
