// The scenario's `params` panel, made from the server's parameter table (GET /api/v1/params:
// the engine's one table of every field's pointer, default, valid range, unit and meaning,
// with its label and slider), so the page never keeps a copy of its own.
// scale: 'log' for values that span decades; integer: whole numbers only.
async function loadParamTable() {
  const res = await fetch('/api/v1/params', { headers: { Accept: 'application/json' } });
  if (!res.ok) throw new Error(`GET /api/v1/params: ${res.status}`);
  return res.json();
}

function fieldOf(row) {
  const f = { name: row.name, label: row.label, unit: row.unit, help: row.help, rule: row.rule, pointer: row.pointer };
  if (row.kind === 'choice') {
    f.options = row.schema.enum;
    f.def = row.default;
    return f;
  }
  Object.assign(f, { min: row.slider.min, max: row.slider.max, step: row.slider.step });
  if (row.slider.log) f.scale = 'log';
  if (row.kind === 'integer') f.integer = true;
  if (row.default_per_longest_side) {
    f.defFrom = (scenario) => row.default_per_longest_side * longestSide(scenario);
    f.defText = row.default_note;
  }
  f.def = row.default === null ? defaultOf(f, null) : row.default;
  return f;
}

export const PARAM_GROUPS = (await loadParamTable()).groups.map((g) => ({
  group: g.name, title: g.title, fields: g.fields.map(fieldOf),
}));

// Slider position (0..1000) <-> value.
function longestSide(scenario) {
  const x = scenario && scenario.state_space;
  if (!x || !Array.isArray(x.lower) || !Array.isArray(x.upper)) return 5;
  return Math.max(...x.upper.map((u, i) => u - x.lower[i]));
}

// A field's default for this scenario: most are constants, the clearance scales with the arena.
export function defaultOf(f, scenario) {
  return f.defFrom ? Number(f.defFrom(scenario).toPrecision(6)) : f.def;
}

// The slider's right end: the table's, or the round value below the arena's bound (the fix a
// refusal offers) when that is lower.
export function sliderMax(f) {
  return f.arena && typeof f.arena.fix === 'number' && f.arena.fix < f.max ? Math.max(f.arena.fix, f.min * 1.01) : f.max;
}
export function toSlider(f, v) {
  const lo = f.min, hi = sliderMax(f);
  const c = Math.min(hi, Math.max(lo, v));
  if (f.scale === 'log') return Math.round(1000 * Math.log(c / lo) / Math.log(hi / lo));
  return Math.round(1000 * (c - lo) / (hi - lo));
}
export function fromSlider(f, s) {
  const p = s / 1000;
  const hi = sliderMax(f);
  let v = f.scale === 'log' ? f.min * Math.pow(hi / f.min, p) : f.min + p * (hi - f.min);
  if (s >= 1000) return hi;  // the right end is the round value itself
  if (f.integer) return Math.round(v);
  const digits = Math.max(0, -Math.floor(Math.log10(Math.abs(v) || 1)) + 2);
  return Number(v.toFixed(Math.min(6, digits)));
}
