// Edits and their history: a discrete edit (commit), a continuous one (begin, live, end: one
// undo step for a whole drag or slide), undo, redo, and loading a scenario.
import { state, probe } from './state.js';
import { $, clone } from './util.js';
import { arena } from './views.js';
import { persist } from './persistence.js';
import { editEnded, scheduleSynthesis } from './scheduler.js';
import { scheduleArenaBounds } from './arena-bounds.js';
import { clearResult } from './results.js';
import { followSelection, renderSelection, validateSelection } from './panels/selection.js';
import { renderParams } from './panels/parameters.js';
import { setNote } from './note.js';

export function markEdit() {
  setNote('');  // a refusal's reason goes with the next edit that is made
  state.version++;
  probe.editAt.set(state.version, performance.now());
  persist();
  scheduleSynthesis();
  scheduleArenaBounds();
}
export function commit(mutator) {            // one discrete, undoable edit
  const before = clone(state.scenario);
  mutator(state.scenario);
  if (JSON.stringify(before) === JSON.stringify(state.scenario)) return;
  state.undo.push(before); state.redo = [];
  afterChange();
}
export function beginEdit() { if (!state.editBase) state.editBase = clone(state.scenario); }
export function liveEdit(mutator) { mutator(state.scenario); arena.render(); renderSelection(); markEdit(); }
export function endEdit() {
  if (!state.editBase) return;
  if (JSON.stringify(state.editBase) !== JSON.stringify(state.scenario)) { state.undo.push(state.editBase); state.redo = []; }
  state.editBase = null;
  editEnded();  // the release's request first: the buttons and panels are redrawn while it is out
  updateHistoryButtons(); renderParams();
}
export function afterChange() {
  document.title = `${scenarioName()} · FunnelRAS studio`;
  // the example picker shows the design loaded (its first, hidden option), not a prompt
  $('example-picker').options[0].textContent = scenarioName();
  updateHistoryButtons();
  validateSelection();
  arena.render(); renderSelection(); renderParams();
  markEdit();
}
export const scenarioName = () => (state.scenario && state.scenario.name) || 'untitled';
// The design as files name it: the scenario's name, "-edited" once it differs from the design
// loaded under that name (an undo back to it drops the suffix again). The loaded designs are
// kept with the saved one (persistence.js), the last few names.
const loadedText = new Map();
export function designName() {
  const name = scenarioName();
  return loadedText.get(name) === JSON.stringify(state.scenario) ? name : `${name}-edited`;
}
export function markLoaded(sc) {
  const name = (sc && sc.name) || 'untitled';
  loadedText.delete(name);
  loadedText.set(name, JSON.stringify(sc));
  while (loadedText.size > 8) loadedText.delete(loadedText.keys().next().value);
}
export const loadedDesigns = () => Object.fromEntries(loadedText);
export function restoreLoadedDesigns(designs) {
  for (const [name, text] of Object.entries(designs || {})) if (typeof text === 'string') loadedText.set(name, text);
}
export function undo() {
  if (state.editBase) endEdit();
  if (!state.undo.length) return;
  state.redo.push(clone(state.scenario));
  restore(state.undo.pop());
}
export function redo() {
  if (!state.redo.length) return;
  state.undo.push(clone(state.scenario));
  restore(state.redo.pop());
}
// An undo or redo across a load (another name) is a load too: the result drawn is not its.
// The selection stays on its object (or clears when the step removed it).
function restore(sc) {
  const another = sc.name !== state.scenario.name;
  if (another) state.selection = null; else followSelection(state.scenario, sc);
  state.scenario = sc;
  if (another) { state.loadVersion = state.version + 1; clearResult(); }
  afterChange();
}
export function updateHistoryButtons() {
  $('btn-undo').disabled = state.undo.length === 0;
  $('btn-redo').disabled = state.redo.length === 0;
  $('btn-delete').disabled = !state.selection || state.selection.kind === 'target';
}
export function loadScenario(sc, { undoable = true } = {}) {
  if (undoable && state.scenario) { state.undo.push(clone(state.scenario)); state.redo = []; }
  state.scenario = sc;
  markLoaded(sc);
  state.selection = null; state.run = 0; state.iter = 0;
  state.loadVersion = state.version + 1;  // afterChange's markEdit makes it
  clearResult();
  afterChange();
}
