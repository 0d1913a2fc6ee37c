// Persistence: the design in localStorage (the next page opens it) and in the URL fragment
// #s=… (a share link) with the view shown (view-state.js): the address bar follows every edit
// and view change a moment after the last (one replaceState, never a history entry), and Share
// writes it at once and copies it.
import { state } from './state.js';
import { $, b64encode, b64decode, notAScenario } from './util.js';
import { loadScenario, loadedDesigns, restoreLoadedDesigns } from './history.js';
import { readView, restoreView, viewParams } from './view-state.js';

const STORE_KEY = 'funnelras.scenario.v1';
const LOADED_KEY = 'funnelras.loaded.v1';  // the designs as loaded, which file names compare with

function writeFragment(text, view = '') { history.replaceState(null, '', '#s=' + b64encode(text) + (view ? '&' + view : '')); }

export function persist() {
  const text = JSON.stringify(state.scenario);
  try {
    localStorage.setItem(STORE_KEY, text);
    localStorage.setItem(LOADED_KEY, JSON.stringify(loadedDesigns()));
  } catch { /* storage full or disabled */ }
  keepAddress(!state.editBase);  // a drag's or a slide's frames: once it rests
}
// The address bar rewritten now, or ADDRESS_MS after the last call (a drag, a slide or a
// playback calls it every frame).
const ADDRESS_MS = 250;
let addressTimer = 0;
export function keepAddress(now = false) {
  clearTimeout(addressTimer);
  if (now) writeAddress(); else addressTimer = setTimeout(writeAddress, ADDRESS_MS);
}
function writeAddress() {
  clearTimeout(addressTimer); addressTimer = 0;
  if (state.scenario) writeFragment(JSON.stringify(state.scenario), viewParams());
}
window.addEventListener('pagehide', () => { if (addressTimer) writeAddress(); });
// The design the share link in the address bar carries: null without one, else { scenario, view },
// or { damaged: why } for a link cut short, mistyped or not holding a scenario; `view` is
// readView's { view, damaged } of the parameters after it.
export function fromFragment() {
  const m = location.hash.match(/[#&]s=([^&]*)/);
  if (!m) return null;
  if (!/^[A-Za-z0-9_-]+$/.test(m[1])) return { damaged: 'it is not base64url text' };
  let text, sc;
  try { text = b64decode(m[1]); } catch { return { damaged: 'its text does not decode (cut short?)' }; }
  try { sc = JSON.parse(text); } catch { return { damaged: 'it does not hold JSON (cut short?)' }; }
  const why = notAScenario(sc);
  return why ? { damaged: why } : { scenario: sc, view: readView(location.hash) };
}
export function fromStorage() {
  try {
    const t = localStorage.getItem(STORE_KEY); const sc = t && JSON.parse(t);
    if (sc && !notAScenario(sc)) { restoreLoadedDesigns(JSON.parse(localStorage.getItem(LOADED_KEY) || '{}')); return sc; }
  } catch { /* below */ }
  return null;
}
// A damaged link loads nothing: a warning says so and what was opened instead (`kept`).
export function warnDamagedLink(why, kept) {
  const w = $('link-warning');
  w.querySelector('span').textContent = `this share link is damaged: ${why}; ${kept}`;
  w.hidden = false;
}
// A fragment edited or pasted into the address bar loads its design, then its view.
export function followFragment() {
  const link = fromFragment();
  if (!link) return;
  if (link.damaged) { warnDamagedLink(link.damaged, 'your design was kept'); return; }
  $('link-warning').hidden = true;
  if (JSON.stringify(link.scenario) !== JSON.stringify(state.scenario)) loadScenario(link.scenario);
  restoreView(link.view.view, link.view.damaged);
}
export async function share() {
  writeAddress();
  let note = 'link in the address bar';
  try { await navigator.clipboard.writeText(location.href); note = 'link copied'; } catch { /* clipboard not allowed */ }
  $('share-note').textContent = note;
  setTimeout(() => { $('share-note').textContent = ''; }, 2500);
}
