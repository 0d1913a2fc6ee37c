// Import and export: the scenario and result as JSON, trajectories as CSV, the arena and the
// current tab as PNG, the selected run's controller as a C header; a scenario file (or an
// exported result, which embeds its scenario) imported as an undoable load. Files are named
// after the design: the scenario's name, with "-edited" once it differs from what was loaded.
import { state } from './state.js';
import { $, download, notAScenario } from './util.js';
import { plots, tubePng, tubeReady } from './views.js';
import { designName, loadScenario } from './history.js';
import { setStatus } from './status.js';

// What the current tab's PNG is of, or null when the tab is not a picture (the iterations log).
export function tabPicture(tab) {
  return { funnels: 'funnel plots', input: 'input plots', tube: '3D tube' }[tab] || null;
}

// The trajectories, a row a sample: the run, its status, t, the state, the input and the
// funnel's bounds on each constrained component at that sample (the result samples both at the
// same times). Two comment lines say what the columns are and their units.
function csvOfResult() {
  const r = state.result;
  if (!r) return '';
  const run0 = r.runs.find((x) => x.trajectory && x.trajectory.t.length);
  const n = run0 ? run0.trajectory.x[0].length : 0, m = run0 && run0.trajectory.u[0] ? run0.trajectory.u[0].length : 0;
  const nc = run0 && run0.funnel && run0.funnel.lower.length ? run0.funnel.lower[0].length : 0;
  const count = (k, f) => Array.from({ length: k }, (_, i) => f(i + 1));
  const head = ['run', 'status', 't [s]', ...count(n, (i) => `x${i}`), ...count(m, (i) => `u${i}`),
    ...count(nc, (i) => [`x${i} lower`, `x${i} upper`]).flat()];
  const lines = [
    `# FunnelRAS trajectories of ${JSON.stringify(designName())} (${r.format || 'funnel-ras-result/1'}), ${r.runs.length} runs`,
    `# t in seconds; x1..x${n} the state and u1..u${m} the input in the scenario's own units; xi lower/upper: the funnel's bounds on xi at t`,
    head.join(','),
  ];
  r.runs.forEach((run, k) => {
    const tj = run.trajectory, f = run.funnel;
    const same = f && f.t.length === tj.t.length;
    for (let j = 0; j < tj.t.length; j++) {
      const bounds = same ? f.lower[j].flatMap((lo, i) => [lo, f.upper[j][i]]) : new Array(2 * nc).fill('');
      lines.push([k + 1, run.status, tj.t[j], ...tj.x[j], ...(tj.u[j] || []), ...bounds].join(','));
    }
  });
  return lines.join('\n') + '\n';
}
// The arena as drawn, without what is there only to edit it: the selection's handles and
// highlight, a polygon in progress, the drop preview.
async function arenaPng() {
  const svg = $('arena');
  const r = svg.getBoundingClientRect();
  const copy = svg.cloneNode(true);
  for (const e of copy.querySelectorAll('.a-handle, .a-draft, .a-draft-vertex, .a-preview')) e.remove();
  for (const e of copy.querySelectorAll('.a-sel')) e.classList.remove('a-sel');
  copy.setAttribute('xmlns', 'http://www.w3.org/2000/svg');
  copy.setAttribute('width', r.width); copy.setAttribute('height', r.height);
  const css = await (await fetch('/style.css')).text();
  const style = document.createElementNS('http://www.w3.org/2000/svg', 'style');
  style.textContent = css.split('\n').filter((l) => l.startsWith('.a-')).join('\n').replace(/var\(--[a-z]+\)/g, '#444');
  copy.insertBefore(style, copy.firstChild);
  const url = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(new XMLSerializer().serializeToString(copy));
  const img = new Image();
  await new Promise((ok, bad) => { img.onload = ok; img.onerror = bad; img.src = url; });
  const c = document.createElement('canvas');
  c.width = r.width * 2; c.height = r.height * 2;
  const ctx = c.getContext('2d');
  ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, c.width, c.height);
  ctx.scale(2, 2); ctx.drawImage(img, 0, 0);
  return new Promise((ok) => c.toBlob(ok, 'image/png'));
}
export async function doExport(kind) {
  const name = designName();
  // the result drawn is for the design shown (a pending or stale one is not exported as its)
  const result = state.result && !state.result.partial && state.resultVersion === state.version ? state.result : null;
  const noResult = () => setStatus(`no ${kind === 'csv' ? 'trajectories' : 'result'} to export: the design shown has no answer yet`, true);
  if (kind === 'scenario') download(`${name}.json`, JSON.stringify(state.scenario, null, 2) + '\n', 'application/json');
  else if (kind === 'result') {
    if (!result) { noResult(); return; }
    download(`${name}.result.json`, JSON.stringify({ ...result, scenario: state.scenario }, null, 2) + '\n', 'application/json');
  } else if (kind === 'csv') {
    if (!result) { noResult(); return; }
    download(`${name}.trajectories.csv`, csvOfResult(), 'text/csv');
  } else if (kind === 'arena-png') download(`${name}.arena.png`, await arenaPng());
  else if (kind === 'plots-png') {
    if (!tabPicture(state.tab)) { setStatus('the Iterations tab is a log, not a picture: export the result JSON for it', true); return; }
    if (state.tab === 'tube') { await saveTubePng(); return; }
    const c = plots.toCanvas($(`view-${state.tab}`));
    if (c) c.toBlob((b) => download(`${name}.${state.tab}.png`, b), 'image/png');
  }
}
// The 3D view as a PNG of the size picked beside its Save button; the status says when the
// browser drew it smaller than asked (it caps WebGL's drawing buffer).
export async function saveTubePng() {
  if (!tubeReady()) return;
  const size = $('tube-png-size').value;
  const { blob, width, height } = await tubePng(size);
  download(`${designName()}.tube.png`, blob);
  if (!/x$/.test(size) && size !== `${width}x${height}`) setStatus(`the browser drew the 3D view at ${width}×${height}, not ${size.replace('x', '×')}`, true);
}
// The selected run's controller as a C99 header (POST /api/v1/export; the server synthesizes
// the scenario again, deterministically, so the body stays small). A run that did not succeed
// is not exported: the server's first successful run is, or the refusal is shown.
export async function downloadController() {
  const runs = (state.result && state.result.runs) || [];
  const body = { scenario: state.scenario };
  const chosen = runs[state.run] && runs[state.run].status === 'success';
  if (chosen) body.run = state.run;
  setStatus('exporting the controller…');
  try {
    const res = await fetch('/api/v1/export', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
    if (!res.ok) {
      let problem = null;
      try { problem = await res.json(); } catch { /* not JSON */ }
      const e = problem && problem.errors && problem.errors[0];
      setStatus(`controller not exported: ${e ? `${e.pointer ? e.pointer + ': ' : ''}${e.message}` : `HTTP ${res.status}`}`, true);
      return;
    }
    const m = (res.headers.get('Content-Disposition') || '').match(/filename="([^"]+)"/);
    const name = m ? m[1] : 'controller.h';
    download(name, await res.blob());
    setStatus(`${name}: the controller of ${chosen ? `run T${state.run + 1}` : 'the first successful run'}`);
  } catch (err) { setStatus(`controller export failed: ${err.message}`, true); }
}
export async function importFile(file) {
  try {
    const text = JSON.parse(await file.text());
    // an exported result carries the scenario it answers
    const sc = text && typeof text === 'object' && typeof text.format === 'string' && text.format.startsWith('funnel-ras-result/') && text.scenario ? text.scenario : text;
    const why = notAScenario(sc);
    if (why) throw new Error(why);
    loadScenario(sc);
    setStatus(`imported ${file.name}`);
  } catch (e) { setStatus(`import failed: ${e.message}`, true); }
}
