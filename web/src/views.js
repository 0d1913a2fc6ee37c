// The views the state is drawn in: the arena editor, the plots, and the 3-D tube, loaded the
// first time its tab is shown and redrawn there only when it has missed a result.
import { Arena } from './arena.js';
import { Plots } from './plots.js';
import { probe, state, tMax } from './state.js';
import { $ } from './util.js';
import { keepAddress } from './persistence.js';

export let arena = null, plots = null;
let tube = null, tubeDirty = true, pendingCamera = null;

// `callbacks`: what the arena calls on an edit (see Arena).
export function createViews(callbacks) {
  arena = new Arena($('arena'), callbacks);
  plots = new Plots($('view-funnels'), $('view-input'));
  probe.funnelPlots = () => plots.plots.filter((p) => p.container === plots.fEl).map((p) => p.u);
  probe.inputPlots = () => plots.plots.filter((p) => p.container === plots.iEl).map((p) => p.u);
}

export async function showTube() {
  if (!tube) {
    const { Tube } = await import('./tube.js');
    tube = probe.tube = new Tube($('tube'));
    tube.controls.addEventListener('change', () => keepAddress());  // the camera is part of the view in the address
  }
  tube.resize();
  if (tubeDirty) { tube.update(state.scenario, state.result, state.run, tMax()); tubeDirty = false; }
  if (pendingCamera && tube.built) { tube.setCamera(pendingCamera); pendingCamera = null; }
  tube.setTime(state.time);
}
export function updateTube(tm) {
  if (tube && state.tab === 'tube') tube.update(state.scenario, state.result, state.run, tm);
  else tubeDirty = true;
}
export function setTubeTime(t) { if (tube && state.tab === 'tube') tube.setTime(t); }
export function presetTube(view) { if (tube) tube.preset(view); }
// The 3D camera as six numbers (position, then target), null before the tube was first shown
// unless one waits for it; a camera set before then is taken when it is.
export function tubeCamera() { return tube && tube.built ? tube.getCamera() : pendingCamera; }
export function setTubeCamera(cam) { if (tube && tube.built) tube.setCamera(cam); else pendingCamera = cam; }
export function tubeReady() { return Boolean(tube && tube.ok); }
// The tube as a PNG: { blob, width, height }. `size` is "2x" (the view as shown, twice the pixels
// each way) or "1600x1200" (that picture, the camera's framing kept). @pre tubeReady()
export function tubePng(size) {
  const times = /^(\d+)x$/.exec(size), shown = tube.shownSize();
  const [w, h] = times ? [shown.width * times[1], shown.height * times[1]] : size.split('x').map(Number);
  return tube.toPng(Math.round(w), Math.round(h));
}
