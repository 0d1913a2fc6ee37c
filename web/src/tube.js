// The 3D tube view: (x1, x2, t) with t vertical (the paper's Fig. 1): the funnel of the chosen
// run as a translucent tube, obstacles as prisms over the time range, every trajectory, markers;
// axes with ticks and labels (x1, x2 in the scenario's units, t in seconds), a grid on the
// floor, and a translucent plane at the scrubber's time. Saves the scene as a PNG of any size.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { COLORS, sampleAt, ticks } from './util.js';
import { legSamples, legSwitchTitle, legTargetTitle, switchPoints } from './legs.js';

const AXIS = 0x5d6673, GRID = 0xc9ced6, PLANE = 0xf59e0b;
const LABEL_PX = 14;  // the least height of a label's box, in pixels (its text about 11)

// A switching ring's sprite in colour `col` (white inside, as the arena's), kept by colour.
const rings = new Map();
function ringTexture(col) {
  if (!rings.has(col)) {
    const c = document.createElement('canvas');
    c.width = c.height = 32;
    const ctx = c.getContext('2d');
    ctx.beginPath(); ctx.arc(16, 16, 12, 0, 2 * Math.PI);
    ctx.fillStyle = '#fff'; ctx.fill();
    ctx.lineWidth = 5; ctx.strokeStyle = col; ctx.stroke();
    const t = new THREE.CanvasTexture(c);
    t.colorSpace = THREE.SRGBColorSpace;
    rings.set(col, t);
  }
  return rings.get(col);
}

// Whether the browser offers WebGL, and whether it is drawn by the CPU (SwiftShader, llvmpipe: a
// machine or a VM without a GPU, headless browsers), where multisampling costs more than the
// whole scene, so the tube is drawn without it. One probe context for both.
export function probeWebgl() {
  try {
    const c = document.createElement('canvas');
    const gl = c.getContext('webgl2') || c.getContext('webgl');
    if (!gl) return { ok: false, software: false };
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    const lose = gl.getExtension('WEBGL_lose_context');
    if (lose) lose.loseContext();  // the probe's context is not kept
    return { ok: true, software: /swiftshader|llvmpipe|softpipe|software/i.test(name) };
  } catch { return { ok: false, software: false }; }
}

export class Tube {
  constructor(container) {
    this.container = container;
    const gl = probeWebgl();
    this.ok = gl.ok;
    if (!this.ok) {
      container.innerHTML = '<p class="hint">The 3D view needs WebGL, which this browser does not offer.</p>';
      return;
    }
    this.renderer = new THREE.WebGLRenderer({ antialias: !gl.software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0xffffff, 1);
    container.appendChild(this.renderer.domElement);
    this.renderer.domElement.setAttribute('aria-label', '3D funnel tube');
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(28, 1, 0.01, 1000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.draw());
    this.scene.add(new THREE.AmbientLight(0xffffff, 1.6));
    const dl = new THREE.DirectionalLight(0xffffff, 1.4);
    dl.position.set(1, -2, 3);
    this.scene.add(dl);
    this.group = new THREE.Group();
    this.scene.add(this.group);
    this.markers = [];
    this.scratch = new THREE.Vector3();
    this.frame = { c: new THREE.Vector3(2.5, 2.5, 2.5), d: 10 };
    this.tip = document.createElement('div');
    this.tip.className = 'tube-tip';
    this.tip.setAttribute('role', 'tooltip');
    this.tip.dataset.testid = 'tube-tip';
    this.tip.hidden = true;
    container.appendChild(this.tip);
    this.renderer.domElement.addEventListener('pointermove', (e) => this.onHover(e));
    this.renderer.domElement.addEventListener('pointerleave', () => { this.tip.hidden = true; });
    new ResizeObserver(() => this.resize()).observe(container);
  }

  resize() {
    if (!this.ok) return;
    const r = this.container.getBoundingClientRect();
    if (r.width < 10 || r.height < 10) return;
    this.renderer.setSize(r.width, r.height);
    this.camera.aspect = r.width / r.height;
    this.camera.updateProjectionMatrix();
    this.draw();
  }

  draw() {
    if (!this.ok) return;
    this.keepLabelsLegible();
    this.thinLabels();
    this.renderer.render(this.scene, this.camera);
  }

  // A label's box on the screen, in pixels (y down): null when it is behind the camera.
  screenRect(sprite) {
    const size = this.renderer.getSize(new THREE.Vector2());
    const p = sprite.getWorldPosition(new THREE.Vector3());
    const d = this.camera.position.distanceTo(p);
    const q = p.clone().project(this.camera);
    if (!(q.z > -1 && q.z < 1)) return null;
    const perUnit = size.y / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2));
    const hh = (sprite.scale.y * perUnit) / d / 2, hw = (sprite.scale.x * perUnit) / d / 2;
    const x = (q.x + 1) / 2 * size.x, y = (1 - q.y) / 2 * size.y;
    return { x0: x - hw, x1: x + hw, y0: y - hh, y1: y + hh };
  }

  // Tick labels thinned by the room on the screen (a short pane, a far camera): each axis keeps
  // every second, fourth, … label until its own no longer overlap, and a label that would
  // overlap one kept before it (the axes' names first, then t, x1 and x2) is hidden.
  thinLabels() {
    const axes = [(this.tLabels || []).slice(0, this.tUsed || 0), this.x1Labels || [], this.x2Labels || []];
    const titles = [...(this.titles || []), ...(this.tTitle ? [this.tTitle] : [])];
    const overlap = (a, b) => a && b && a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
    const kept = titles.map((s) => this.screenRect(s)).filter(Boolean);
    for (const labels of axes) {
      const rects = labels.map((s) => this.screenRect(s));
      const clashes = (stride) => {
        const shown = rects.filter((r, i) => i % stride === 0 && r);
        return shown.some((r, i) => shown.slice(i + 1).some((o) => overlap(r, o)));
      };
      let stride = 1;
      while (stride < labels.length && clashes(stride)) stride *= 2;
      labels.forEach((s, i) => {
        const r = rects[i], show = Boolean(r) && i % stride === 0 && !kept.some((k) => overlap(k, r));
        s.visible = show;
        if (show) kept.push(r);
      });
    }
  }

  // The screen boxes of the labels shown (the tests read them).
  labelRects() {
    const out = [];
    this.scene.traverseVisible((o) => { if (o.isSprite) { const r = this.screenRect(o); if (r) out.push({ text: o.userData.text, ...r }); } });
    return out;
  }

  // A label is as tall as setLabel made it, and at least LABEL_PX pixels tall however small the
  // view or far the camera (a short pane would make the arena's share of it unreadable).
  keepLabelsLegible() {
    const perUnit = this.renderer.getSize(new THREE.Vector2()).y / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2));
    this.scene.traverse((o) => {  // hidden ones too: thinLabels measures them
      if (!o.isSprite || !o.userData.h) return;
      const h = Math.max(o.userData.h, LABEL_PX * this.camera.position.distanceTo(o.getWorldPosition(this.scratch)) / perUnit);
      o.scale.set(h * o.userData.aspect, h, 1);
    });
  }

  // The scene in three parts. The frame (floor, box, axes, time plane) is rebuilt only when the
  // state space or the time scale changes. The prisms (target and obstacles) follow every arena
  // edit: a box or a ball is a shared unit shape scaled into place, so a drag moves meshes and
  // uploads nothing (rebuilding the frame and new materials with it made the next render about
  // 8 times slower). What a result draws (the funnel tube, a line and a marker a run) lives in
  // buffers updated in place, a draw range marking what is used, and grows only when a result
  // needs more room.
  clearFrame() {
    if (!this.statics) return;
    this.group.remove(this.statics);
    // (sprites share one geometry, and their textures are kept by text)
    this.statics.traverse((c) => { if (c.geometry && !c.isSprite) c.geometry.dispose(); if (c.material) c.material.dispose(); });
    this.statics = null;
  }

  buildFrame(sc, H) {
    this.clearFrame();
    const g = this.statics = new THREE.Group();
    this.group.add(g);
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(hi[0] - lo[0], hi[1] - lo[1]),
      new THREE.MeshBasicMaterial({ color: 0xf3f4f6, side: THREE.DoubleSide }));
    floor.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0);
    g.add(floor);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(hi[0] - lo[0], hi[1] - lo[1], H)),
      new THREE.LineBasicMaterial({ color: 0xbbbbbb }));
    edges.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, H / 2);
    g.add(edges);
    this.buildGroundAxes(g, lo, hi);
    this.buildTimePlane(g, lo, hi);
  }

  // The target's and the obstacles' prisms, `H` tall: meshes kept from the last arena and moved,
  // more made when there are more shapes, the rest hidden; a polygon's extrusion is its own.
  updatePrisms(sc, H) {
    if (!this.prisms) {
      this.prisms = new THREE.Group();
      this.group.add(this.prisms);
      this.unitBox = new THREE.BoxGeometry(1, 1, 1);
      this.unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 48).rotateX(Math.PI / 2);
      const lambert = (color, opacity) => new THREE.MeshLambertMaterial({ color, transparent: true, opacity, depthWrite: opacity > 0.9 });
      this.targetMaterial = lambert(0x22c55e, 0.25);
      this.obstacleMaterial = lambert(0x6b7280, 0.55);
    }
    const meshes = this.prisms.children;
    let used = 0;
    const shared = (geometry) => geometry === this.unitBox || geometry === this.unitCylinder;
    // A unit shape is centred and 1 tall: raised and stretched to [0, H]; an extrusion is H tall.
    const place = (geometry, material, x, y, sx, sy) => {
      let m = meshes[used++];
      if (!m) { m = new THREE.Mesh(geometry, material); this.prisms.add(m); }
      if (m.geometry !== geometry) {
        if (!shared(m.geometry)) m.geometry.dispose();
        m.geometry = geometry;
      }
      const unit = shared(geometry);
      m.material = material;
      m.position.set(x, y, unit ? H / 2 : 0);
      m.scale.set(sx, sy, unit ? H : 1);
      m.visible = true;
    };
    const box = (o, material) => place(this.unitBox, material, (o.lower[0] + o.upper[0]) / 2, (o.lower[1] + o.upper[1]) / 2,
      o.upper[0] - o.lower[0], o.upper[1] - o.lower[1]);
    box(sc.target, this.targetMaterial);
    for (const o of sc.obstacles || []) {
      if (o.shape === 'box') box(o, this.obstacleMaterial);
      else if (o.shape === 'ball') place(this.unitCylinder, this.obstacleMaterial, o.center[0], o.center[1], o.radius, o.radius);
      else if (o.shape === 'polygon') {
        const s = new THREE.Shape(o.vertices.map((v) => new THREE.Vector2(v[0], v[1])));
        place(new THREE.ExtrudeGeometry(s, { depth: H, bevelEnabled: false }), this.obstacleMaterial, 0, 0, 1, 1);
      }
    }
    for (let i = used; i < meshes.length; i++) meshes[i].visible = false;
  }

  // The floor's grid at the x1 and x2 ticks; the x1 axis along the front edge (x2 = lower) and
  // the x2 axis along the right one (x1 = upper), each with tick marks, values and its name.
  buildGroundAxes(g, lo, hi) {
    const span = Math.max(hi[0] - lo[0], hi[1] - lo[1]), tick = span * 0.02, gap = span * 0.07;
    const t0 = ticks(lo[0], hi[0], 6), t1 = ticks(lo[1], hi[1], 6);
    const grid = [], marks = [];
    this.x1Labels = []; this.x2Labels = [];
    for (const { v, label } of t0) {
      grid.push(v, lo[1], 0, v, hi[1], 0);
      marks.push(v, lo[1], 0, v, lo[1] - tick, 0);
      this.x1Labels.push(this.label(label, v, lo[1] - gap, 0));
    }
    for (const { v, label } of t1) {
      grid.push(lo[0], v, 0, hi[0], v, 0);
      marks.push(hi[0], v, 0, hi[0] + tick, v, 0);
      this.x2Labels.push(this.label(label, hi[0] + gap, v, 0));
    }
    this.titles = [this.label('x1', (lo[0] + hi[0]) / 2, lo[1] - 2.2 * gap, 0, 1.3), this.label('x2', hi[0] + 2.2 * gap, (lo[1] + hi[1]) / 2, 0, 1.3)];
    g.add(...this.x1Labels, ...this.x2Labels, ...this.titles);
    const segments = (points, color) => {
      const geom = new THREE.BufferGeometry();
      geom.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
      return new THREE.LineSegments(geom, new THREE.LineBasicMaterial({ color }));
    };
    const gridLines = segments(grid, GRID);
    gridLines.position.z = 1e-4 * span;  // above the floor, below everything else
    g.add(gridLines, segments(marks, AXIS));
  }

  // The plane at the scrubber's time over the state space, with its outline; setTime moves it.
  buildTimePlane(g, lo, hi) {
    const w = hi[0] - lo[0], h = hi[1] - lo[1];
    const p = this.timePlane = new THREE.Group();
    const sheet = new THREE.Mesh(new THREE.PlaneGeometry(w, h), new THREE.MeshBasicMaterial({ color: PLANE, transparent: true, opacity: 0.1,
      side: THREE.DoubleSide, depthWrite: false }));
    sheet.position.z = 2e-4 * Math.max(w, h);  // at t = 0 above the floor, not fighting it
    p.add(sheet);
    p.add(new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.PlaneGeometry(w, h)), new THREE.LineBasicMaterial({ color: PLANE })));
    p.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0);
    g.add(p);
  }

  // A text label at (x, y, z), facing the camera, its height a fraction of the arena's span (so
  // a PNG of any size shows it alike); textures are kept by text (the t axis reuses them).
  label(text, x, y, z, scale = 1) {
    const s = new THREE.Sprite(new THREE.SpriteMaterial({ depthTest: false, transparent: true }));
    s.renderOrder = 10;
    this.setLabel(s, text, scale);
    s.position.set(x, y, z);
    return s;
  }
  setLabel(sprite, text, scale = 1) {
    this.textures = this.textures || new Map();
    let t = this.textures.get(text);
    if (!t) {
      const c = document.createElement('canvas'), px = 48, ctx = c.getContext('2d');
      ctx.font = `${px}px system-ui, sans-serif`;
      c.width = Math.ceil(ctx.measureText(text).width) + 8; c.height = Math.ceil(px * 1.3);
      ctx.font = `${px}px system-ui, sans-serif`;
      ctx.fillStyle = '#1d232b'; ctx.textAlign = 'center'; ctx.textBaseline = 'middle';
      ctx.fillText(text, c.width / 2, c.height / 2);
      const texture = new THREE.CanvasTexture(c);
      texture.colorSpace = THREE.SRGBColorSpace;
      t = { texture, aspect: c.width / c.height };
      this.textures.set(text, t);
    }
    if (sprite.material.map !== t.texture) { sprite.material.map = t.texture; sprite.material.needsUpdate = true; }
    sprite.userData.text = text;
    sprite.userData.h = this.span * 0.045 * scale;
    sprite.userData.aspect = t.aspect;
  }

  // The t axis at the back left edge (x1, x2 = lower), ticks every nice step up to the longest
  // run's end `T`: its marks in a buffer updated in place, its labels reused sprites.
  updateTimeAxis(lo, T, Z) {
    if (!this.tAxis) {
      this.tAxis = new THREE.Group();
      this.tMarks = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: AXIS }));
      this.tMarks.frustumCulled = false;
      this.tTitle = this.label('t [s]', 0, 0, 0, 1.3);
      this.tAxis.add(this.tMarks, this.tTitle);
      this.tLabels = [];
      this.group.add(this.tAxis);
    }
    const tk = ticks(0, T, 5), tick = this.span * 0.02, gap = this.span * 0.06;
    const [pos] = this.fitBuffers(this.tMarks, 2 + 2 * tk.length, ['position']);
    pos.set([lo[0], lo[1], 0, lo[0], lo[1], Z(T)]);
    tk.forEach(({ v, label }, i) => {
      pos.set([lo[0], lo[1], Z(v), lo[0] - tick, lo[1] - tick, Z(v)], 6 + 6 * i);
      if (!this.tLabels[i]) { this.tLabels[i] = this.label(label, 0, 0, 0); this.tAxis.add(this.tLabels[i]); }
      const s = this.tLabels[i];
      if (s.userData.text !== label || s.userData.span !== this.span) { this.setLabel(s, label); s.userData.span = this.span; }
      s.visible = true;
      s.position.set(lo[0] - gap, lo[1] - gap, Z(v));
    });
    for (let i = tk.length; i < this.tLabels.length; i++) this.tLabels[i].visible = false;
    this.tUsed = tk.length;
    this.setLabel(this.tTitle, 't [s]', 1.3);
    this.tTitle.position.set(lo[0] - gap, lo[1] - gap, Z(T) + 2 * gap);
  }

  // The texts of the labels shown (the tests read them).
  labelTexts() {
    const out = [];
    this.scene.traverseVisible((o) => { if (o.isSprite) out.push(o.userData.text); });
    return out;
  }

  // `object`'s geometry with room for `count` vertices of each named attribute (item size 3, or
  // 1 for lineDistance), its draw range set to them: the same buffers while they fit, twice the
  // room when they do not.
  fitBuffers(object, count, names) {
    let geom = object.geometry;
    const room = geom.getAttribute(names[0]) ? geom.getAttribute(names[0]).count : 0;
    if (count > room) {
      geom.dispose();
      geom = object.geometry = new THREE.BufferGeometry();
      const size = Math.max(count, 2 * room, 64);
      for (const name of names) {
        const item = name === 'lineDistance' ? 1 : 3;
        geom.setAttribute(name, new THREE.BufferAttribute(new Float32Array(item * size), item).setUsage(THREE.DynamicDrawUsage));
      }
      this.grown++;
    }
    for (const name of names) geom.getAttribute(name).needsUpdate = true;
    geom.setDrawRange(0, count);
    return names.map((name) => geom.getAttribute(name).array);
  }

  // The funnel of run `run` as the four faces of the box [l0,u0] x [l1,u1] swept over t; a
  // guided run's as a piece a leg (its own samples, the switching state's two funnels apart), so
  // no skin is stretched across a switch where the funnel jumps. All pieces share one buffer;
  // `funnelPieces` says which vertices are whose: { leg (null without legs), first, count, t0, t1 }.
  updateFunnel(run, Z) {
    if (!this.funnel) {
      this.funnel = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshLambertMaterial({ color: 0x1f6feb, transparent: true,
        opacity: 0.18, side: THREE.DoubleSide, depthWrite: false }));
      this.funnel.frustumCulled = false;  // its bounds change with every result
      this.group.add(this.funnel);
    }
    const f = run && run.funnel;
    const n = f && f.t.length > 1 ? f.t.length : 0;
    const spans = !n ? [] : run.legs && run.legs.length ? run.legs.map((leg, i) => ({ leg: i, ...legSamples(f.t, leg) }))
      : [{ leg: null, from: 0, to: n - 1 }];
    const stride = Math.max(1, Math.floor(n / 400));
    const pieces = spans.filter((p) => p.to > p.from).map((p) => {
      const idx = [];
      for (let j = p.from; j < p.to; j += stride) idx.push(j);
      idx.push(p.to);
      return { ...p, idx };
    });
    const quads = pieces.reduce((a, p) => a + p.idx.length - 1, 0);
    this.funnel.visible = quads > 0;
    this.funnelPieces = [];
    if (!quads) return;
    const [pos, nor] = this.fitBuffers(this.funnel, quads * 24, ['position', 'normal']);
    const ring = (j) => {
      const l = f.lower[j], u = f.upper[j], z = Z(f.t[j]);
      return [l[0], l[1], z, u[0], l[1], z, u[0], u[1], z, l[0], u[1], z];
    };
    let o = 0;
    const put = (r, s) => { pos[o] = r[3 * s]; pos[o + 1] = r[3 * s + 1]; pos[o + 2] = r[3 * s + 2]; o += 3; };
    for (const { leg, idx } of pieces) {
      const first = o / 3;
      let a = ring(idx[0]);
      for (let q = 0; q + 1 < idx.length; q++) {
        const b = ring(idx[q + 1]);
        for (let s = 0; s < 4; s++) {
          const s2 = (s + 1) % 4, from = o;
          put(a, s); put(a, s2); put(b, s2); put(a, s); put(b, s2); put(b, s);
          // flat normals, a triangle's to its three vertices (what computeVertexNormals gives)
          for (let v = from; v < o; v += 9) {
            const ux = pos[v + 3] - pos[v], uy = pos[v + 4] - pos[v + 1], uz = pos[v + 5] - pos[v + 2];
            const wx = pos[v + 6] - pos[v], wy = pos[v + 7] - pos[v + 1], wz = pos[v + 8] - pos[v + 2];
            let nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
            const len = Math.hypot(nx, ny, nz) || 1;
            nx /= len; ny /= len; nz /= len;
            for (let c = 0; c < 9; c += 3) { nor[v + c] = nx; nor[v + c + 1] = ny; nor[v + c + 2] = nz; }
          }
        }
        a = b;
      }
      this.funnelPieces.push({ leg, first, count: o / 3 - first, t0: f.t[idx[0]], t1: f.t[idx[idx.length - 1]] });
    }
  }

  // The picked run's legs (run `k`, the 2D arena's): each leg's target as a dashed box outline
  // over the leg's time span [t_begin, t_switch], and a ring where it switches to the next (the
  // state at t_switch), in the run's colour; both in buffers updated in place. `legMarks` keeps
  // what the hover names: { targets: [{ i, box, t0, t1 }], switches: [{ i, p: [x, y, z] }], n }.
  updateLegs(run, k, Z) {
    if (!this.legBoxes) {
      this.legBoxes = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineDashedMaterial({ transparent: true, opacity: 0.8 }));
      this.legSwitches = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ size: 11, sizeAttenuation: false,
        transparent: true, alphaTest: 0.2 }));
      this.legBoxes.frustumCulled = this.legSwitches.frustumCulled = false;
      this.legSwitches.renderOrder = 5;
      this.group.add(this.legBoxes, this.legSwitches);
    }
    const legs = (run && run.legs) || [];
    const col = COLORS[k % COLORS.length];
    this.legMarks = { targets: [], switches: [], n: legs.length };
    this.legBoxes.visible = legs.length > 0;
    const points = switchPoints(run);
    this.legSwitches.visible = points.length > 0;
    if (!legs.length) return;
    const m = this.legBoxes.material;
    m.color.set(col); m.dashSize = this.span * 0.012; m.gapSize = this.span * 0.008;
    const [pos, dist] = this.fitBuffers(this.legBoxes, 24 * legs.length, ['position', 'lineDistance']);
    let o = 0;
    legs.forEach((leg, i) => {
      const lo = leg.target.lower, hi = leg.target.upper, z0 = Z(leg.t_begin), z1 = Z(leg.t_switch);
      const c = (a, b, z) => [a ? hi[0] : lo[0], b ? hi[1] : lo[1], z];
      const edges = [];
      for (const z of [z0, z1]) edges.push([c(0, 0, z), c(1, 0, z)], [c(1, 0, z), c(1, 1, z)], [c(1, 1, z), c(0, 1, z)], [c(0, 1, z), c(0, 0, z)]);
      for (const [a, b] of [[0, 0], [1, 0], [1, 1], [0, 1]]) edges.push([c(a, b, z0), c(a, b, z1)]);
      for (const [p, q] of edges) {
        pos.set(p, 3 * o); pos.set(q, 3 * o + 3);
        dist[o] = 0; dist[o + 1] = Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
        o += 2;
      }
      this.legMarks.targets.push({ i, edges });
    });
    const sm = this.legSwitches.material;
    if (sm.userData.color !== col) { sm.map = ringTexture(col); sm.userData.color = col; sm.needsUpdate = true; }
    if (!points.length) return;
    const [sp] = this.fitBuffers(this.legSwitches, points.length, ['position']);
    points.forEach(({ i, t, x }, q) => {
      const p = [x[0], x[1], Z(t)];
      sp.set(p, 3 * q);
      this.legMarks.switches.push({ i, p });
    });
  }

  // What the pointer at (px, py), in CSS pixels of the view, is over: the words of the nearest
  // switching ring within 8 px, else of a leg target's outline within 5 px, else null.
  hoverText(px, py) {
    const lm = this.legMarks;
    if (!lm || !lm.n) return null;
    const size = this.renderer.getSize(new THREE.Vector2());
    const screen = (p) => {
      const q = this.scratch.set(p[0], p[1], p[2]).project(this.camera);
      return q.z > -1 && q.z < 1 ? [(q.x + 1) / 2 * size.x, (1 - q.y) / 2 * size.y] : null;
    };
    const run = this.legRun;
    let best = null, bestD = 8;
    for (const { i, p } of lm.switches) {
      const s = screen(p);
      const d = s ? Math.hypot(s[0] - px, s[1] - py) : Infinity;
      if (d < bestD) { bestD = d; best = legSwitchTitle(i, lm.n, run.legs[i]); }
    }
    if (best) return best;
    bestD = 5;
    for (const { i, edges } of lm.targets) {
      for (const [a, b] of edges) {
        const sa = screen(a), sb = screen(b);
        if (!sa || !sb) continue;
        const dx = sb[0] - sa[0], dy = sb[1] - sa[1], len2 = dx * dx + dy * dy || 1;
        const u = Math.min(1, Math.max(0, ((px - sa[0]) * dx + (py - sa[1]) * dy) / len2));
        const d = Math.hypot(sa[0] + u * dx - px, sa[1] + u * dy - py);
        if (d < bestD) { bestD = d; best = legTargetTitle(i, lm.n); }
      }
    }
    return best;
  }

  // The hover's words in a tip beside the pointer (none while a button is down: an orbit).
  onHover(e) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const text = e.buttons ? null : this.hoverText(e.clientX - r.left, e.clientY - r.top);
    this.tip.hidden = !text;
    if (!text) return;
    this.tip.textContent = text;
    this.tip.style.left = `${e.clientX - r.left + 12}px`;
    this.tip.style.top = `${e.clientY - r.top + 12}px`;
  }

  // A line and a marker a run, in place; those of runs beyond the result's hidden.
  updateRuns(runs, Z, span) {
    this.lines = this.lines || [];
    runs.forEach((r, i) => {
      if (!this.lines[i]) {
        const color = COLORS[i % COLORS.length];
        const line = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color }));
        const marker = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshBasicMaterial({ color }));
        line.frustumCulled = false;
        this.group.add(line, marker);
        this.lines[i] = { line, marker };
      }
      const { line, marker } = this.lines[i];
      const tj = r.trajectory;
      const shown = Boolean(tj && tj.t.length >= 2);
      line.visible = marker.visible = shown;
      marker.userData = { tj: shown ? tj : null };
      if (!shown) return;
      const stride = Math.max(1, Math.floor(tj.t.length / 1500));
      const count = Math.ceil(tj.t.length / stride);
      const [pos] = this.fitBuffers(line, count, ['position']);
      for (let j = 0, o = 0; j < tj.t.length; j += stride, o += 3) { pos[o] = tj.x[j][0]; pos[o + 1] = tj.x[j][1]; pos[o + 2] = Z(tj.t[j]); }
      marker.scale.setScalar(span * 0.012);
    });
    for (let i = runs.length; i < this.lines.length; i++) this.lines[i].line.visible = this.lines[i].marker.visible = false;
    this.markers = this.lines.slice(0, runs.length).map((l) => l.marker).filter((m) => m.userData.tj);
  }

  update(sc, result, k, tmax) {
    if (!this.ok || !sc) return;
    const first = !this.built;
    this.built = true;
    this.grown = this.grown || 0;
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    const span = this.span = Math.max(hi[0] - lo[0], hi[1] - lo[1]);
    const T = tmax > 0 ? tmax : 1;
    this.tScale = span / T;
    const Z = (t) => t * this.tScale;
    const H = span;
    const frameKey = JSON.stringify([sc.state_space, H]);
    if (frameKey !== this.frameKey) { this.buildFrame(sc, H); this.frameKey = frameKey; }
    const prismKey = JSON.stringify([H, sc.target, sc.obstacles || []]);
    if (prismKey !== this.prismKey) { this.updatePrisms(sc, H); this.prismKey = prismKey; }
    const runs = result ? result.runs : [];
    this.updateFunnel(runs[k], Z);
    this.legRun = runs[k];
    this.updateLegs(runs[k], k, Z);
    this.updateRuns(runs, Z, span);
    this.updateTimeAxis(lo, T, Z);
    this.frame = { c: new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, H / 2), d: span * 3.9 };
    if (first) this.preset('iso');
    this.placeAtTime(this.time || 0);  // drawn by the caller's setTime (views.js), once
  }

  setTime(t) {
    this.placeAtTime(t);
    this.draw();
  }

  // The time plane and the runs' markers at time `t`.
  placeAtTime(t) {
    this.time = t;
    if (!this.ok) return;
    if (this.timePlane) this.timePlane.position.z = t * (this.tScale || 1);
    for (const m of this.markers) {
      const tj = m.userData.tj;
      const p = sampleAt(tj.t, tj.x, t);
      const tt = Math.min(t, tj.t[tj.t.length - 1]);
      m.position.set(p[0], p[1], tt * (this.tScale || 1));
    }
  }

  preset(name) {
    if (!this.ok) return;
    const { c, d } = this.frame;
    const dir = name === 'top' ? new THREE.Vector3(0, -0.001, 1) : name === 'side' ? new THREE.Vector3(0, -1, 0.0001)
      : new THREE.Vector3(1, -1.3, 0.9);
    dir.normalize().multiplyScalar(d);
    this.camera.position.copy(c).add(dir);
    this.controls.target.copy(c);
    this.controls.update();
    this.draw();
  }

  // The camera as [position, target] in six numbers, and back (a share link keeps it).
  getCamera() { return [...this.camera.position.toArray(), ...this.controls.target.toArray()]; }
  setCamera(c) {
    if (!this.ok) return;
    this.camera.position.fromArray(c, 0);
    this.controls.target.fromArray(c, 3);
    // looking straight along t (a link's rounded top view) leaves lookAt no side: tilt it a hair
    const dir = this.camera.position.clone().sub(this.controls.target);
    if (Math.hypot(dir.x, dir.y) < 1e-6 * dir.length()) this.camera.position.y -= 1e-3 * dir.length();
    this.controls.update();
    this.draw();
  }

  // The size the view is shown at, in CSS pixels.
  shownSize() { const v = this.renderer.getSize(new THREE.Vector2()); return { width: v.x, height: v.y }; }

  // The scene as a `width` × `height` PNG blob, seen by the camera as it is (its vertical field
  // of view, the picture's own aspect): the renderer drawn at that size for one frame and
  // copied, then put back, all before the page paints. The browser may cap the drawing buffer;
  // `width` and `height` of the answer say what the picture holds.
  async toPng(width, height) {
    const r = this.renderer, shown = this.shownSize(), ratio = r.getPixelRatio();
    r.setPixelRatio(1);
    r.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.draw();
    const gl = r.getContext();
    const c = document.createElement('canvas');
    c.width = gl.drawingBufferWidth; c.height = gl.drawingBufferHeight;
    c.getContext('2d').drawImage(r.domElement, 0, 0);
    r.setPixelRatio(ratio);
    r.setSize(shown.width, shown.height, false);
    this.camera.aspect = shown.width / shown.height;
    this.camera.updateProjectionMatrix();
    this.draw();
    const blob = await new Promise((ok) => c.toBlob(ok, 'image/png'));
    return { blob, width: c.width, height: c.height };
  }
}
