// The arena's view of the state space: a fit that frames it, a zoom about a point and a pan.
// The view is kept across redraws and resizes; loading another state space fits it again.
const PAD = 28;                     // pixels around the fitted state space (axis labels)
const ZOOM_MIN = 0.25, ZOOM_MAX = 500;

export class Camera {
  constructor() {
    this.zoom = 1;                  // scale over the fit
    this.center = null;             // the world point at the middle of the view; null: the state space's
    this.key = '';                  // the state space laid out last
    this.s = 100; this.ox = 0; this.oy = 0; this.w = 0; this.h = 0;
  }

  // Lays the view out for a w × h pixel viewport over the state space [lo, hi] (2-D).
  layout(w, h, lo, hi) {
    const key = JSON.stringify([lo, hi]);
    if (key !== this.key) { this.key = key; this.fit(); }
    const sw = hi[0] - lo[0] || 1, sh = hi[1] - lo[1] || 1;
    const fitScale = Math.min(Math.max(w - 2 * PAD, 10) / sw, Math.max(h - 2 * PAD, 10) / sh);
    const c = this.center || [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2];
    this.s = fitScale * this.zoom;
    this.w = w; this.h = h;
    this.ox = w / 2 - this.s * c[0];
    this.oy = h / 2 + this.s * c[1];
  }
  // Frames the whole state space again.
  fit() { this.zoom = 1; this.center = null; }
  get fitted() { return this.zoom === 1 && this.center === null; }

  // world <-> viewport pixels (y up in the world, down on the screen)
  X(x) { return this.ox + this.s * x; }
  Y(y) { return this.oy - this.s * y; }
  toWorld(px, py) { return [(px - this.ox) / this.s, (this.oy - py) / this.s]; }
  // The world rectangle in view: [[xmin, ymin], [xmax, ymax]].
  visible() { const a = this.toWorld(0, this.h), b = this.toWorld(this.w, 0); return [a, b]; }

  // Zooms by `factor` about the viewport point (px, py): the world point under it stays there.
  zoomAt(px, py, factor) {
    const z = Math.min(ZOOM_MAX, Math.max(ZOOM_MIN, this.zoom * factor));
    const f = z / this.zoom;
    if (f === 1) return;
    const p = this.toWorld(px, py), c = this.toWorld(this.w / 2, this.h / 2);
    this.center = [p[0] + (c[0] - p[0]) / f, p[1] + (c[1] - p[1]) / f];
    this.zoom = z;
    this.s *= f;
    this.place();
  }
  // Moves the view with the pointer by (dx, dy) pixels.
  panBy(dx, dy) {
    this.center = this.toWorld(this.w / 2 - dx, this.h / 2 - dy);
    this.place();
  }
  place() { this.ox = this.w / 2 - this.s * this.center[0]; this.oy = this.h / 2 + this.s * this.center[1]; }
}
