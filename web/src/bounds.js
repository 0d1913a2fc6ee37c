// Edits kept inside the state space: a body cannot be dragged, resized or placed out into the
// margin. A body that a scenario already places partly outside may stay where it is, but not go
// further out. In the arena's two drawn components.

const clamp = (v, a, b) => Math.min(b, Math.max(a, v));
const space = (sc) => [sc.state_space.lower, sc.state_space.upper];

// A start's margin from the faces (a start on a face is rejected by the clearance): 1% of the
// longest side.
function inset(sc) {
  const [lo, hi] = space(sc);
  return 0.01 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
}
// A point for a start (or a new body's centre): inside the state space by the inset, or no
// further out than `from` was (when given).
export function insidePoint(sc, p, from = null) {
  const [lo, hi] = space(sc), m = inset(sc);
  const f = from || [lo[0] + m, lo[1] + m];
  return [0, 1].map((k) => clamp(p[k], Math.min(lo[k] + m, f[k]), Math.max(hi[k] - m, f[k])));
}
// A point of a body's outline (a corner, a vertex): in the state space, or no further out than
// `from` was (when given).
export function clampPoint(sc, p, from = null) {
  const [lo, hi] = space(sc);
  const f = from || lo;
  return [0, 1].map((k) => clamp(p[k], Math.min(lo[k], f[k]), Math.max(hi[k], f[k])));
}
// The shift (dx, dy) of a body whose bounding box is [blo, bhi], cut so that the box stays in the
// state space (or goes no further out).
export function clampShift(sc, [dx, dy], blo, bhi) {
  const [lo, hi] = space(sc);
  const d = [dx, dy];
  return [0, 1].map((k) => clamp(d[k], Math.min(0, lo[k] - blo[k]), Math.max(0, hi[k] - bhi[k])));
}
// The shift that moves a new body with bounding box [blo, bhi] into the state space (its lower
// faces on the space's where it is larger than the space).
export function placeShift(sc, blo, bhi) {
  const [lo, hi] = space(sc);
  return [0, 1].map((k) => (blo[k] < lo[k] ? lo[k] - blo[k] : bhi[k] > hi[k] ? Math.max(hi[k] - bhi[k], lo[k] - blo[k]) : 0));
}
// The largest radius a disc centred at c may take in the state space (at least `r0`, its radius
// before the edit).
export function maxRadius(sc, c, r0) {
  const [lo, hi] = space(sc);
  return Math.max(r0, Math.min(c[0] - lo[0], hi[0] - c[0], c[1] - lo[1], hi[1] - c[1]));
}
// An obstacle's bounding box in the drawn components.
export function boundsOf(o) {
  if (o.shape === 'ball' || (o.center && !o.lower)) return [[o.center[0] - o.radius, o.center[1] - o.radius], [o.center[0] + o.radius, o.center[1] + o.radius]];
  if (o.vertices) {
    const xs = o.vertices.map((v) => v[0]), ys = o.vertices.map((v) => v[1]);
    return [[Math.min(...xs), Math.min(...ys)], [Math.max(...xs), Math.max(...ys)]];
  }
  return [o.lower, o.upper];
}
