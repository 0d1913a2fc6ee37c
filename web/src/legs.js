// A guided run's legs (issue 19) as the views draw them: each leg's samples in the run's
// trajectory and funnel, where it switches to the next, and the words its hover shows (one text
// for the arena and the 3D tube).
import { sampleAt } from './util.js';

// Sample times are written to 9 digits and the legs' times in full: "at" a leg's time is within
// that rounding (the decoder's rule, server/codec/result_decode.cpp).
const slack = (t) => 1e-8 * Math.max(1, Math.abs(t));

// The first index of increasing `ts` whose time is above `t` (after: true) or not below it.
function bound(ts, t, after) {
  let lo = 0, hi = ts.length;
  while (lo < hi) { const m = (lo + hi) >> 1; if (after ? ts[m] <= t : ts[m] < t) lo = m + 1; else hi = m; }
  return lo;
}

// The samples [from, to] of times `ts` that are the leg's: from the last one at its start (a
// switching state is written twice, the earlier leg's first) to the first one at its switch.
export function legSamples(ts, leg) {
  const from = Math.max(0, bound(ts, leg.t_begin + slack(leg.t_begin), true) - 1);
  const to = Math.min(ts.length - 1, bound(ts, leg.t_switch - slack(leg.t_switch), false));
  return { from, to };
}

// Where the run switches from each leg to the next: [{ i, t, x }] with the state at t_switch
// (the last leg has no switch), [] for a run without legs or a path.
export function switchPoints(run) {
  const legs = run && run.legs, tj = run && run.trajectory;
  if (!legs || !tj || !tj.t || tj.t.length < 2) return [];
  const out = [];
  legs.slice(0, -1).forEach((leg, i) => {
    const x = sampleAt(tj.t, tj.x, leg.t_switch);
    if (x) out.push({ i, t: leg.t_switch, x });
  });
  return out;
}

export const legTargetTitle = (i, n) => `leg ${i + 1} of ${n}: its target`;
export const legSwitchTitle = (i, n, leg) => `leg ${i + 1} of ${n}: switches at t = ${leg.t_switch.toFixed(2)} s`;
