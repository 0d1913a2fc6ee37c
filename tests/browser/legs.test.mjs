// The guided strategy's legs in the studio (issue 19): each leg's target box and switching point
// in the arena, the leg count in the runs table, and a guide that finds no path shown as
// "no path" with its reason. Checked against the server's own result, asked separately.
// Run: FUNNELRAS_BIN=build/server/funnelras node --test tests/browser/legs.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { OUT, base, consoleErrors, openPage, scenario, settled, useServerAndBrowser, root } from './harness.mjs';

useServerAndBrowser();
const SHOTS = '/work/notes/shots';
const maze = () => JSON.parse(fs.readFileSync(path.join(root, 'bench', 'maze-15.json'), 'utf8'));
const synthesize = async (sc) => {
  const res = await fetch(base + '/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(sc) });
  assert.equal(res.status, 200);
  return res.json();
};
async function importScenario(page, sc, file) {
  const f = path.join(OUT, file);
  fs.writeFileSync(f, JSON.stringify(sc));
  await page.setInputFiles('#import-file', f);
  await page.waitForFunction((n) => window.__funnelras.getScenario().name === n, sc.name);
  await settled(page, 60000);
}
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
