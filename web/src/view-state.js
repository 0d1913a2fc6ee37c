// The view a share link carries beside its design, as Foxglove's links keep a layout: the tab
// shown, the run chosen, the playback time and the 3D camera, as readable fragment parameters
// after the design (#s=…&tab=tube&run=T2&t=1.25&cam=x,y,z,tx,ty,tz: the camera's position, then
// the point it looks at). A link without them (every older one) opens its design as before; a
// part that does not read is ignored with a warning naming it, and the rest is applied.
import { state, probe } from './state.js';
import { $ } from './util.js';
import { TABS, showTab } from './tabs.js';
import { setTime } from './playback.js';
import { redrawResult } from './results.js';
import { setTubeCamera, tubeCamera } from './views.js';
import { keepAddress } from './persistence.js';

// Digits kept: a time to the scrubber's step, a camera close enough that the straight-down view
// (the top preset is 0.001 rad off it) stays off it.
const digits = (n) => (v) => +v.toPrecision(n);

// The view shown now, as fragment parameters.
// While a link's view waits for its result, its time is the one shown.
export function viewParams() {
  const time = pending && pending.time !== undefined ? pending.time : state.time;
  const p = [`tab=${state.tab}`, `run=T${state.run + 1}`, `t=${digits(5)(time)}`];
  const cam = tubeCamera();
  if (cam) p.push(`cam=${cam.map(digits(7)).join(',')}`);
  return p.join('&');
}

// The view parameters of a fragment: { view: { tab, run, time, camera } with the parts that
// read, damaged: why each other one does not }. Parameters it does not know (s=) are left alone.
export function readView(hash) {
  const view = {}, damaged = [];
  for (const part of hash.replace(/^#/, '').split('&')) {
    const eq = part.indexOf('='), key = part.slice(0, eq), raw = part.slice(eq + 1);
    if (!['tab', 'run', 't', 'cam'].includes(key)) continue;
    let v;
    try { v = decodeURIComponent(raw); } catch { damaged.push(`${key}= does not decode`); continue; }
    const shown = `${key}=${v.length > 40 ? v.slice(0, 40) + '…' : v}`;
    if (key === 'tab') {
      if (TABS.includes(v)) view.tab = v; else damaged.push(`${shown} is not a tab (${TABS.join(', ')})`);
    } else if (key === 'run') {
      const m = /^T([1-9][0-9]{0,5})$/.exec(v);
      if (m) view.run = Number(m[1]) - 1; else damaged.push(`${shown} is not a run (T1, T2, …)`);
    } else if (key === 't') {
      const t = /^[0-9]+(\.[0-9]+)?(e[-+]?[0-9]+)?$/i.test(v) ? Number(v) : NaN;
      if (Number.isFinite(t)) view.time = t; else damaged.push(`${shown} is not a time in seconds`);
    } else {
      const c = v.split(',').map((x) => (x.trim() === '' ? NaN : Number(x)));
      const ok = c.length === 6 && c.every(Number.isFinite) && (c[0] !== c[3] || c[1] !== c[4] || c[2] !== c[5]);
      if (ok) view.camera = c; else damaged.push(`${shown} is not a camera (six numbers: its position, then the point it looks at)`);
    }
  }
  return { view, damaged };
}

// The view a link asked for: the run and the camera now, the time once the result is drawn (it
// is clamped to the longest run), the tab now. `damaged`: the parts that were ignored.
let pending = null;
export function restoreView(view, damaged) {
  if (damaged.length) warnView(damaged.join('; '));
  if (view.run !== undefined) state.run = view.run;
  if (view.camera) setTubeCamera(view.camera);
  pending = view;
  if (view.tab) showTab(view.tab);
  keepAddress(true);  // the address keeps the link's view while its result is on the way
  if (state.result && !state.result.partial && state.resultVersion === state.version) viewOnResult(state.result);
}
// A whole result drawn: the time the link asked for, and a word if its run is not in it.
export function viewOnResult(result) {
  if (!pending) return;
  const view = pending;
  pending = null;
  if (view.run !== undefined && view.run >= result.runs.length) {
    warnView(`run=T${view.run + 1} is not in this design's result (${result.runs.length} run${result.runs.length > 1 ? 's' : ''})`);
  } else if (view.run !== undefined) {
    state.run = view.run;  // the result may have shown another (one with a path) meanwhile
    redrawResult();
  }
  if (view.time !== undefined) setTime(view.time);
}
function warnView(why) {
  const w = $('link-warning');
  w.querySelector('span').textContent = `this share link's view is damaged: ${why}; the design was loaded, and what could be read of the view`;
  w.hidden = false;
}

probe.view = () => ({ tab: state.tab, run: state.run, time: state.time, camera: tubeCamera() });
