// Playback: the scrubber's time in every view, and playing it forward.
import { state, tMax } from './state.js';
import { $ } from './util.js';
import { arena, plots, setTubeTime } from './views.js';
import { iterationPlotsTime } from './panels/iterations.js';
import { keepAddress } from './persistence.js';

export function setTime(t) {
  const tm = tMax();
  state.time = Math.max(0, Math.min(tm, t));
  $('time').value = String(state.time);
  $('time-label').textContent = `t = ${state.time.toFixed(2)} s`;
  arena.time = state.time;
  arena.render();
  plots.setTime(state.time);
  iterationPlotsTime(state.time);
  setTubeTime(state.time);
  keepAddress();
}
let playHandle = 0, playLast = 0;
export function togglePlay(force) {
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
