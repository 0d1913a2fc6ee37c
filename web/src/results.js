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

// Answers to requests sent before the last load are another scenario's: not drawn.
const fromAnotherScenario = (version) => version < state.loadVersion;

export function onResult(result, version, rtt) {
  if (fromAnotherScenario(version)) return;
  state.result = result; state.resultVersion = version;
  markStale(false);
  showErrors([]);
  const runs = result.runs;
  const ok = runs.filter((r) => r.status === 'success').length;
  const ms = result.timing && typeof result.timing.total_ms === 'number' ? result.timing.total_ms : rtt;
  answerStatus(`last synthesis took ${ms.toFixed(1)} ms, ${ok}/${runs.length} runs succeeded` +
    (result.warnings && result.warnings.length ? ` · ${result.warnings.length} warning(s): ${result.warnings.join('; ')}` : ''), false, version);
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

export function onProblem(json, status, text, version) {
  if (fromAnotherScenario(version)) return;
  markStale(true);
  const errors = json && Array.isArray(json.errors) && json.errors.length ? json.errors
    : [{ pointer: '', message: (json && (json.detail || json.title)) || text || `HTTP ${status}` }];
  showErrors(errors);
  answerStatus(`the server rejected the scenario (${status}): ${errors.map((e) => (e.pointer ? e.pointer + ': ' : '') + e.message).join('; ')}`, true, version);
  if (state.result) arena.render(); else redrawResult();  // a loaded scenario rejected: the empty views say so
  probe.draws++; probe.drawnVersion = version;
}

export function redrawResult() {
  arena.result = state.result;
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
  updateTube(tm);
  setTime(state.time);
}

// A new scenario (a load): nothing of the previous one's result stays drawn.
export function clearResult() {
  state.result = null; state.resultVersion = -1;
  markStale(false);
  showErrors([]);
  redrawResult();
}

// The drawn result is for an older version: pending (a request out for a while) or stale (the
// newest version was rejected). Both fade the runs in the arena, the plots, the tube and the
// runs table (style.css).
function markStale(on) { state.stale = on; document.body.classList.toggle('result-stale', on); }
export function setPending(on) {
  probe.pending = on;
  document.body.classList.toggle('result-pending', on);
  $('spinner').hidden = !on;
  if (on) setStatus('synthesizing…');
}
// An answer to an older version while the newest is pending does not claim the status line.
function answerStatus(text, error, version) {
  if (probe.pending && version !== state.version) setStatus('synthesizing…');
  else setStatus(text, error);
}
