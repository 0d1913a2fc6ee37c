// The robustness panel against the real server: what it shows is the server's study, fetched
// apart from the page; the Wilson interval is recomputed here from the counts; the replay drawn
// is the run of the worst seed. Run: FUNNELRAS_BIN=build/server/funnelras node --test tests/browser/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { OUT, base, centerOf, consoleErrors, drag, openPage, pickExample, useServerAndBrowser } from './harness.mjs';

useServerAndBrowser();

// A job of the server's, posted and finished from here (not through the page).
async function job(body) {
  const res = await fetch(`${base}/api/v1/robustness`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const text = await res.text();
  assert.equal(res.status, 202, text);
  const { url } = JSON.parse(text);
  for (;;) {
    const s = await (await fetch(base + url)).json();
    if (s.state === 'done') return (await fetch(base + s.result_url)).json();
    assert.ok(s.state === 'queued' || s.state === 'running', JSON.stringify(s));
    await new Promise((r) => setTimeout(r, 100));
  }
}

// The Wilson score interval at 95%, written out apart from the engine's.
function wilson(s, n) {
  const z = 1.959963984540054, p = s / n, d = 1 + z * z / n;
  const centre = (p + z * z / (2 * n)) / d, half = z / d * Math.sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return [Math.max(0, centre - half), Math.min(1, centre + half)];
}
const pct = (v) => `${(100 * v).toFixed(1)}%`;

test('the robustness panel shows the server\'s study per start, its Wilson interval and histogram, replays the worst run in the arena, names a bad field and fades after an edit', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('#robust-panel summary');
  await page.selectOption('#rb-runs', '50');
  await page.fill('#rb-disturbance', '0.2');
  await page.fill('#rb-gain', '0.3');
  await page.fill('#rb-seed', '11');
  await page.click('#btn-robust');
  await page.waitForFunction(() => /runs succeeded/.test(document.getElementById('rb-status').textContent), null, { timeout: 60000 });
  const sc = await page.evaluate(() => window.__funnelras.getScenario());
  const perturbations = { disturbance: 0.2, noise: 0, gain_error: 0.3, start_error: 0 };
  const doc = await job({ scenario: sc, runs: 50, seed: '11', perturbations });
  const rows = await page.$$eval('#rb-table tbody tr', (trs) => trs.map((tr) => Array.from(tr.cells, (c) => c.textContent)));
  assert.equal(rows.length, doc.starts.length);
  doc.starts.forEach((entry, i) => {
    const s = entry.summary;
    assert.ok(s, `start ${i} has a controller`);
    assert.equal(rows[i][1], `${s.success} / ${s.attempted}`);
    const [lo, hi] = wilson(s.success, s.attempted);
    assert.equal(rows[i][2], `${pct(s.success / s.attempted)} [${pct(lo)}, ${pct(hi)}]`);
  });
  // the histogram drawn is start T1's clearance counts, every attempted run in one bin
  const counts = (await page.getByTestId('rb-hist').getAttribute('data-counts')).split(',').map(Number);
  assert.deepEqual(counts, doc.starts[0].summary.clearance.histogram.counts);
  assert.equal(counts.reduce((a, b) => a + b, 0), doc.starts[0].summary.attempted);
  // T2's row chosen, reach times: its histogram follows
  await page.click('#rb-table tbody tr[data-start="1"]');
  await page.selectOption('#rb-quantity', 'reach_time');
  const reach = (await page.getByTestId('rb-hist').getAttribute('data-counts')).split(',').map(Number);
  assert.deepEqual(reach, doc.starts[1].summary.reach_time.histogram.counts);

  // the worst run of T2, replayed: the path drawn has the replay's samples (fetched apart)
  const worst = doc.starts[1].summary.worst;
  await page.click('[data-testid="rb-replay-1"]');
  await page.getByTestId('replay-path').waitFor({ timeout: 30000 });
  const replay = await job({ scenario: sc, perturbations, replay: { start: 1, seed: worst.seed } });
  assert.equal(Number(await page.getByTestId('replay-path').getAttribute('data-samples')), replay.trajectory.length);
  assert.match(await page.getByTestId('rb-status').textContent(), new RegExp(`seed ${worst.seed}\\): ${replay.replay.status}`));
  await page.screenshot({ path: path.join(OUT, 'ui-robustness.png') });

  // a refused value is named, and its input marked
  await page.fill('#rb-gain', '1.5');
  await page.click('#btn-robust');
  await page.waitForFunction(() => document.getElementById('rb-status').classList.contains('error'));
  assert.match(await page.getByTestId('rb-status').textContent(), /\/perturbations\/gain_error: needs E < 1/);
  assert.equal(await page.getAttribute('#rb-gain', 'aria-invalid'), 'true');
  assert.equal(await page.getAttribute('#rb-disturbance', 'aria-invalid'), 'false');

  // an edit fades the study and the replay, and says so
  const ob = await centerOf(page, 'obstacle-0');
  await drag(page, ob, { x: ob.x + 30, y: ob.y + 20 });
  await page.waitForFunction(() => document.getElementById('robust-panel').classList.contains('stale'));
  assert.ok(await page.isVisible('#rb-stale'));
  assert.match(await page.getByTestId('replay-path').getAttribute('class'), /stale/);
  await page.close();
  assert.ok(consoleErrors.every((e) => /status of 422/.test(e)), consoleErrors.join('\n'));
});
