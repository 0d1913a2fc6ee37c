// The iteration inspector (the Iterations tab) and the route behind it, POST /api/v1/iterations.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { OUT, base, consoleErrors, openPage, pickExample, settled, useServerAndBrowser } from './harness.mjs';

useServerAndBrowser();

const post = (route, body) => fetch(base + route, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
const paperFig = async () => (await fetch(base + '/api/v1/examples/paper-fig')).json();

// Whether point p is within `d` of obstacle o, a box or a disc (paper-fig has no polygon).
function near(o, p, d) {
  if (o.shape === 'ball') return Math.hypot(p[0] - o.center[0], p[1] - o.center[1]) <= o.radius + d;
  assert.equal(o.shape, 'box');
  return p[0] >= o.lower[0] - d && p[0] <= o.upper[0] + d && p[1] >= o.lower[1] - d && p[1] <= o.upper[1] + d;
}

test('each iteration\'s closed loop: the log the result holds, the obstacle each one hit entered, the last one the final run', async () => {
  const sc = await paperFig();
  const synth = await (await post('/api/v1/synthesize', sc)).json();
  const obstacles = Object.fromEntries(sc.obstacles.map((o) => [o.id, o]));
  const reach = ((sc.params.robot || {}).radius || 0) + 0.05;  // the robot's disc and a little clearance
  for (let run = 0; run < sc.starts.length; run++) {
    const res = await post('/api/v1/iterations', { scenario: sc, run });
    assert.equal(res.status, 200);
    const it = await res.json();
    const final = synth.runs[run];
    assert.equal(it.format, 'funnel-ras-iterations/1');
    assert.equal(it.status, final.status);
    assert.deepEqual(it.circumvents, final.circumvents);
    // the same log, entry by entry, as the synthesis of all the starts gave
    assert.deepEqual(it.iterations.map(({ trajectory, funnel, ...entry }) => entry), final.log);
    assert.ok(it.iterations.length >= 2, `run ${run}: ${it.iterations.length} iterations`);
    for (const [k, e] of it.iterations.entries()) {
      const tj = e.trajectory;
      assert.ok(tj && tj.t.length > 10 && e.funnel.lower.length === tj.t.length, `run ${run} iteration ${k} has a trajectory and funnel`);
      assert.deepEqual(tj.x[0].slice(0, 2), final.start.slice(0, 2));
      if (!e.hit) continue;
      // the path of an iteration that hit an obstacle comes to it within its window
      const o = obstacles[e.hit.obstacle];
      const inWindow = tj.t.map((t, j) => [t, tj.x[j]]).filter(([t]) => t >= e.hit.t_enter - 0.02 && t <= e.hit.t_exit + 0.02);
      assert.ok(inWindow.some(([, x]) => near(o, x, reach)), `run ${run} iteration ${k}: no sample near ${o.id} in its window`);
    }
    // the last iteration is the run the result returned (its end point, its end time)
    const last = it.iterations.at(-1).trajectory, ft = final.trajectory;
    assert.ok(Math.abs(last.t.at(-1) - ft.t.at(-1)) < 1e-6, `ends ${last.t.at(-1)} and ${ft.t.at(-1)}`);
    last.x.at(-1).forEach((v, i) => assert.ok(Math.abs(v - ft.x.at(-1)[i]) < 1e-4, `end ${last.x.at(-1)} and ${ft.x.at(-1)}`));
    // an earlier iteration is another path (it had fewer circumvents)
    const first = it.iterations[0].trajectory;
    assert.ok(first.x.at(-1).some((v, i) => Math.abs(v - ft.x.at(-1)[i]) > 1e-3) || first.t.length !== ft.t.length);
  }
});

test('a bad iterations request is a 422 naming the field; the server stays up', async () => {
  const sc = await paperFig();
  const cases = [
    [{ scenario: sc, run: 3 }, '/run', /there is no run 3: there are 3 run\(s\)/],
    [{ scenario: sc, run: -1 }, '/run', /whole number/],
    [{ scenario: sc, run: 'T1' }, '/run', /whole number/],
    [{ scenario: sc, run: 0, iteration: 2 }, '/iteration', /unknown field/],
    [{ scenario: { ...sc, target: { lower: [4, 4], upper: 'x' } }, run: 0 }, '/scenario/target/upper', /./],
  ];
  for (const [body, pointer, message] of cases) {
    const res = await post('/api/v1/iterations', body);
    const problem = await res.json();
    assert.equal(res.status, 422, JSON.stringify(problem));
    const named = problem.errors.find((e) => e.pointer === pointer);
    assert.ok(named, `${pointer} not in ${JSON.stringify(problem.errors)}`);
    assert.match(named.message, message);
  }
  // a start outside the state space is an outcome, as in a result: rejected, no iterations, its field named
  const starts = [sc.starts[0], [99, 99, ...sc.starts[0].slice(2)]];
  const rejected = await (await post('/api/v1/iterations', { scenario: { ...sc, starts }, run: 1 })).json();
  assert.deepEqual([rejected.status, rejected.pointer, rejected.iterations], ['rejected', '/starts/1', []]);
  assert.equal((await fetch(base + '/api/v1/health')).status, 200);
});

// The inspector's parts: { label, traj, side, hit, dimmed, plots }.
const inspector = (page) => page.evaluate(() => {
  const q = (s) => document.querySelector(s);
  const side = q('[data-testid="iter-side"]');
  return {
    label: q('#iter-label').textContent,
    detail: q('#iter-detail').textContent,
    traj: q('[data-testid="iter-traj"]') ? q('[data-testid="iter-traj"]').getAttribute('points') : null,
    side: side ? `x${Number(side.dataset.dim) + 1} ${side.dataset.side}` : null,
    hit: [...document.querySelectorAll('.a-obst.iter-hit')].map((e) => e.querySelector('title').textContent.split(' ')[0]),
    dimmed: q('[data-testid="runs-layer"]').classList.contains('a-dimmed'),
    plots: [...document.querySelectorAll('#iter-plots .plot h4')].map((h) => h.textContent),
    legend: [...document.querySelectorAll('#iter-plots .u-legend .u-label')].map((e) => e.textContent),
  };
});
const shownIteration = (page, n) => page.waitForFunction((k) => {
  const l = document.getElementById('iter-label');
  return l && l.textContent.startsWith(`iteration ${k} of`) && document.querySelector('[data-testid="iter-traj"]');
}, n);

test('the Iterations tab steps through the run\'s iterations: each one\'s path and funnel over the dimmed result, its obstacle and side marked; another tab restores the view', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.selectOption('#run-picker', '1');
  await settled(page);
  const finalPath = await page.getByTestId('traj-1').getAttribute('points');
  const log = await page.evaluate(() => window.__funnelras.getResult().runs[1].log);
  assert.ok(log.length >= 3);
  await page.click('#tab-iterations');
  await shownIteration(page, 1);
  const one = await inspector(page);
  assert.match(one.label, new RegExp(`^iteration 1 of ${log.length} · run T2`));
  assert.ok(one.dimmed);
  assert.notEqual(one.traj, finalPath);
  assert.deepEqual(one.hit, [log[0].hit.obstacle]);
  assert.equal(one.side, `x${log[0].choice.dim + 1} ${log[0].choice.side}`);
  assert.match(one.detail, new RegExp(`hit obstacle "${log[0].hit.obstacle}"`));
  assert.match(one.detail, /the path passes (above|below) it in x[12]/);
  assert.doesNotMatch(one.detail, /component [0-9]/);
  assert.ok(one.plots.length >= 2 && one.plots.every((t) => /^funnel on x[12] /.test(t)), one.plots.join());
  assert.ok(one.legend.includes('final x1'), one.legend.join());
  await page.screenshot({ path: path.join(OUT, 'ui-inspector-1.png') });
  // ▶, then the keys, then the slider
  await page.click('#iter-next');
  await shownIteration(page, 2);
  const two = await inspector(page);
  assert.notEqual(two.traj, one.traj);
  assert.deepEqual(two.hit, [log[1].hit.obstacle]);
  await page.screenshot({ path: path.join(OUT, 'ui-inspector-2.png') });
  await page.keyboard.press(']');
  await shownIteration(page, 3);
  const last = await inspector(page);
  assert.deepEqual(last.hit, log[2].hit ? [log[2].hit.obstacle] : []);
  assert.equal(last.side, null);
  await page.keyboard.press('[');
  await shownIteration(page, 2);
  await page.$eval('#iter-slider', (s) => { s.value = '0'; s.dispatchEvent(new Event('input', { bubbles: true })); });
  await shownIteration(page, 1);
  assert.equal((await inspector(page)).traj, one.traj);
  // one request for the run, however many steps
  assert.equal(await page.evaluate(() => window.__funnelras.iterationRequests), 1);
  // another tab: the result as it was
  await page.click('#iter-leave');
  await page.waitForFunction(() => document.getElementById('tab-funnels').getAttribute('aria-selected') === 'true');
  const back = await inspector(page);
  assert.equal(back.traj, null);
  assert.equal(back.dimmed, false);
  assert.deepEqual(back.hit, []);
  assert.equal(await page.getByTestId('traj-1').getAttribute('points'), finalPath);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});
