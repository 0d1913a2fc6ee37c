// Import and export: the scenario and result as JSON, trajectories as CSV, the arena and the
// current tab as PNG, the selected run's controller as a C header; a scenario file imported
// as an undoable load.
import { state } from './state.js';
import { $, download, notAScenario } from './util.js';
import { plots, tubePng, tubeReady } from './views.js';
import { loadScenario } from './history.js';
import { setStatus } from './status.js';

function csvOfResult() {
  const r = state.result;
  if (!r) return '';
  const run0 = r.runs.find((x) => x.trajectory && x.trajectory.t.length);
  const n = run0 ? run0.trajectory.x[0].length : 0, m = run0 && run0.trajectory.u[0] ? run0.trajectory.u[0].length : 0;
  const head = ['run', 't', ...Array.from({ length: n }, (_, i) => `x${i + 1}`), ...Array.from({ length: m }, (_, i) => `u${i + 1}`)];
  const lines = [head.join(',')];
  r.runs.forEach((run, k) => {
    const tj = run.trajectory;
    for (let j = 0; j < tj.t.length; j++) lines.push([k + 1, tj.t[j], ...tj.x[j], ...(tj.u[j] || [])].join(','));
  });
  return lines.join('\n') + '\n';
}
async function arenaPng() {
  const svg = $('arena');
  const r = svg.getBoundingClientRect();
  const copy = svg.cloneNode(true);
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
  const name = (state.scenario && state.scenario.name) || 'scenario';
  if (kind === 'scenario') download(`${name}.json`, JSON.stringify(state.scenario, null, 2) + '\n', 'application/json');
  else if (kind === 'result') { if (state.result) download(`${name}.result.json`, JSON.stringify(state.result, null, 2) + '\n', 'application/json'); }
  else if (kind === 'csv') { if (state.result) download(`${name}.trajectories.csv`, csvOfResult(), 'text/csv'); }
  else if (kind === 'arena-png') download(`${name}.arena.png`, await arenaPng());
  else if (kind === 'plots-png') {
    if (state.tab === 'tube' && tubeReady()) download(`${name}.tube.png`, await tubePng());
    else {
      const c = plots.toCanvas($(state.tab === 'input' ? 'view-input' : 'view-funnels'));
      if (c) c.toBlob((b) => download(`${name}.${state.tab === 'input' ? 'input' : 'funnels'}.png`, b), 'image/png');
    }
  }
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
    const sc = JSON.parse(await file.text());
    const why = notAScenario(sc);
    if (why) throw new Error(why);
    loadScenario(sc);
    setStatus(`imported ${file.name}`);
  } catch (e) { setStatus(`import failed: ${e.message}`, true); }
}
