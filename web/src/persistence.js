// Persistence: the design in localStorage (the next page opens it) and in the URL fragment
// #s=… (a share link).
import { state } from './state.js';
import { $, b64encode, b64decode } from './util.js';
import { loadScenario } from './history.js';

const STORE_KEY = 'funnelras.scenario.v1';

function writeFragment(text) { history.replaceState(null, '', '#s=' + b64encode(text)); }

export function persist() {
  const text = JSON.stringify(state.scenario);
  try { localStorage.setItem(STORE_KEY, text); } catch { /* storage full or disabled */ }
  writeFragment(text);
}
export function fromFragment() {
  const m = location.hash.match(/[#&]s=([A-Za-z0-9_-]+)/);
  if (!m) return null;
  try { return JSON.parse(b64decode(m[1])); } catch { return null; }
}
export function fromStorage() {
  try { const t = localStorage.getItem(STORE_KEY); if (t) return JSON.parse(t); } catch { /* below */ }
  return null;
}
// A fragment edited or pasted into the address bar loads its design.
export function followFragment() {
  const sc = fromFragment();
  if (sc && JSON.stringify(sc) !== JSON.stringify(state.scenario)) loadScenario(sc);
}
export async function share() {
  writeFragment(JSON.stringify(state.scenario));
  let note = 'link in the address bar';
  try { await navigator.clipboard.writeText(location.href); note = 'link copied'; } catch { /* clipboard not allowed */ }
  $('share-note').textContent = note;
  setTimeout(() => { $('share-note').textContent = ''; }, 2500);
}
