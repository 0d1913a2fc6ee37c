// The guided strategy's legs in the studio (issue 19): each leg's target box and switching point
// in the arena, the leg count in the runs table, and a guide that finds no path shown as
// "no path" with its reason. Checked against the server's own result, asked separately.
// Run: FUNNELRAS_BIN=build/server/funnelras node --test tests/browser/legs.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { OUT, base, consoleErrors, importScenario, openPage, scenario, settled, useServerAndBrowser, root } from './harness.mjs';

useServerAndBrowser();
const SHOTS = '/work/notes/shots';
const maze = () => JSON.parse(fs.readFileSync(path.join(root, 'bench', 'maze-15.json'), 'utf8'));
const synthesize = async (sc) => {
  const res = await fetch(base + '/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(sc) });
  assert.equal(res.status, 200);
  return res.json();
};
// The state at time t along (ts, xs), linearly between samples.
function stateAt(ts, xs, t) {
  let j = 0;
  while (j < ts.length - 2 && ts[j + 1] < t) j++;
  const a = Math.min(1, Math.max(0, (t - ts[j]) / (ts[j + 1] - ts[j])));
  return xs[j].map((v, i) => v + a * (xs[j + 1][i] - v));
}
const num = (s) => Number(s);

test('maze-15: the guided run\'s legs are drawn where the server puts them, and counted in the runs table', async () => {
  const page = await openPage();
  const sc = maze();
  assert.equal(sc.params.algorithm.strategy, 'search');
  await importScenario(page, sc, 'maze-15.json');
  // the search strategy fails here; the runs panel offers guided, as the strategy picker does
  assert.equal((await page.evaluate(() => window.__funnelras.getResult().runs[0].status)), 'failed');
  const options = await page.$$eval('#p-algorithm-strategy option', (os) => os.map((o) => o.value));
  assert.ok(options.includes('guided'), String(options));
  await page.getByTestId('try-strategy-guided').click();
  await settled(page, 60000);
  const shown = await scenario(page);
  assert.equal(shown.params.algorithm.strategy, 'guided');

  const server = await synthesize(shown);
  const run = server.runs[0];
  assert.equal(run.status, 'success');
  const n = run.legs.length;
  assert.ok(n > 1, `${n} legs`);
  // the arena's mapping from the state-space rectangle drawn: x right, y up
  const space = await page.$eval('#arena .a-space', (r) => ['x', 'y', 'width', 'height'].map((k) => Number(r.getAttribute(k))));
  const lo = shown.state_space.lower, hi = shown.state_space.upper;
  const X = (x) => space[0] + (x - lo[0]) / (hi[0] - lo[0]) * space[2];
  const Y = (y) => space[1] + (hi[1] - y) / (hi[1] - lo[1]) * space[3];

  const boxes = await page.$$eval('#arena .a-leg-target', (rs) => rs.map((r) => ['x', 'y', 'width', 'height'].map((k) => Number(r.getAttribute(k)))));
  assert.equal(boxes.length, n);
  run.legs.forEach((leg, i) => {
    const want = [X(leg.target.lower[0]), Y(leg.target.upper[1]), X(leg.target.upper[0]) - X(leg.target.lower[0]), Y(leg.target.lower[1]) - Y(leg.target.upper[1])];
    want.forEach((v, j) => assert.ok(Math.abs(boxes[i][j] - v) < 0.5, `leg ${i + 1} box ${j}: ${boxes[i][j]} vs ${v}`));
  });
  // a switch marker per leg but the last, at the server's trajectory's state at t_switch
  const marks = await page.$$eval('#arena .a-leg-switch', (cs) => cs.map((c) => ({ cx: Number(c.getAttribute('cx')), cy: Number(c.getAttribute('cy')), title: c.textContent })));
  assert.equal(marks.length, n - 1);
  const tj = run.trajectory;
  for (let i = 0; i < n - 1; i++) {
    const p = stateAt(tj.t, tj.x, run.legs[i].t_switch);
    const d = Math.hypot(marks[i].cx - X(p[0]), marks[i].cy - Y(p[1]));
    assert.ok(d < 1.5, `leg ${i + 1}'s switch marker is ${d.toFixed(2)} px off`);
    assert.equal(marks[i].title, `leg ${i + 1} of ${n}: switches at t = ${run.legs[i].t_switch.toFixed(2)} s`);
  }
  // the runs table counts the legs
  assert.equal(await page.getByTestId('legs-0').textContent(), `· ${n} legs`);
  assert.equal(num(await page.locator('#runs tbody tr').first().locator('td').nth(2).textContent().then((t) => t.split(' ')[0])), run.iterations);
  // the funnel plots: a dashed line down each switching time (grey pixels, drawn opaque enough,
  // over much of the plot's height in that column); none an eighth of the way to the next switch
  const times = run.legs.slice(0, -1).map((l) => l.t_switch);
  const grey = await page.evaluate((ts) => window.__funnelras.funnelPlots().map((u) => {
    const column = (t) => {
      const x = Math.round(u.valToPos(t, 'x', true));
      const px = u.ctx.getImageData(x, u.bbox.top, 1, u.bbox.height).data;
      let n = 0;
      for (let j = 0; j < px.length; j += 4) {
        const [r, g, b, a] = [px[j], px[j + 1], px[j + 2], px[j + 3]];  // the canvas is transparent but for what is drawn
        if (Math.abs(r - g) < 12 && Math.abs(g - b) < 12 && r > 50 && r < 130 && a > 80) n++;
      }
      return n / (px.length / 4);
    };
    return ts.map((t, i) => [column(t), column(t + ((ts[i + 1] ?? t + 1) - t) / 8)]);
  }), times);
  assert.equal(grey.length, shown.state_space.lower.length);
  for (const plot of grey) {
    plot.forEach(([at, off], i) => {
      assert.ok(at > 0.2, `switch ${i + 1}: ${(100 * at).toFixed(0)}% grey at t_switch`);
      assert.ok(off < 0.05, `switch ${i + 1}: ${(100 * off).toFixed(0)}% grey off it`);
    });
  }
  fs.mkdirSync(SHOTS, { recursive: true });
  await page.screenshot({ path: path.join(SHOTS, 'ui-legs-maze.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('maze-15 in the 3D tube: a funnel piece a leg, each leg\'s target over its time span and a ring at each switch, where the server puts them', async () => {
  const page = await openPage();
  const sc = maze();
  sc.name = 'maze-15-guided';
  sc.params.algorithm.strategy = 'guided';
  await importScenario(page, sc, 'maze-15-guided.json');
  const run = (await synthesize(await scenario(page))).runs[0];
  assert.equal(run.status, 'success');
  const n = run.legs.length;
  assert.ok(n > 1, `${n} legs`);
  await page.click('#tab-tube');
  await page.waitForFunction(() => { const t = window.__funnelras.tube; return t && t.built && t.markers.length > 0; });
  const scene = await page.evaluate(() => {
    const t = window.__funnelras.tube;
    const read = (o) => Array.from(o.geometry.getAttribute('position').array.subarray(0, 3 * o.geometry.drawRange.count));
    return { tScale: t.tScale, span: t.span, pieces: t.funnelPieces, funnel: read(t.funnel), boxes: read(t.legBoxes),
      switches: read(t.legSwitches), boxesShown: t.legBoxes.visible, switchesShown: t.legSwitches.visible };
  });
  const Z = (t) => t * scene.tScale, tol = 1e-4 * scene.span;
  const near = (a, b, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: ${a} vs ${b}`);
  // the server's own funnel at each switch: the end of one leg, then the start of the next
  const f = run.funnel;
  const at = (t) => f.t.map((v, j) => j).filter((j) => Math.abs(f.t[j] - t) <= 1e-7 * Math.max(1, t));
  // a piece of tube a leg, spanning the leg's times, ending in the leg's own funnel at its switch
  assert.equal(scene.pieces.length, n);
  scene.pieces.forEach((p, i) => {
    const leg = run.legs[i];
    assert.equal(p.leg, i);
    const zs = [];
    for (let v = p.first; v < p.first + p.count; v++) zs.push(scene.funnel[3 * v + 2]);
    near(Math.min(...zs), Z(leg.t_begin), `leg ${i + 1}'s tube begins`);
    near(Math.max(...zs), Z(leg.t_switch), `leg ${i + 1}'s tube ends`);
    if (i === n - 1) return;
    const js = at(leg.t_switch);
    assert.equal(js.length, 2, `the server writes both funnels of switch ${i + 1}`);
    const end = { lo: f.lower[js[0]], hi: f.upper[js[0]] };
    const top = [];
    for (let v = p.first; v < p.first + p.count; v++) if (Math.abs(scene.funnel[3 * v + 2] - Z(leg.t_switch)) <= tol) top.push([scene.funnel[3 * v], scene.funnel[3 * v + 1]]);
    assert.ok(top.length > 0);
    near(Math.min(...top.map((q) => q[0])), end.lo[0], `leg ${i + 1}'s last section, x1 lower`);
    near(Math.max(...top.map((q) => q[0])), end.hi[0], `leg ${i + 1}'s last section, x1 upper`);
    near(Math.min(...top.map((q) => q[1])), end.lo[1], `leg ${i + 1}'s last section, x2 lower`);
    near(Math.max(...top.map((q) => q[1])), end.hi[1], `leg ${i + 1}'s last section, x2 upper`);
  });
  // no skin across a switch: every triangle of the tube rises in time (a wall, never a lid)
  for (let v = 0; v < scene.funnel.length; v += 9) {
    const z = [scene.funnel[v + 2], scene.funnel[v + 5], scene.funnel[v + 8]];
    assert.ok(Math.max(...z) - Math.min(...z) > 0, `triangle ${v / 9} of the tube lies flat at z = ${z[0]}`);
  }
  // each leg's target: 12 edges of the box target × [t_begin, t_switch]
  assert.ok(scene.boxesShown);
  assert.equal(scene.boxes.length, 3 * 24 * n);
  run.legs.forEach((leg, i) => {
    const v = scene.boxes.slice(3 * 24 * i, 3 * 24 * (i + 1));
    const col = (c) => v.filter((_, j) => j % 3 === c);
    near(Math.min(...col(0)), leg.target.lower[0], `leg ${i + 1}'s target x1 lower`);
    near(Math.max(...col(0)), leg.target.upper[0], `leg ${i + 1}'s target x1 upper`);
    near(Math.min(...col(1)), leg.target.lower[1], `leg ${i + 1}'s target x2 lower`);
    near(Math.max(...col(1)), leg.target.upper[1], `leg ${i + 1}'s target x2 upper`);
    near(Math.min(...col(2)), Z(leg.t_begin), `leg ${i + 1}'s target from`);
    near(Math.max(...col(2)), Z(leg.t_switch), `leg ${i + 1}'s target to`);
  });
  // a ring at the server's state at each t_switch
  assert.ok(scene.switchesShown);
  assert.equal(scene.switches.length, 3 * (n - 1));
  const tj = run.trajectory;
  for (let i = 0; i < n - 1; i++) {
    const p = stateAt(tj.t, tj.x, run.legs[i].t_switch);
    const d = Math.hypot(scene.switches[3 * i] - p[0], scene.switches[3 * i + 1] - p[1]);
    assert.ok(d < 1e-3 * scene.span, `switch ${i + 1}'s ring is ${d} off`);
    near(scene.switches[3 * i + 2], Z(run.legs[i].t_switch), `switch ${i + 1}'s ring height`);
  }
  // hovering a ring says what the arena's says
  const k = Math.floor((n - 1) / 2);
  const where = await page.evaluate((i) => {
    const t = window.__funnelras.tube, r = t.renderer.domElement.getBoundingClientRect();
    const a = t.legSwitches.geometry.getAttribute('position').array;
    const q = t.scratch.set(a[3 * i], a[3 * i + 1], a[3 * i + 2]).project(t.camera);
    return { x: r.left + (q.x + 1) / 2 * r.width, y: r.top + (1 - q.y) / 2 * r.height };
  }, k);
  await page.mouse.move(where.x + 2, where.y + 1);
  const tip = page.getByTestId('tube-tip');
  await tip.waitFor({ state: 'visible' });
  assert.equal(await tip.textContent(), `leg ${k + 1} of ${n}: switches at t = ${run.legs[k].t_switch.toFixed(2)} s`);
  assert.equal(await page.locator(`#arena [data-testid="leg-switch-${k}"] title`).textContent(), await tip.textContent());
  // drawn again with the same result, no buffer grows and no object is added
  const again = await page.evaluate(() => {
    const t = window.__funnelras.tube, before = { grown: t.grown, objects: t.group.children.length };
    t.update(window.__funnelras.getScenario(), window.__funnelras.getResult(), 0, t.tScale > 0 ? t.span / t.tScale : 1);
    return { before, after: { grown: t.grown, objects: t.group.children.length } };
  });
  assert.deepEqual(again.after, again.before);
  // the picture: the views maximised, the ring's tip shown again
  const small = await page.locator('#tube').boundingBox();
  await page.click('#btn-maximise');
  await page.waitForFunction((h) => document.getElementById('tube').getBoundingClientRect().height > 1.5 * h, small.height);
  await page.evaluate(() => window.__funnelras.tube.preset('iso'));
  fs.mkdirSync(SHOTS, { recursive: true });
  await page.screenshot({ path: path.join(SHOTS, 'ui-tube-legs.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('a target sealed in by walls: the guide finds no path, and the studio says so with the reason', async () => {
  const page = await openPage();
  const sc = maze();
  sc.name = 'maze-15-sealed';
  sc.params.algorithm.strategy = 'guided';
  sc.obstacles.push({ id: 'seal-1', shape: 'box', lower: [8.3, 8.3], upper: [8.45, 10] },
    { id: 'seal-2', shape: 'box', lower: [8.3, 8.3], upper: [10, 8.45] });
  await importScenario(page, sc, 'maze-15-sealed.json');
  const run = (await synthesize(await scenario(page))).runs[0];
  assert.equal(run.status, 'no_path');
  assert.ok(run.reason);
  assert.equal(await page.locator('#runs .st-no_path').textContent(), 'no path');
  assert.equal(await page.getByTestId('reason-0').textContent(), run.reason);
  assert.equal(await page.locator('#run-picker option').first().textContent(), 'T1 (no path)');
  assert.equal(await page.getByTestId('fail-ring-0').locator('title').textContent(), `T1 ${run.reason}`);
  assert.equal(await page.locator('#arena .a-leg-target').count(), 0);
  assert.equal(await page.getByTestId('legs-0').count(), 0);
  await page.screenshot({ path: path.join(OUT, 'ui-legs-no-path.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});
