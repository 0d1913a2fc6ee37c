// The arena: the state-space box to scale, obstacles, target, starts and trajectories, in SVG,
// with direct manipulation (drag bodies, corner / rim / vertex handles, Shift = one axis,
// snapping, edits kept in the state space), the polygon tool, and a view that zooms about the
// cursor (wheel) and pans (drag on empty space, or the middle button).
import { COLORS, niceStep, sampleAt } from './util.js';
import { Camera } from './camera.js';
import { boundsOf, clampPoint, clampShift, insidePoint, maxRadius } from './bounds.js';
import { draftProblem, polygonProblem } from './polygon.js';
import { legSwitchTitle, legTargetTitle, switchPoints } from './legs.js';

const NS = 'http://www.w3.org/2000/svg';
function el(name, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

export class Arena {
  // hooks: { getScenario, getSelection, beginEdit(), liveEdit(mutator), endEdit(), select(sel),
  //   addAt(tool, p), addPolygon(vertices), deleteVertex(sel, j), snapValue(v), snapPoint(p),
  //   readout(text), note(text), getMap(), mapText(p), mapClick(p) (map-layer.js),
  //   getOverlay() (robustness-panel.js: a replayed run { t, x, start, seed, status, stale }) }
  constructor(svg, hooks) {
    this.svg = svg;
    this.h = hooks;
    this.tool = 'select';
    this.draft = null;             // the polygon tool's vertices placed so far
    this.hover = null;             // the pointer in world units (the polygon tool's preview)
    this.highlight = { obstacles: new Set(), starts: new Set() };
    this.inspect = null;           // the inspector's iteration: { run, trajectory, hit, choice, window } (iterations.js)
    this.result = null;
    this.run = 0;                  // the picked run (the run picker's): its legs are drawn
    this.time = 0;
    this.drag = null;              // an object or handle being dragged
    this.gesture = null;           // a press on empty space or with an adding tool: a click, or a pan
    this.showSweep = false;        // the robot's disc along each path
    this.camera = new Camera();
    svg.addEventListener('pointerdown', (e) => this.onDown(e));
    svg.addEventListener('pointermove', (e) => this.onMove(e));
    svg.addEventListener('pointerup', (e) => this.onUp(e));
    svg.addEventListener('pointercancel', (e) => this.onUp(e));
    svg.addEventListener('pointerleave', () => { if (!this.drag && !this.gesture) { this.hover = null; this.h.readout(''); if (this.draft) this.render(); } });
    svg.addEventListener('wheel', (e) => this.onWheel(e), { passive: false });
    svg.addEventListener('dblclick', () => { if (this.draft && this.draft.length >= 3) this.closeDraft(); });
    svg.addEventListener('contextmenu', (e) => this.onContextMenu(e));
    new ResizeObserver(() => this.render()).observe(svg);
  }

  get selection() { return this.h.getSelection(); }
  setTool(tool) {
    this.tool = tool;
    this.draft = tool === 'polygon' ? [] : null;
    this.h.note('');
    this.render();
  }
  // Frames the whole state space; zooms about the middle of the view.
  fitView() { this.camera.fit(); this.render(); }
  zoomBy(factor) { this.camera.zoomAt(this.camera.w / 2, this.camera.h / 2, factor); this.render(); }

  // world <-> screen (y up)
  X(x) { return this.camera.X(x); }
  Y(y) { return this.camera.Y(y); }
  local(e) { const r = this.svg.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; }
  toWorld(e) { return this.camera.toWorld(...this.local(e)); }

  render() {
    const sc = this.h.getScenario();
    const svg = this.svg;
    const r = svg.getBoundingClientRect();
    if (!r.width || !r.height) return;  // hidden (the views pane maximised): its ResizeObserver draws it when shown
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    if (!sc || !sc.state_space) return;
    if (sc.state_space.lower.length < 2) {
      el('text', { x: 20, y: 30, class: 'a-label' }, svg).textContent = 'the arena view needs at least two constrained components';
      return;
    }
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    this.camera.layout(r.width, r.height, lo, hi);
    const S = this.camera.s;
    const g = el('g', {}, svg);
    el('rect', { class: 'a-space', x: this.X(lo[0]), y: this.Y(hi[1]), width: S * (hi[0] - lo[0]), height: S * (hi[1] - lo[1]) }, g);
    const map = this.h.getMap ? this.h.getMap() : null;
    if (map) {
      el('image', { href: map.image, class: 'a-map' + (map.stale ? ' stale' : ''), x: this.X(map.lower[0]), y: this.Y(map.upper[1]),
        width: S * (map.upper[0] - map.lower[0]), height: S * (map.upper[1] - map.lower[1]), preserveAspectRatio: 'none',
        'data-testid': 'map-layer' }, g);
    }
    this.drawGrid(g, lo, hi, r);
    el('rect', { class: 'a-space', x: this.X(lo[0]), y: this.Y(hi[1]), width: S * (hi[0] - lo[0]),
      height: S * (hi[1] - lo[1]), fill: 'none', style: 'fill:none' }, g);

    // target
    const t = sc.target;
    const sel = this.selection;
    const tr = el('rect', { class: 'a-target' + (sel && sel.kind === 'target' ? ' a-sel' : ''),
      x: this.X(t.lower[0]), y: this.Y(t.upper[1]), width: Math.max(0, S * (t.upper[0] - t.lower[0])),
      height: Math.max(0, S * (t.upper[1] - t.lower[1])), 'data-kind': 'target' }, g);
    el('title', {}, tr).textContent = 'target';

    // obstacles
    (sc.obstacles || []).forEach((o, i) => {
      const cls = 'a-obst' + (this.highlight.obstacles.has(i) ? ' hl' : '') + (this.inspect && this.inspect.hit === o.id ? ' iter-hit' : '')
        + (sel && sel.kind === 'obstacle' && sel.index === i ? ' a-sel' : '');
      let shape;
      if (o.shape === 'box') {
        shape = el('rect', { class: cls, x: this.X(o.lower[0]), y: this.Y(o.upper[1]), width: Math.max(0, S * (o.upper[0] - o.lower[0])),
          height: Math.max(0, S * (o.upper[1] - o.lower[1])) }, g);
      } else if (o.shape === 'ball') {
        shape = el('circle', { class: cls, cx: this.X(o.center[0]), cy: this.Y(o.center[1]), r: o.radius > 0 ? S * o.radius : 6 }, g);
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
    // failed: a red ring at its start with the reason on hover, its partial path dashed red;
    // on demand, the robot's disc swept along each path
    const runs = this.result ? this.result.runs : [];
    const radius = robotRadius(sc);
    const runsLayer = el('g', { class: 'a-runs' + (this.inspect ? ' a-dimmed' : ''), 'data-testid': 'runs-layer' }, g);
    runs.forEach((run, k) => {
      const col = COLORS[k % COLORS.length];
      // (a run the edit's quick budget cut short is unfinished, not failed: results.js)
      const failed = run.status !== 'success' && run.status !== 'pending' && !run.unfinished;
      const tg = run.pending ? el('g', { class: 'a-pending' }, runsLayer) : runsLayer;  // a streamed run still to come
      if (failed && run.start && run.start.length >= 2) {
        const ring = el('circle', { class: 'a-fail-ring' + (run.status === 'not_attempted' ? ' not-attempted' : ''), cx: this.X(run.start[0]), cy: this.Y(run.start[1]), r: 12,
          'data-testid': `fail-ring-${k}` }, tg);
        if (sameStart(run, (sc.starts || [])[k])) { ring.setAttribute('data-kind', 'start'); ring.setAttribute('data-index', k); }
        el('title', {}, ring).textContent = runSummary(run, k);
      }
      const tj = run.trajectory;
      if (!tj || !tj.t || tj.t.length < 2) return;
      const pts = this.pathPoints(tj);
      if (this.showSweep && radius > 0) {
        el('polyline', { class: 'a-sweep', stroke: failed ? FAILED : col, 'stroke-width': 2 * radius * S, points: pts, 'data-testid': `sweep-${k}` }, tg);
      }
      el('polyline', { class: 'a-traj' + (failed ? ' failed' : ''), stroke: failed ? FAILED : col, points: pts,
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

    this.drawLegs(runsLayer);

    // a replayed perturbed run (the robustness panel's), dotted in its start's colour
    const overlay = this.h.getOverlay ? this.h.getOverlay() : null;
    if (overlay && overlay.t.length > 1) {
      const line = el('polyline', { class: 'a-replay' + (overlay.stale ? ' stale' : ''), stroke: COLORS[overlay.start % COLORS.length],
        points: this.pathPoints(overlay), 'data-testid': 'replay-path', 'data-samples': overlay.t.length }, g);
      el('title', {}, line).textContent = `T${overlay.start + 1}, perturbed run of seed ${overlay.seed}: ${overlay.status}`;
    }
    if (this.inspect) this.drawIteration(g, sc);

    // starts, each with the robot's disc when it has a radius
    (sc.starts || []).forEach((s, i) => {
      const col = COLORS[i % COLORS.length];
      if (radius > 0) el('circle', { class: 'a-robot', cx: this.X(s[0]), cy: this.Y(s[1]), r: radius * S, stroke: col, 'data-testid': `robot-${i}` }, g);
      const isSel = sel && sel.kind === 'start' && sel.index === i;
      const c = el('circle', { class: 'a-start' + (isSel ? ' a-sel' : ''), cx: this.X(s[0]), cy: this.Y(s[1]), r: 7, fill: col,
        'data-kind': 'start', 'data-index': i, 'data-testid': `start-${i}` }, g);
      if (this.highlight.starts.has(i)) { c.style.stroke = FAILED; c.style.strokeWidth = '3px'; }
      const run = runs[i];
      el('title', {}, c).textContent = run && run.status !== 'success' && sameStart(run, s) ? runSummary(run, i) : `start T${i + 1}`;
      el('text', { class: 'a-label', x: this.X(s[0]) + 9, y: this.Y(s[1]) - 8 }, g).textContent = `T${i + 1}`;
    });

    // handles of the selection: squares on corners and rims, discs on a polygon's vertices (the
    // selected one filled), small squares on its edges' midpoints (drag one to add a vertex)
    if (sel) {
      for (const hd of this.handlesOf(sc, sel)) {
        const a = { class: `a-handle ${hd.cursor}`, 'data-kind': 'handle', 'data-handle': hd.id, 'data-testid': `handle-${hd.id}` };
        const x = this.X(hd.p[0]), y = this.Y(hd.p[1]);
        if (hd.id[0] === 'v') el('circle', { ...a, class: a.class + (sel.vertex === Number(hd.id.slice(1)) ? ' on' : ''), cx: x, cy: y, r: 5.5 }, g);
        else if (hd.id[0] === 'm') el('rect', { ...a, class: a.class + ' mid', x: x - 3.5, y: y - 3.5, width: 7, height: 7 }, g);
        else el('rect', { ...a, x: x - 5, y: y - 5, width: 10, height: 10 }, g);
      }
    }
    if (this.draft) this.drawDraft(g, sc);
  }

  // The grid (steps of 1, 2 or 5 times a power of ten, coarser for big boxes) over the part of the
  // state space in view, its labels at the state space's edges or the view's.
  drawGrid(g, lo, hi, r) {
    const [vlo, vhi] = this.camera.visible();
    const span = Math.min(Math.max(hi[0] - lo[0], hi[1] - lo[1]), Math.max(vhi[0] - vlo[0], vhi[1] - vlo[1]));
    const step = span <= 6 ? Math.min(0.5, niceStep(span / 8)) : span <= 15 ? 1 : Math.pow(10, Math.floor(Math.log10(span / 5)));
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const from = (k) => Math.ceil(Math.max(lo[k], vlo[k]) / step - 1e-9), to = (k) => Math.floor(Math.min(hi[k], vhi[k]) / step + 1e-9);
    const labelY = Math.min(this.Y(lo[1]) + 14, r.height - 4), labelX = Math.max(this.X(lo[0]) - 5, 34);
    for (let i = from(0); i <= to(0); i++) {
      const x = i * step;
      el('line', { class: 'a-grid', x1: this.X(x), x2: this.X(x), y1: this.Y(lo[1]), y2: this.Y(hi[1]) }, g);
      el('text', { class: 'a-axis', x: this.X(x), y: labelY, 'text-anchor': 'middle' }, g).textContent = +x.toFixed(digits);
    }
    for (let i = from(1); i <= to(1); i++) {
      const y = i * step;
      el('line', { class: 'a-grid', y1: this.Y(y), y2: this.Y(y), x1: this.X(lo[0]), x2: this.X(hi[0]) }, g);
      el('text', { class: 'a-axis', x: labelX, y: this.Y(y) + 4, 'text-anchor': 'end' }, g).textContent = +y.toFixed(digits);
    }
  }

  // The picked run's legs (the guided strategy's, issue 19): each leg's intermediate target as a
  // thin dashed outline in the run's colour, and a small ring where the run switches from a leg to
  // the next (the trajectory's state at the leg's t_switch; the last leg has no switch). The
  // picked run's only: an 18-leg maze stays readable.
  drawLegs(layer) {
    const k = this.run || 0;
    const run = this.result && this.result.runs[k];
    const legs = run && run.legs;
    if (!legs || !legs.length) return;
    const col = COLORS[k % COLORS.length], S = this.camera.s, n = legs.length;
    const lg = el('g', { class: 'a-legs', 'data-testid': 'legs-layer' }, layer);
    legs.forEach((leg, i) => {
      const b = leg.target;
      const box = el('rect', { class: 'a-leg-target', stroke: col, x: this.X(b.lower[0]), y: this.Y(b.upper[1]),
        width: Math.max(0, S * (b.upper[0] - b.lower[0])), height: Math.max(0, S * (b.upper[1] - b.lower[1])), 'data-testid': `leg-target-${i}` }, lg);
      el('title', {}, box).textContent = legTargetTitle(i, n);
    });
    for (const { i, x: p } of switchPoints(run)) {
      const m = el('circle', { class: 'a-leg-switch', stroke: col, cx: this.X(p[0]), cy: this.Y(p[1]), r: 3.5, 'data-testid': `leg-switch-${i}` }, lg);
      el('title', {}, m).textContent = legSwitchTitle(i, n, legs[i]);
    }
  }

  // The inspector's iteration over the dimmed result: its trajectory, the stretch of it in the
  // window of the circumvent it added, its marker at the scrubber time, and an arrow from the
  // obstacle it hit to the side its choice sends the path (a lower-side circumvent raises the
  // lower bound of its component over the obstacle: the path passes on the obstacle's high side).
  drawIteration(g, sc) {
    const it = this.inspect, tj = it.trajectory, col = COLORS[it.run % COLORS.length];
    const layer = el('g', { class: 'a-iteration', 'data-testid': 'iteration-layer' }, g);
    const head = el('marker', { id: 'iter-arrow', viewBox: '0 0 8 8', refX: 6, refY: 4, markerWidth: 7, markerHeight: 7, orient: 'auto' }, el('defs', {}, layer));
    el('path', { d: 'M0,0 L8,4 L0,8 z', class: 'a-iter-arrowhead' }, head);
    if (tj && tj.t && tj.t.length > 1) {
      el('polyline', { class: 'a-iter-traj', stroke: col, points: this.pathPoints(tj), 'data-testid': 'iter-traj' }, layer);
      if (it.window) {
        const wp = [];
        for (let j = 0; j < tj.t.length; j++) if (tj.t[j] >= it.window[0] && tj.t[j] <= it.window[1]) wp.push(`${this.X(tj.x[j][0]).toFixed(1)},${this.Y(tj.x[j][1]).toFixed(1)}`);
        if (wp.length > 1) el('polyline', { class: 'a-iter-window', points: wp.join(' '), 'data-testid': 'iter-window' }, layer);
      }
      const p = sampleAt(tj.t, tj.x, this.time);
      if (p) el('circle', { class: 'a-marker', cx: this.X(p[0]), cy: this.Y(p[1]), r: 5, fill: col, 'data-testid': 'iter-marker' }, layer);
    }
    const o = it.hit && (sc.obstacles || []).find((ob) => ob.id === it.hit);
    if (o && it.choice && it.choice.dim < 2) {
      const c = centerOf(o), d = it.choice.dim, up = it.choice.side === 'lower';
      const from = [this.X(c[0]), this.Y(c[1])], len = 46;
      const dir = d === 0 ? [up ? 1 : -1, 0] : [0, up ? -1 : 1];  // screen y points down
      const to = [from[0] + dir[0] * len, from[1] + dir[1] * len];
      el('line', { class: 'a-iter-side', x1: from[0], y1: from[1], x2: to[0], y2: to[1], 'marker-end': 'url(#iter-arrow)', 'data-testid': 'iter-side',
        'data-dim': d, 'data-side': it.choice.side }, layer);
      el('text', { class: 'a-iter-side-label', x: to[0] + dir[0] * 6 + (d === 1 ? 6 : 0), y: to[1] + dir[1] * 6 + (d === 0 ? -6 : 4),
        'text-anchor': d === 0 ? (up ? 'start' : 'end') : 'start' }, layer).textContent = `x${d + 1} ${up ? '↑ above' : '↓ below'}`;
    }
  }

  // A trajectory's points in the view, at most about 1500 of them.
  pathPoints(tj) {
    const pts = [];
    const stride = Math.max(1, Math.floor(tj.t.length / 1500));
    for (let j = 0; j < tj.t.length; j += stride) pts.push(`${this.X(tj.x[j][0]).toFixed(1)},${this.Y(tj.x[j][1]).toFixed(1)}`);
    const last = tj.x[tj.t.length - 1];
    pts.push(`${this.X(last[0]).toFixed(1)},${this.Y(last[1]).toFixed(1)}`);
    return pts.join(' ');
  }

  // The polygon being placed: its vertices, the edge to the pointer (red where the pointer's
  // vertex would be refused) and the edge that closes it.
  drawDraft(g, sc) {
    const d = this.draft;
    const q = this.hover && this.h.snapPoint(clampPoint(sc, this.hover));
    const refused = q && d.length && draftProblem(d, q);
    const chain = q ? [...d, q] : d;
    if (chain.length > 1) el('polyline', { class: 'a-draft' + (refused ? ' refused' : ''), points: chain.map((v) => `${this.X(v[0])},${this.Y(v[1])}`).join(' ') }, g);
    if (chain.length > 2) el('line', { class: 'a-preview', x1: this.X(chain[chain.length - 1][0]), y1: this.Y(chain[chain.length - 1][1]), x2: this.X(d[0][0]), y2: this.Y(d[0][1]) }, g);
    d.forEach((v, j) => el('circle', { class: 'a-draft-vertex' + (j === 0 && d.length >= 3 ? ' closes' : ''), cx: this.X(v[0]), cy: this.Y(v[1]), r: j === 0 && d.length >= 3 ? 7 : 4,
      'data-testid': `draft-${j}` }, g));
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
      if (o.shape === 'polygon') {
        const n = o.vertices.length;
        const mids = o.vertices.map((v, j) => { const w = o.vertices[(j + 1) % n]; return { id: `m${j}`, p: [(v[0] + w[0]) / 2, (v[1] + w[1]) / 2], cursor: 'copy' }; });
        return [...mids, ...o.vertices.map((v, j) => ({ id: `v${j}`, p: v, cursor: 'move' }))];
      }
    }
    return [];
  }

  onDown(e) {
    if (e.button === 1) { this.startGesture(e, 'pan'); e.preventDefault(); return; }  // the middle button pans with any tool
    if (e.button !== 0) return;
    this.svg.focus({ preventScroll: true });
    const sc = this.h.getScenario();
    if (!sc || !sc.state_space) return;
    const p = this.toWorld(e);
    if (this.tool !== 'select') { this.startGesture(e, 'tool'); return; }  // a click adds, a drag pans
    const target = e.target.closest('[data-kind]');
    if (!target) { this.h.select(null); this.startGesture(e, 'pan'); return; }
    const kind = target.getAttribute('data-kind');
    let sel = this.selection;
    let handle = null;
    if (kind === 'handle') {
      handle = target.getAttribute('data-handle');
      if (handle[0] === 'v') {
        const j = Number(handle.slice(1));
        if (e.altKey) { this.h.deleteVertex(sel, j); return; }
        sel = { ...sel, vertex: j };
        this.h.select(sel);
      }
    } else {
      sel = { kind, index: target.hasAttribute('data-index') ? Number(target.getAttribute('data-index')) : undefined };
      this.h.select(sel);
    }
    if (!sel) return;
    const orig = JSON.parse(JSON.stringify(pick(sc, sel)));
    this.drag = { sel, handle, start: p, orig, moved: false, id: e.pointerId };
    this.svg.setPointerCapture(e.pointerId);
    e.preventDefault();
  }
  startGesture(e, kind) {
    const [x, y] = this.local(e);
    this.gesture = { kind, id: e.pointerId, x0: x, y0: y, x, y, moved: false, at: this.toWorld(e), shift: e.shiftKey };
    this.svg.setPointerCapture(e.pointerId);
  }

  onMove(e) {
    const p = this.toWorld(e);
    const gs = this.gesture;
    if (gs && e.pointerId === gs.id) {
      const [x, y] = this.local(e);
      if (!gs.moved && Math.hypot(x - gs.x0, y - gs.y0) < 4) return;
      gs.moved = true;
      this.camera.panBy(x - gs.x, y - gs.y);
      gs.x = x; gs.y = y;
      this.svg.classList.add('panning');
      this.render();
      return;
    }
    const d = this.drag;
    if (!d || e.pointerId !== d.id) {
      const cell = this.h.getMap && this.h.getMap() ? this.h.mapText(p) : '';
      this.h.readout(cell ? `${this.pointText(p)} · ${cell}` : this.pointText(p));
      if (this.draft) { this.hover = p; this.render(); }
      return;
    }
    let dx = p[0] - d.start[0], dy = p[1] - d.start[1];
    if (!d.moved) {
      if (Math.hypot(dx, dy) * this.camera.s < 2) return;
      d.moved = true;
      this.h.beginEdit();
    }
    if (e.shiftKey) { if (Math.abs(dx) > Math.abs(dy)) dy = 0; else dx = 0; }
    const edit = this.dragEdit(d, dx, dy, p);
    if (!edit) return;
    this.h.liveEdit((sc) => { const cur = pick(sc, d.sel); if (cur) edit(cur); });
    this.h.readout(this.describe(d.sel, d.handle));
  }

  // What dragging `d` by (dx, dy) (the pointer at p) does to the dragged object, kept in the state
  // space; null when the edit is refused (a polygon that would not be convex: the page says why).
  dragEdit(d, dx, dy, p) {
    const sc = this.h.getScenario();
    const sn = (v) => this.h.snapValue(v);
    const o = d.orig;
    if (d.sel.kind === 'start') {
      const q = insidePoint(sc, [sn(o[0] + dx), sn(o[1] + dy)], o);
      return (cur) => { cur[0] = round(q[0]); cur[1] = round(q[1]); };
    }
    if (o.shape === 'ball' || (o.center && !o.lower)) {
      if (d.handle === 'rim') {
        const q = [d.start[0] + dx, d.start[1] + dy];
        const r = Math.min(Math.max(0.01, sn(Math.hypot(q[0] - o.center[0], q[1] - o.center[1]))), maxRadius(sc, o.center, o.radius));
        return (cur) => { cur.radius = round(r); };
      }
      const [bl, bh] = boundsOf(o);
      const sh = clampShift(sc, [sn(o.center[0] + dx) - o.center[0], sn(o.center[1] + dy) - o.center[1]], bl, bh);
      return (cur) => { cur.center = [round(o.center[0] + sh[0]), round(o.center[1] + sh[1]), ...o.center.slice(2)]; };
    }
    if (o.shape === 'polygon') return this.polygonEdit(d, o, dx, dy, p, sc);
    if (!o.lower) return null;
    if (!d.handle) {
      const sh = clampShift(sc, [sn(o.lower[0] + dx) - o.lower[0], sn(o.lower[1] + dy) - o.lower[1]], o.lower, o.upper);
      return (cur) => {
        cur.lower = [round(o.lower[0] + sh[0]), round(o.lower[1] + sh[1]), ...o.lower.slice(2)];
        cur.upper = [round(o.upper[0] + sh[0]), round(o.upper[1] + sh[1]), ...o.upper.slice(2)];
      };
    }
    // a corner: handle[1] is its x side, handle[0] its y side ('l' lower, 'u' upper)
    const lo = [...o.lower], up = [...o.upper];
    const corner = [d.handle[1] === 'l' ? o.lower[0] : o.upper[0], d.handle[0] === 'l' ? o.lower[1] : o.upper[1]];
    const q = clampPoint(sc, [sn(corner[0] + dx), sn(corner[1] + dy)], corner);
    const min = 0.01;
    if (d.handle[1] === 'l') lo[0] = Math.min(q[0], up[0] - min); else up[0] = Math.max(q[0], lo[0] + min);
    if (d.handle[0] === 'l') lo[1] = Math.min(q[1], up[1] - min); else up[1] = Math.max(q[1], lo[1] + min);
    return (cur) => { cur.lower = lo.map(round); cur.upper = up.map(round); };
  }
  // A polygon's drag: the whole body, one vertex ('v j'), or a new vertex after vertex j ('m j').
  polygonEdit(d, o, dx, dy, p, sc) {
    let vs;
    if (!d.handle) {
      const [bl, bh] = boundsOf(o);
      const v0 = o.vertices[0];
      const sh = clampShift(sc, [this.h.snapValue(v0[0] + dx) - v0[0], this.h.snapValue(v0[1] + dy) - v0[1]], bl, bh);
      vs = o.vertices.map((v) => [round(v[0] + sh[0]), round(v[1] + sh[1])]);
      return (cur) => { cur.vertices = vs; };
    }
    const j = Number(d.handle.slice(1));
    vs = o.vertices.map((v) => [...v]);
    if (d.handle[0] === 'v') vs[j] = clampPoint(sc, [this.h.snapValue(o.vertices[j][0] + dx), this.h.snapValue(o.vertices[j][1] + dy)], o.vertices[j]).map(round);
    else vs.splice(j + 1, 0, this.h.snapPoint(clampPoint(sc, p)).map(round));
    const why = polygonProblem(vs);
    this.h.note(why ? `${why}: the vertex stays at its last convex position` : '');
    return why ? null : (cur) => { cur.vertices = vs; };
  }

  onUp(e) {
    const gs = this.gesture;
    if (gs && e.pointerId === gs.id) {
      this.gesture = null;
      this.svg.classList.remove('panning');
      if (this.svg.hasPointerCapture(e.pointerId)) this.svg.releasePointerCapture(e.pointerId);
      if (!gs.moved && gs.kind === 'tool') this.toolClick(gs.at, [gs.x0, gs.y0]);
      // a click on the where-it-works map (empty space, not a pan) adds a start in that cell
      if (!gs.moved && gs.kind === 'pan' && e.button === 0 && this.h.getMap) {
        const map = this.h.getMap();
        if (map && !map.stale) this.h.mapClick(gs.at);
      }
      return;
    }
    const d = this.drag;
    if (!d || e.pointerId !== d.id) return;
    this.drag = null;
    if (this.svg.hasPointerCapture(e.pointerId)) this.svg.releasePointerCapture(e.pointerId);
    if (!d.moved) return;
    this.h.endEdit();
    // a vertex added on an edge is the one selected
    if (d.handle && d.handle[0] === 'm' && pick(this.h.getScenario(), d.sel).vertices.length > d.orig.vertices.length) {
      this.h.select({ ...d.sel, vertex: Number(d.handle.slice(1)) + 1 });
    }
  }

  // A click with an adding tool at world point p (screen point px): add the body there (inside
  // the state space), or place the polygon's next vertex.
  toolClick(p, px) {
    const sc = this.h.getScenario();
    if (this.tool !== 'polygon') { this.h.addAt(this.tool, this.h.snapPoint(insidePoint(sc, p))); return; }
    const d = this.draft;
    const onScreen = (v) => Math.hypot(this.X(v[0]) - px[0], this.Y(v[1]) - px[1]);
    if (d.length >= 3 && onScreen(d[0]) <= 8) { this.closeDraft(); return; }
    if (d.length && onScreen(d[d.length - 1]) <= 6) return;  // the second click of a double click
    const q = this.h.snapPoint(clampPoint(sc, p)).map(round);
    const why = draftProblem(d, q);
    this.h.note(why ? `${why}: the vertex was not placed` : '');
    if (!why) d.push(q);
    this.render();
  }
  // The polygon tool: finish (Enter, the first vertex, a double click) or cancel (Escape) the
  // polygon being placed; Backspace takes its last vertex back.
  closeDraft() {
    const d = this.draft;
    if (!d) return;
    const why = polygonProblem(d);
    if (why) { this.h.note(why); return; }
    this.draft = [];
    this.h.note('');
    this.h.addPolygon(d);
  }
  cancelDraft() {
    if (!this.draft || !this.draft.length) return false;
    this.draft = [];
    this.h.note('');
    this.render();
    return true;
  }
  dropDraftVertex() {
    if (!this.draft || !this.draft.length) return false;
    this.draft.pop();
    this.render();
    return true;
  }

  onWheel(e) {
    e.preventDefault();
    const [x, y] = this.local(e);
    const k = e.deltaMode === 1 ? 0.05 : e.deltaMode === 2 ? 1 : 0.002;
    this.camera.zoomAt(x, y, Math.exp(-e.deltaY * k));
    this.render();
    this.h.readout(this.drag ? this.describe(this.drag.sel, this.drag.handle) : this.pointText(this.toWorld(e)));
  }
  onContextMenu(e) {
    const t = e.target.closest('[data-handle]');
    if (!t || t.getAttribute('data-handle')[0] !== 'v') return;
    e.preventDefault();
    this.h.deleteVertex(this.selection, Number(t.getAttribute('data-handle').slice(1)));
  }

  // The readout: a point, or the dragged object's numbers, in state units, to the pixel's
  // precision.
  num(v) { return v.toFixed(Math.min(6, Math.max(0, Math.ceil(Math.log10(this.camera.s))))); }
  pointText(p) { return `x1 ${this.num(p[0])}  x2 ${this.num(p[1])}`; }
  describe(sel, handle) {
    const o = pick(this.h.getScenario(), sel);
    if (!o) return '';
    const pt = (v) => `(${this.num(v[0])}, ${this.num(v[1])})`;
    if (sel.kind === 'start') return `T${sel.index + 1} at ${pt(o)}`;
    const name = sel.kind === 'target' ? 'target' : o.id || `obstacle ${sel.index}`;
    if (o.shape === 'ball') return `${name}: centre ${pt(o.center)}, radius ${this.num(o.radius)}`;
    if (o.shape === 'polygon') {
      const j = handle && handle[0] === 'v' ? Number(handle.slice(1)) : handle ? Number(handle.slice(1)) + 1 : -1;
      return j >= 0 && o.vertices[j] ? `${name}: vertex ${j + 1} at ${pt(o.vertices[j])}` : `${name}: vertex 1 at ${pt(o.vertices[0])}`;
    }
    return `${name}: lower ${pt(o.lower)}, upper ${pt(o.upper)}`;
  }
}

const FAILED = '#c62828';
// "T2 failed: the reason" (or the status alone when the run gives no reason); a run not
// attempted or with no path says so in its reason ("T2 no path in the free space: …").
function runSummary(run, k) {
  if (run.status === 'not_attempted' || run.status === 'no_path') return `T${k + 1} ${run.reason || run.status.replace('_', ' ')}`;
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
// params.robot.radius, 0 when absent.
function robotRadius(sc) {
  const r = sc.params && sc.params.robot && sc.params.robot.radius;
  return typeof r === 'number' && r > 0 ? r : 0;
}
