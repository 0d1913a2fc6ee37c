// FunnelRAS studio: wires the modules to the page and starts. State (state.js), synthesis
// requests (scheduler.js) and their answers (results.js), edits and undo/redo (history.js),
// persistence and share links (persistence.js), the panels (panels/), playback, tabs,
// import/export (io.js), arena tools (tools.js), keyboard shortcuts (keys.js), the views
// pane's size (pane.js), the where-it-works map (map-layer.js) and the robustness study
// (robustness-panel.js).
import { state } from './state.js';
import { $ } from './util.js';
import { arena, createViews, presetTube } from './views.js';
import { setStatus } from './status.js';
import { redrawResult } from './results.js';
import { afterChange, beginEdit, commit, endEdit, liveEdit, loadScenario, markLoaded, redo, scenarioName, undo } from './history.js';
import { followFragment, fromFragment, fromStorage, share, warnDamagedLink } from './persistence.js';
import { restoreView } from './view-state.js';
import { select } from './panels/selection.js';
import { buildParams } from './panels/parameters.js';
import { togglePlay, setTime } from './playback.js';
import { wireTabs } from './tabs.js';
import { doExport, downloadController, importFile, saveTubePng } from './io.js';
import { addAt, addPolygon, deleteSelection, deleteVertex, setTool, snapValue } from './tools.js';
import { setNote } from './note.js';
import { wireKeys } from './keys.js';
import { wirePane } from './pane.js';
import { mapHooks, wireMap } from './map-layer.js';
import { getOverlay, wireRobustness } from './robustness-panel.js';

createViews({
  getScenario: () => state.scenario, getSelection: () => state.selection, beginEdit, liveEdit, endEdit, select,
  addAt, addPolygon, deleteVertex, snapValue, snapPoint: (p) => [snapValue(p[0]), snapValue(p[1])],
  readout: (text) => { $('arena-readout').textContent = text; }, note: setNote, ...mapHooks, getOverlay,
});
wireMap(() => arena.render());
wireRobustness(() => arena.render());

wireKeys();
document.querySelectorAll('[data-tool]').forEach((b) => b.addEventListener('click', () => setTool(b.dataset.tool)));
$('btn-fit').addEventListener('click', () => arena.fitView());
$('sweep').addEventListener('change', (e) => { arena.showSweep = e.target.checked; arena.render(); });
$('btn-undo').addEventListener('click', undo);
$('btn-redo').addEventListener('click', redo);
$('btn-delete').addEventListener('click', deleteSelection);
$('btn-defaults').addEventListener('click', () => commit((s) => { delete s.params; }));
$('btn-import').addEventListener('click', () => $('import-file').click());
$('import-file').addEventListener('change', (e) => { const f = e.target.files[0]; if (f) importFile(f); e.target.value = ''; });
$('export-picker').addEventListener('change', (e) => { const k = e.target.value; e.target.value = ''; if (k) doExport(k); });
$('btn-controller').addEventListener('click', downloadController);
$('btn-share').addEventListener('click', share);
$('time').addEventListener('input', (e) => setTime(Number(e.target.value)));
$('btn-play').addEventListener('click', () => togglePlay());
$('run-picker').addEventListener('change', (e) => { state.run = Number(e.target.value); state.iter = 0; redrawResult(); });
wireTabs();
document.querySelectorAll('[data-view]').forEach((b) => b.addEventListener('click', () => presetTube(b.dataset.view)));
$('btn-tube-png').addEventListener('click', saveTubePng);
wirePane();
$('example-picker').addEventListener('change', async (e) => {
  const name = e.target.value;
  if (!name) return;
  try {
    const res = await fetch(`/api/v1/examples/${encodeURIComponent(name)}`);
    if (!res.ok) throw new Error(`HTTP ${res.status}`);
    loadScenario(await res.json());
  } catch (err) { setStatus(`could not load example ${name}: ${err.message}`, true); }
  e.target.value = '';  // back to the hidden first option, which names the design: picking the same example again reloads it
});
window.addEventListener('hashchange', followFragment);
$('link-warning').querySelector('button').addEventListener('click', () => { $('link-warning').hidden = true; });

async function start() {
  buildParams();
  setTool('select');
  const list = fetch('/api/v1/examples').then((r) => r.json()).then((ex) => {
    const p = $('example-picker');
    p.innerHTML = '<option value="" hidden></option>';
    p.options[0].textContent = scenarioName();
    for (const x of ex) { const o = document.createElement('option'); o.value = x.name; o.textContent = x.name; o.title = x.description || ''; p.appendChild(o); }
  }).catch(() => {});
  // a share link, else the last design, else paper-fig; a damaged link opens the one it would
  // replace and says so
  const link = fromFragment();
  let sc = link && link.scenario, kept = 'your saved design was kept';
  if (!sc) sc = fromStorage();
  if (link && link.scenario) markLoaded(sc);
  if (!sc) {
    kept = 'no design was saved here, so the paper-fig example was opened';
    try { const r = await fetch('/api/v1/examples/paper-fig'); if (r.ok) { sc = await r.json(); markLoaded(sc); } } catch { /* below */ }
  }
  if (link && link.damaged) warnDamagedLink(link.damaged, kept);
  if (!sc) { setStatus('could not load the paper-fig example', true); return; }
  state.scenario = sc;
  afterChange();
  if (link && link.scenario) restoreView(link.view.view, link.view.damaged);
  await list;
}
start();
