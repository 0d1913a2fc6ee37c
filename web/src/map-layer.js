// The "where it works" layer: the map of the design (POST /api/v1/map, a background job on the
// server) drawn under the arena, one pixel of one image a cell, coloured by outcome; the
// pointer over a cell names its numbers in the readout, and a click on it adds a start at its
// centre. A map answers the design it was asked for: after an edit it is drawn faded and the
// status says so, until it is asked again.
import { state } from './state.js';
import { $, clone, fmt } from './util.js';
import { round } from './arena.js';
import { commit } from './history.js';
import { select } from './panels/selection.js';
import { cancelJob, etaText, runJob } from './jobs.js';

const RGBA = { success: [46, 160, 67, 120], failed: [214, 39, 40, 120], stopped: [130, 130, 130, 110], no_path: [60, 40, 110, 120] };

let map = null;   // { n, lower, upper, cells, base, key, image, counts }
let job = null;   // the job being computed: { url, cancelled }
let redraw = () => {};

// What a map depends on: everything but the name and the starts after the first (the other
// state components of every cell come from the first start).
function designKey(sc) {
  const { name, starts, ...rest } = sc;
  return JSON.stringify({ ...rest, first: (starts || [])[0] });
}

function show(text, error = false) {
  const out = $('map-status');
  out.textContent = text;
  out.classList.toggle('error', error);
  out.hidden = !text;
}

function countsText(c) {
  const n = (k) => c[k] || 0;
  const parts = [`${n('success')} succeed`, `${n('failed')} fail`];
  if (n('stopped')) parts.push(`${n('stopped')} stopped by the cell budget`);
  if (n('no_path')) parts.push(`${n('no_path')} with no path in the free space`);
  if (n('rejected')) parts.push(`${n('rejected')} inside an obstacle`);
  if (n('not_attempted')) parts.push(`${n('not_attempted')} not attempted`);
  return parts.join(', ');
}

// The cells as an n × n image (row 0 at the bottom, as the arena's y axis runs up).
function imageOf(n, cells) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = n;
  const ctx = canvas.getContext('2d');
  const img = ctx.createImageData(n, n);
  cells.forEach((cell, c) => {
    const rgba = RGBA[cell.status];
    if (!rgba) return;  // rejected (an obstacle is drawn there) or not attempted: clear
    const row = Math.floor(c / n), col = c % n;
    img.data.set(rgba, 4 * ((n - 1 - row) * n + col));
  });
  ctx.putImageData(img, 0, 0);
  return canvas.toDataURL('image/png');
}

function cellAt(p) {
  if (!map) return null;
  const col = Math.floor((p[0] - map.lower[0]) / (map.upper[0] - map.lower[0]) * map.n);
  const row = Math.floor((p[1] - map.lower[1]) / (map.upper[1] - map.lower[1]) * map.n);
  if (col < 0 || row < 0 || col >= map.n || row >= map.n) return null;
  return { index: row * map.n + col, centre: [0, 1].map((k) => map.lower[k] + ((k ? row : col) + 0.5) * (map.upper[k] - map.lower[k]) / map.n) };
}

/// The arena's hooks: the layer to draw, the text for the pointer at p, a click at p.
export const mapHooks = {
  getMap() {
    if (!map) return null;
    const stale = designKey(state.scenario) !== map.key;
    if (stale !== map.stale && !job) {
      map.stale = stale;
      show(stale ? `${map.text} — of an earlier design: press Where it works again` : map.text);
    }
    return map;
  },
  mapText(p) {
    const at = cellAt(p);
    if (!at) return '';
    const cell = map.cells[at.index];
    const what = cell.status === 'success'
      ? `success with ${cell.iterations || 'no'} circumvent${cell.iterations === 1 ? '' : 's'}, reach ${fmt(cell.reach_time)} s, clearance ${fmt(cell.clearance)}, max |u| ${fmt(cell.max_input, 4)}`
      : cell.status === 'rejected' ? `rejected: ${cell.reason || 'inside an obstacle'}`
        : cell.status === 'no_path' ? cell.reason : cell.status.replace('_', ' ');
    return `cell ${at.index}: ${what} (click: add a start here)`;
  },
  mapClick(p) {
    const at = cellAt(p);
    if (!at) return false;
    const start = [...at.centre.map(round), ...map.base.slice(2)];
    commit((s) => { s.starts.push(start); });
    select({ kind: 'start', index: state.scenario.starts.length - 1 });
    return true;
  },
};

/// Asks the server for the map of the design shown over an n × n grid, and draws it.
export async function computeMap(n) {
  if (job) await cancelMap();
  const sc = clone(state.scenario);
  const key = designKey(sc);
  const current = { url: null, cancelled: false };
  job = current;
  $('btn-map-cancel').hidden = false;
  show(`where it works: starting a ${n} × ${n} map…`);
  try {
    const done = await runJob('/api/v1/map', { scenario: sc, grid: n, components: [0, 1] }, current, (s) => {
      $('map-status').dataset.job = current.url;
      show(`where it works: ${s.done} of ${s.total} cells${etaText(s)}`);
    });
    if (!done) return;
    $('map-status').dataset.job = current.url;
    const doc = done.result;
    map = { n: doc.grid.n, lower: doc.grid.lower, upper: doc.grid.upper, cells: doc.cells, base: doc.base_state,
      key, stale: false, counts: doc.counts, image: imageOf(doc.grid.n, doc.cells),
      text: `where it works (${n} × ${n}${done.state === 'cancelled' ? ', cancelled' : ''}): ${countsText(doc.counts)}` };
    $('btn-map-hide').hidden = false;
    show(map.text);
    redraw();
  } catch (err) {
    if (!current.cancelled) show(`where it works: ${err.message}`, true);
  } finally {
    if (job === current) { job = null; $('btn-map-cancel').hidden = true; }
  }
}

/// Stops the map being computed; the server keeps its cells done.
export async function cancelMap() {
  const current = job;
  if (!current) return;
  job = null;
  $('btn-map-cancel').hidden = true;
  show('where it works: cancelled');
  await cancelJob(current);
}

export function hideMap() {
  map = null;
  $('btn-map-hide').hidden = true;
  show('');
  redraw();
}

/// `render` redraws the arena; the status line notes a map gone stale after an edit.
export function wireMap(render) {
  redraw = render;
  $('btn-map').addEventListener('click', () => computeMap(Number($('map-grid').value)));
  $('btn-map-cancel').addEventListener('click', cancelMap);
  $('btn-map-hide').addEventListener('click', hideMap);
}
