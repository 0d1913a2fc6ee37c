// Time plots with uPlot: one funnel band plot per constrained component (lower/upper as a band,
// the trajectory inside, circumvent windows shaded) and one plot per input component.
// All plots share one time axis: cursor and zoom are synchronised, the scrubber sets a cursor.
import uPlot from 'uplot';
import { COLORS } from './util.js';

// Components named as the runs table, the log and the 3D axes name them.
const name = (i) => `x${i + 1}`;

// The plugins read what they draw from `extra`, the plot's own, so that a plot updated in place
// draws the new run's windows and switches.
function shadePlugin(extra, strong = false) {
  return {
    hooks: {
      drawClear: (u) => {
        const ctx = u.ctx;
        ctx.save();
        for (const w of extra.windows) {
          const a = u.valToPos(w[0], 'x', true), b = u.valToPos(w[1], 'x', true);
          ctx.fillStyle = w[2] === 'lower' ? `rgba(230,126,34,${strong ? 0.32 : 0.16})` : `rgba(155,89,182,${strong ? 0.32 : 0.16})`;
          ctx.fillRect(a, u.bbox.top, Math.max(1, b - a), u.bbox.height);
        }
        ctx.restore();
      },
    },
  };
}

// Vertical lines at the times a guided run switches from one leg to the next (each leg's t_switch
// but the last's): the funnel jumps there, to the next leg's.
function switchPlugin(extra) {
  return {
    hooks: {
      draw: (u) => {
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = 'rgba(90,90,90,0.55)';
        ctx.lineWidth = Math.max(1, devicePixelRatio);
        ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
        ctx.beginPath();
        for (const t of extra.switches) {
          const x = Math.round(u.valToPos(t, 'x', true)) + 0.5;
          if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
        }
        ctx.stroke();
        ctx.restore();
      },
    },
  };
}
const switchTimes = (run) => (run.legs || []).slice(0, -1).map((l) => l.t_switch);

// Resample ys (rows) from ts onto grid tq (both increasing).
function resample(ts, rows, k, tq) {
  const out = new Array(tq.length);
  let j = 0;
  for (let q = 0; q < tq.length; q++) {
    const t = tq[q];
    while (j < ts.length - 2 && ts[j + 1] < t) j++;
    if (t <= ts[0]) { out[q] = rows[0][k]; continue; }
    if (t >= ts[ts.length - 1]) { out[q] = rows[ts.length - 1][k]; continue; }
    const a = (t - ts[j]) / ((ts[j + 1] - ts[j]) || 1);
    out[q] = rows[j][k] + a * (rows[j + 1][k] - rows[j][k]);
  }
  return out;
}

// Column k of rows (at times ts) on the times tq, null outside [ts[0], ts[last]] (so a run that
// ended earlier stops there instead of running flat).
function onGrid(ts, rows, k, tq) {
  const inside = resample(ts, rows, k, tq);
  const first = ts[0], last = ts[ts.length - 1];
  return inside.map((v, q) => (tq[q] < first || tq[q] > last ? null : v));
}

export class Plots {
  constructor(funnelsEl, inputEl) {
    this.fEl = funnelsEl; this.iEl = inputEl;
    this.plots = [];
    this.shape = '';               // what the plots drawn show but their data (draw())
    this.syncing = false;
    this.ro = new ResizeObserver(() => this.resize());
    this.ro.observe(funnelsEl); this.ro.observe(inputEl);
  }

  destroy() { for (const p of this.plots) p.u.destroy(); this.plots = []; this.shape = ''; this.fEl.innerHTML = ''; this.iEl.innerHTML = ''; }

  sizeFor(container, n) {
    const r = container.getBoundingClientRect();
    const w = Math.max(200, (r.width - 16 - 8 * (n - 1)) / n);
    const h = Math.max(110, r.height - 58);
    return { width: Math.floor(w), height: Math.floor(h) };
  }

  resize() {
    for (const p of this.plots) {
      const box = p.container.getBoundingClientRect();
      if (box.width === 0) continue;
      const n = p.container.querySelectorAll('.plot').length;
      p.u.setSize(this.sizeFor(p.container, n));
    }
  }

  onScale(u) {
    if (this.syncing) return;
    this.syncing = true;
    const { min, max } = u.scales.x;
    for (const p of this.plots) if (p.u !== u) p.u.setScale('x', { min, max });
    this.syncing = false;
  }

  // A plot of `data` in `container` (one of its `n`); `extra` what its plugins draw.
  make(container, title, opts, data, n, extra = {}) {
    const div = document.createElement('div');
    div.className = 'plot';
    const h = document.createElement('h4');
    h.textContent = title;
    div.appendChild(h);
    container.appendChild(div);
    const size = this.sizeFor(container, n);
    const self = this;
    const u = new uPlot({
      ...size,
      cursor: { y: false, sync: { key: 'funnelras-time' }, drag: { x: true, y: false } },
      scales: { x: { time: false } },
      legend: { show: true },
      hooks: { setScale: [(uu, key) => { if (key === 'x') self.onScale(uu); }] },
      ...opts,
    }, data, div);
    this.plots.push({ u, container, extra });
    return u;
  }

  // result: the API result; k: index of the run shown; tmax: shared time range
  update(result, k, tmax) { this.draw(result && result.runs[k], k, tmax); }

  // One run's plots. `ghost`: another run drawn dimmed behind it (the inspector's final result);
  // `focus`: one window [t0, t1, side, dim] shaded strongly instead of the run's circumvents (the
  // circumvent an iteration added). Without a ghost the samples are drawn on the run's own times.
  // A new run whose plots have the same shape as those drawn (the same run shown, components and
  // inputs, series, titles and fixed ranges) is drawn into them (uPlot's setData): building a
  // uPlot costs a layout of its own, five of them on each answer of a drag.
  draw(run, k, tmax, { ghost = null, focus = null } = {}) {
    if (!run || !run.funnel || !run.funnel.t || run.funnel.t.length < 2) {
      this.destroy();
      const msg = run ? `run T${k + 1}: ${run.status.replace('_', ' ')}${run.reason ? ' — ' + run.reason : ''} (no trajectory)` : 'no result yet';
      this.fEl.innerHTML = `<p class="hint"></p>`; this.fEl.firstChild.textContent = msg;
      this.iEl.innerHTML = `<p class="hint"></p>`; this.iEl.firstChild.textContent = msg;
      return;
    }
    const specs = this.specs(run, k, tmax, ghost, focus);
    const shape = JSON.stringify([k, specs.map((p) => [p.container === this.fEl, p.title, p.opts.series.length, p.xRange, p.yRange])]);
    if (shape === this.shape) {
      specs.forEach((p, j) => { Object.assign(this.plots[j].extra, p.extra); this.plots[j].u.setData(p.data); });
      return;
    }
    this.destroy();
    for (const p of specs) this.make(p.container, p.title, p.opts, p.data, p.n, p.extra);
    this.shape = shape;
  }

  // What draw() plots for a run: each plot's container, title, options, data, count in its
  // container, the x and y ranges it fixes (or null) and what its plugins draw.
  specs(run, k, tmax, ghost, focus) {
    const out = [];
    const col = COLORS[k % COLORS.length];
    const f = run.funnel, tj = run.trajectory;
    const nc = f.lower[0].length;
    const same = f.t.length === tj.t.length && f.t.every((v, i) => v === tj.t[i]);
    const shown = ghost && ghost.funnel && ghost.funnel.t.length > 1 ? ghost : null;
    const switches = switchTimes(run);
    const grid = shown ? [...new Set([...f.t, ...shown.funnel.t])].sort((a, b) => a - b) : f.t;
    for (let i = 0; i < nc; i++) {
      const lower = shown ? onGrid(f.t, f.lower, i, grid) : f.lower.map((r) => r[i]);
      const upper = shown ? onGrid(f.t, f.upper, i, grid) : f.upper.map((r) => r[i]);
      const xs = shown ? onGrid(tj.t, tj.x, i, grid) : same ? tj.x.map((r) => r[i]) : resample(tj.t, tj.x, i, f.t);
      const windows = focus ? (focus[3] === i ? [focus] : [])
        : (run.circumvents || []).filter((c) => c.dim === i).map((c) => [c.center - c.radius, c.center + c.radius, c.side]);
      const value = (d) => (u, v) => v == null ? '—' : v.toFixed(d);
      const series = [
        { label: 't [s]', value: value(3) },
        { label: 'lower', stroke: 'rgba(31,111,235,0.8)', width: 1, value: value(3) },
        { label: 'upper', stroke: 'rgba(31,111,235,0.8)', width: 1, value: value(3) },
        { label: name(i), stroke: col, width: 2, value: value(3) },
      ];
      const data = [grid, lower, upper, xs];
      if (shown) {
        const g = shown.funnel, gt = shown.trajectory;
        series.push({ label: 'final lower', stroke: 'rgba(100,110,120,0.35)', width: 1, dash: [4, 3], value: value(3) },
          { label: 'final upper', stroke: 'rgba(100,110,120,0.35)', width: 1, dash: [4, 3], value: value(3) },
          { label: `final ${name(i)}`, stroke: 'rgba(100,110,120,0.45)', width: 1.5, value: value(3) });
        data.push(onGrid(g.t, g.lower, i, grid), onGrid(g.t, g.upper, i, grid), onGrid(gt.t, gt.x, i, grid));
      }
      const extra = { windows, switches };
      const xRange = shown && tmax > 0 ? tmax : null;
      out.push({ container: this.fEl, n: nc, data, extra, xRange, yRange: null,
        title: `funnel on ${name(i)} (shaded: ${focus ? 'the window of the circumvent added' : 'circumvent windows'}${switches.length ? '; dashed: leg switches' : ''})`,
        opts: {
          plugins: [shadePlugin(extra, Boolean(focus)), switchPlugin(extra)],
          series,
          bands: [{ series: [2, 1], fill: 'rgba(31,111,235,0.12)' }],
          scales: { x: { time: false, ...(xRange ? { range: () => [0, xRange] } : {}) } },
          axes: [{ label: 't [s]', labelSize: 18 }, { size: 50 }],
        } });
    }
    const m = tj.u[0] ? tj.u[0].length : 0;
    for (let j = 0; j < m; j++) {
      const values = tj.u.map((r) => r[j]);
      // An input that never moves (u3 of the omnidirectional robot, whose heading is not
      // constrained) is said in the title and drawn on a range around its value, not uPlot's
      // 0 to 100 for a flat line.
      const lo = Math.min(...values), hi = Math.max(...values);
      const flat = values.length > 0 && hi - lo <= 1e-12 * Math.max(1, Math.abs(hi));
      out.push({ container: this.iEl, n: m, data: [tj.t, values], extra: {}, xRange: null, yRange: flat ? hi : null,
        title: `input u${j + 1}${flat ? ` (${+hi.toPrecision(4)} throughout)` : ''}`,
        opts: {
          series: [
            { label: 't [s]', value: (u, v) => v == null ? '—' : v.toFixed(3) },
            { label: `u${j + 1}`, stroke: col, width: 1.5, value: (u, v) => v == null ? '—' : v.toFixed(2) },
          ],
          scales: { x: { time: false }, ...(flat ? { y: { range: () => [hi - 1, hi + 1] } } : {}) },
          axes: [{ label: 't [s]', labelSize: 18 }, { size: 60 }],
        } });
    }
    return out;
  }

  setTime(t) {
    for (const p of this.plots) {
      const u = p.u;
      if (!u.bbox || u.bbox.width === 0) continue;
      const left = u.valToPos(t, 'x');
      if (!(left >= 0 && left <= u.bbox.width / devicePixelRatio + 1)) continue;
      u.setCursor({ left, top: 10 }, false);
    }
  }

  // One PNG of every plot canvas in a container.
  toCanvas(container) {
    const canvases = [...container.querySelectorAll('canvas')];
    if (!canvases.length) return null;
    const w = canvases.reduce((a, c) => a + c.width, 0), h = Math.max(...canvases.map((c) => c.height));
    const out = document.createElement('canvas');
    out.width = w; out.height = h;
    const ctx = out.getContext('2d');
    ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, w, h);
    let x = 0;
    for (const c of canvases) { ctx.drawImage(c, x, 0); x += c.width; }
    return out;
  }
}
