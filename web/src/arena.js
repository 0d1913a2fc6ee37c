// The arena: the state-space box to scale, obstacles, target, starts and trajectories, in SVG,
// with direct manipulation (drag bodies, corner / rim handles, Shift = one axis, snapping).
import { COLORS, sampleAt } from './util.js';

const NS = 'http://www.w3.org/2000/svg';
function el(name, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

export class Arena {
  // hooks: { getScenario, beginEdit(), liveEdit(mutator), endEdit(), select(sel), addAt(tool, p), snap() }
  constructor(svg, hooks) {
    this.svg = svg;
    this.h = hooks;
    this.tool = 'select';
    this.selection = null;
    this.highlight = { obstacles: new Set(), starts: new Set() };
    this.iterHit = null;
    this.result = null;
    this.time = 0;
    this.drag = null;
    this.view = { s: 100, ox: 0, oy: 0 };
    svg.addEventListener('pointerdown', (e) => this.onDown(e));
    svg.addEventListener('pointermove', (e) => this.onMove(e));
    svg.addEventListener('pointerup', (e) => this.onUp(e));
    svg.addEventListener('pointercancel', (e) => this.onUp(e));
    new ResizeObserver(() => this.render()).observe(svg);
  }

  // world <-> screen (y up)
  fit(sc) {
    const r = this.svg.getBoundingClientRect();
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    const w = hi[0] - lo[0], hgt = hi[1] - lo[1];
    const pad = 28;
    const s = Math.max(1, Math.min((r.width - 2 * pad) / (w || 1), (r.height - 2 * pad) / (hgt || 1)));
    this.view = { s, ox: (r.width - s * w) / 2 - s * lo[0], oy: (r.height + s * hgt) / 2 + s * lo[1] };
    this.size = { w: r.width, h: r.height };
  }
  X(x) { return this.view.ox + this.view.s * x; }
  Y(y) { return this.view.oy - this.view.s * y; }
  toWorld(e) {
    const r = this.svg.getBoundingClientRect();
    return [(e.clientX - r.left - this.view.ox) / this.view.s, (this.view.oy - (e.clientY - r.top)) / this.view.s];
  }

  render() {
    const sc = this.h.getScenario();
    const svg = this.svg;
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    if (!sc || !sc.state_space) return;
    if (sc.state_space.lower.length < 2) {
      el('text', { x: 20, y: 30, class: 'a-label' }, svg).textContent = 'the arena view needs at least two constrained components';
      return;
    }
    this.fit(sc);
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    const g = el('g', {}, svg);
    el('rect', { class: 'a-space', x: this.X(lo[0]), y: this.Y(hi[1]), width: this.view.s * (hi[0] - lo[0]),
      height: this.view.s * (hi[1] - lo[1]) }, g);
    // grid every 0.5 (or coarser for big boxes) and axis labels
    const span = Math.max(hi[0] - lo[0], hi[1] - lo[1]);
    const step = span <= 6 ? 0.5 : span <= 15 ? 1 : Math.pow(10, Math.floor(Math.log10(span / 5)));
    for (let x = Math.ceil(lo[0] / step) * step; x <= hi[0] + 1e-9; x += step) {
      el('line', { class: 'a-grid', x1: this.X(x), x2: this.X(x), y1: this.Y(lo[1]), y2: this.Y(hi[1]) }, g);
      el('text', { class: 'a-axis', x: this.X(x), y: this.Y(lo[1]) + 14, 'text-anchor': 'middle' }, g).textContent = +x.toFixed(3);
    }
    for (let y = Math.ceil(lo[1] / step) * step; y <= hi[1] + 1e-9; y += step) {
      el('line', { class: 'a-grid', y1: this.Y(y), y2: this.Y(y), x1: this.X(lo[0]), x2: this.X(hi[0]) }, g);
      el('text', { class: 'a-axis', x: this.X(lo[0]) - 5, y: this.Y(y) + 4, 'text-anchor': 'end' }, g).textContent = +y.toFixed(3);
    }
    el('rect', { class: 'a-space', x: this.X(lo[0]), y: this.Y(hi[1]), width: this.view.s * (hi[0] - lo[0]),
      height: this.view.s * (hi[1] - lo[1]), fill: 'none', style: 'fill:none' }, g);

    // target
    const t = sc.target;
    const sel = this.selection;
    const tr = el('rect', { class: 'a-target' + (sel && sel.kind === 'target' ? ' a-sel' : ''),
      x: this.X(t.lower[0]), y: this.Y(t.upper[1]), width: Math.max(0, this.view.s * (t.upper[0] - t.lower[0])),
      height: Math.max(0, this.view.s * (t.upper[1] - t.lower[1])), 'data-kind': 'target' }, g);
    el('title', {}, tr).textContent = 'target';

    // obstacles
    (sc.obstacles || []).forEach((o, i) => {
      const cls = 'a-obst' + (this.highlight.obstacles.has(i) ? ' hl' : '') + (this.iterHit === o.id ? ' iter-hit' : '')
        + (sel && sel.kind === 'obstacle' && sel.index === i ? ' a-sel' : '');
      let shape;
      if (o.shape === 'box') {
        shape = el('rect', { class: cls, x: this.X(o.lower[0]), y: this.Y(o.upper[1]), width: Math.max(0, this.view.s * (o.upper[0] - o.lower[0])),
          height: Math.max(0, this.view.s * (o.upper[1] - o.lower[1])) }, g);
      } else if (o.shape === 'ball') {
        shape = el('circle', { class: cls, cx: this.X(o.center[0]), cy: this.Y(o.center[1]), r: o.radius > 0 ? this.view.s * o.radius : 6 }, g);
      } else if (o.shape === 'polygon') {
        shape = el('polygon', { class: cls, points: o.vertices.map((v) => `${this.X(v[0])},${this.Y(v[1])}`).join(' ') }, g);
      } else return;
      shape.setAttribute('data-kind', 'obstacle');
      shape.setAttribute('data-index', i);
      shape.setAttribute('data-testid', `obstacle-${i}`);
      el('title', {}, shape).textContent = `${o.id || 'obstacle ' + i} (${o.shape})`;
      const c = centerOf(o);
      el('text', { class: 'a-label', x: this.X(c[0]), y: this.Y(c[1]) + 4, 'text-anchor': 'middle' }, g).textContent = o.id || '';
    });

    // trajectories with circumvent windows as ticks, markers at the scrubber time; a run that
    // failed: a red ring at its start with the reason on hover, its partial path dashed red
    const runs = this.result ? this.result.runs : [];
    const runsLayer = el('g', { class: 'a-runs' }, g);
    runs.forEach((run, k) => {
      const col = COLORS[k % COLORS.length];
      const failed = run.status !== 'success' && run.status !== 'pending';
      const tg = run.pending ? el('g', { class: 'a-pending' }, runsLayer) : runsLayer;  // a streamed run still to come
      if (failed && run.start && run.start.length >= 2) {
        const ring = el('circle', { class: 'a-fail-ring' + (run.status === 'not_attempted' ? ' not-attempted' : ''), cx: this.X(run.start[0]), cy: this.Y(run.start[1]), r: 12,
          'data-testid': `fail-ring-${k}` }, tg);
        if (sameStart(run, (sc.starts || [])[k])) { ring.setAttribute('data-kind', 'start'); ring.setAttribute('data-index', k); }
        el('title', {}, ring).textContent = runSummary(run, k);
      }
      const tj = run.trajectory;
      if (!tj || !tj.t || tj.t.length < 2) return;
      const pts = [];
      const stride = Math.max(1, Math.floor(tj.t.length / 1500));
      for (let j = 0; j < tj.t.length; j += stride) pts.push(`${this.X(tj.x[j][0]).toFixed(1)},${this.Y(tj.x[j][1]).toFixed(1)}`);
      const last = tj.x[tj.t.length - 1];
      pts.push(`${this.X(last[0]).toFixed(1)},${this.Y(last[1]).toFixed(1)}`);
      el('polyline', { class: 'a-traj' + (failed ? ' failed' : ''), stroke: failed ? FAILED : col, points: pts.join(' '),
        'data-testid': `traj-${k}` }, tg);
      for (const c of run.circumvents || []) {
        const a = c.center - c.radius, b = c.center + c.radius;
        const wp = [];
        for (let j = 0; j < tj.t.length; j++) if (tj.t[j] >= a && tj.t[j] <= b) wp.push(`${this.X(tj.x[j][0]).toFixed(1)},${this.Y(tj.x[j][1]).toFixed(1)}`);
        if (wp.length > 1) el('polyline', { class: 'a-tick', stroke: col, 'stroke-opacity': 0.35, 'stroke-width': 7, fill: 'none', points: wp.join(' ') }, tg);
      }
      const p = sampleAt(tj.t, tj.x, this.time);
      if (p) el('circle', { class: 'a-marker', cx: this.X(p[0]), cy: this.Y(p[1]), r: 5, fill: col, 'data-testid': `marker-${k}` }, tg);
    });

    // starts
    (sc.starts || []).forEach((s, i) => {
      const col = COLORS[i % COLORS.length];
      const isSel = sel && sel.kind === 'start' && sel.index === i;
      const c = el('circle', { class: 'a-start' + (isSel ? ' a-sel' : ''), cx: this.X(s[0]), cy: this.Y(s[1]), r: 7, fill: col,
        'data-kind': 'start', 'data-index': i, 'data-testid': `start-${i}` }, g);
      if (this.highlight.starts.has(i)) { c.style.stroke = FAILED; c.style.strokeWidth = '3px'; }
      const run = runs[i];
      el('title', {}, c).textContent = run && run.status !== 'success' && sameStart(run, s) ? runSummary(run, i) : `start T${i + 1}`;
      el('text', { class: 'a-label', x: this.X(s[0]) + 9, y: this.Y(s[1]) - 8 }, g).textContent = `T${i + 1}`;
    });

    // handles of the selection
    if (sel) {
      const hs = this.handlesOf(sc, sel);
      for (const hd of hs) {
        el('rect', { class: `a-handle ${hd.cursor}`, x: this.X(hd.p[0]) - 5, y: this.Y(hd.p[1]) - 5, width: 10, height: 10,
          'data-kind': 'handle', 'data-handle': hd.id, 'data-testid': `handle-${hd.id}` }, g);
      }
    }
    if (this.preview) el(this.preview.name, this.preview.attrs, g);
  }

  handlesOf(sc, sel) {
    const corners = (lo, up) => [
      { id: 'll', p: [lo[0], lo[1]], cursor: 'nesw' }, { id: 'lr', p: [up[0], lo[1]], cursor: 'nwse' },
      { id: 'ul', p: [lo[0], up[1]], cursor: 'nwse' }, { id: 'ur', p: [up[0], up[1]], cursor: 'nesw' }];
    if (sel.kind === 'target') return corners(sc.target.lower, sc.target.upper);
    if (sel.kind === 'obstacle') {
      const o = sc.obstacles[sel.index];
      if (!o) return [];
      if (o.shape === 'box') return corners(o.lower, o.upper);
      if (o.shape === 'ball') return [{ id: 'rim', p: [o.center[0] + o.radius, o.center[1]], cursor: 'ew' }];
    }
    return [];
  }

  onDown(e) {
    if (e.button !== 0) return;
    this.svg.focus({ preventScroll: true });
    const sc = this.h.getScenario();
    const p = this.toWorld(e);
    if (this.tool !== 'select') {
      const lo = sc.state_space.lower, hi = sc.state_space.upper;
      const inset = 0.01 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
      const q = [Math.min(hi[0] - inset, Math.max(lo[0] + inset, p[0])), Math.min(hi[1] - inset, Math.max(lo[1] + inset, p[1]))];
      this.h.addAt(this.tool, this.h.snapPoint(q));
      return;
    }
    const target = e.target.closest('[data-kind]');
    if (!target) { this.h.select(null); return; }
    const kind = target.getAttribute('data-kind');
    let sel = this.selection;
    let handle = null;
    if (kind === 'handle') handle = target.getAttribute('data-handle');
    else {
      sel = { kind, index: target.hasAttribute('data-index') ? Number(target.getAttribute('data-index')) : undefined };
      this.h.select(sel);
    }
    if (!sel) return;
    const orig = JSON.parse(JSON.stringify(pick(sc, sel)));
    this.drag = { sel, handle, start: p, orig, moved: false, id: e.pointerId };
    this.svg.setPointerCapture(e.pointerId);
    e.preventDefault();
  }

  onMove(e) {
    const d = this.drag;
    if (!d || e.pointerId !== d.id) return;
    const p = this.toWorld(e);
    let dx = p[0] - d.start[0], dy = p[1] - d.start[1];
    if (!d.moved) {
      if (Math.hypot(dx, dy) * this.view.s < 2) return;
      d.moved = true;
      this.h.beginEdit();
    }
    if (e.shiftKey) { if (Math.abs(dx) > Math.abs(dy)) dy = 0; else dx = 0; }
    const sn = (v) => this.h.snapValue(v);
    const o = d.orig;
    this.h.liveEdit((sc) => {
      const cur = pick(sc, d.sel);
      if (!cur) return;
      if (d.sel.kind === 'start') {
        cur[0] = sn(o[0] + dx); cur[1] = sn(o[1] + dy);
      } else if (cur.shape === 'ball' || (cur.center && !cur.lower)) {
        if (d.handle === 'rim') {
          const q = [d.start[0] + dx, d.start[1] + dy];
          cur.radius = Math.max(0.01, sn(Math.hypot(q[0] - o.center[0], q[1] - o.center[1])));
        } else { cur.center = [sn(o.center[0] + dx), sn(o.center[1] + dy)]; }
      } else if (cur.shape === 'polygon') {
        cur.vertices = o.vertices.map((v) => [round(v[0] + dx), round(v[1] + dy)]);
      } else if (cur.lower) {
        if (!d.handle) {
          const nx = sn(o.lower[0] + dx) - o.lower[0], ny = sn(o.lower[1] + dy) - o.lower[1];
          cur.lower = [round(o.lower[0] + nx), round(o.lower[1] + ny), ...o.lower.slice(2)];
          cur.upper = [round(o.upper[0] + nx), round(o.upper[1] + ny), ...o.upper.slice(2)];
        } else {
          const lo = [...o.lower], up = [...o.upper];
          const min = 0.01;
          if (d.handle[1] === 'l') lo[0] = Math.min(sn(o.lower[0] + dx), up[0] - min); else up[0] = Math.max(sn(o.upper[0] + dx), lo[0] + min);
          if (d.handle[0] === 'l') lo[1] = Math.min(sn(o.lower[1] + dy), up[1] - min); else up[1] = Math.max(sn(o.upper[1] + dy), lo[1] + min);
          cur.lower = lo.map(round); cur.upper = up.map(round);
        }
      }
    });
  }

  onUp(e) {
    const d = this.drag;
    if (!d || e.pointerId !== d.id) return;
    this.drag = null;
    if (this.svg.hasPointerCapture(e.pointerId)) this.svg.releasePointerCapture(e.pointerId);
    if (d.moved) this.h.endEdit();
  }
}

const FAILED = '#c62828';
// "T2 failed: the reason" (or the status alone when the run gives no reason).
function runSummary(run, k) {
  if (run.status === 'not_attempted') return `T${k + 1} ${run.reason || 'not attempted'}`;
  return `T${k + 1} ${run.status}${run.reason ? ': ' + run.reason : ''}`;
}
// The run was synthesized from this start (a result drawn for an older version may not be).
const sameStart = (run, s) => Boolean(s && run.start && run.start[0] === s[0] && run.start[1] === s[1]);

export function centerOf(o) {
  if (o.center) return o.center;
  if (o.lower) return [(o.lower[0] + o.upper[0]) / 2, (o.lower[1] + o.upper[1]) / 2];
  if (o.vertices) {
    const n = o.vertices.length;
    return [o.vertices.reduce((a, v) => a + v[0], 0) / n, o.vertices.reduce((a, v) => a + v[1], 0) / n];
  }
  return [0, 0];
}
export function pick(sc, sel) {
  if (!sel) return null;
  if (sel.kind === 'target') return sc.target;
  if (sel.kind === 'obstacle') return sc.obstacles[sel.index];
  if (sel.kind === 'start') return sc.starts[sel.index];
  return null;
}
export function round(v) { return Math.round(v * 1e6) / 1e6; }
