// The studio's state: the scenario being designed, its last result, the undo and redo stacks,
// what is selected and shown; and the hooks tests and debugging read (window.__funnelras).
import { clone } from './util.js';

export const state = {
  scenario: null,
  result: null,          // last successful result
  resultVersion: -1,
  version: 0,            // bumps on every change of the scenario
  loadVersion: 0,        // the version the last load (example, import, link) made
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
export const probe = window.__funnelras = {
  requests: 0, draws: 0, drawnVersion: -1, lastLatencyMs: null, latencies: [],
  editAt: new Map(), getScenario: () => clone(state.scenario), getResult: () => state.result,
  get version() { return state.version; }, inFlight: false, maxInFlight: 0, openRequests: 0,
  aborted: 0,            // requests aborted because a newer edit superseded them
  refinements: 0,        // requests sent again with the whole budget after a quick answer was cut short
  quickBudgetMs: 0,      // the budget_ms of an edit's first request (scheduler.js)
  pending: false,        // the drawn result is shown as pending (faded, "synthesizing…")
  runsArrived: [],       // streamed run lines as they came: { version, index, at }
  partialDraws: 0,       // draws of a streamed result before its last line
  arenaBounds: null,     // the last bounds of POST /api/v1/bounds the sliders follow
  tube: null,            // the 3D view (tube.js) once its tab was shown
  funnelPlots: null,     // () => the funnel plots' uPlot instances (views.js)
  inputPlots: null,      // () => the input plots' uPlot instances
};

// The last time of the result's longest run, 0 without a result.
export function tMax() {
  const r = state.result;
  let m = 0;
  if (r) for (const run of r.runs) if (run.trajectory && run.trajectory.t.length) m = Math.max(m, run.trajectory.t[run.trajectory.t.length - 1]);
  return m;
}
