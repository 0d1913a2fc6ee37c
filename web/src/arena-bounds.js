// The bounds this arena sets on parameters (POST /api/v1/bounds: ρ∞ below the target's bound,
// μ below the room beside the obstacles): the sliders stop at a round value below them and the
// rows say why. Asked again a moment after each edit; the newest answer wins.
import { state, probe } from './state.js';
import { PARAM_GROUPS } from './params.js';
import { renderParams } from './panels/parameters.js';

const SETTLE_MS = 120;
let timer = 0, asked = 0;
export function scheduleArenaBounds() {
  clearTimeout(timer);
  timer = setTimeout(askBounds, SETTLE_MS);
}
async function askBounds() {
  const n = ++asked;
  let bounds;
  try {
    const res = await fetch('/api/v1/bounds', { method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(state.scenario) });
    // an arena with a problem of its own keeps the last bounds (the synthesis answer names it)
    if (!res.ok) return;
    bounds = (await res.json()).bounds;
  } catch { return; }
  if (n !== asked) return;
  const by = new Map(bounds.map((b) => [b.pointer, b]));
  for (const g of PARAM_GROUPS) for (const f of g.fields) f.arena = by.get(f.pointer) || null;
  probe.arenaBounds = bounds;
  renderParams();
}
