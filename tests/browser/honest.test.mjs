// Honest state (issue 15): a pending result faded under "synthesizing…", never another
// scenario's runs, a status line that never widens the page, damaged share links refused with a
// warning, failed starts marked in the arena, and stale requests aborted. The server runs with a
// short budget so that a scenario with no controller (the target walled in) is a slow request
// of a known length.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { OUT, abortedRequests, base, boxOf, centerOf, consoleErrors, drag, importFile, openPage, openParamGroup, pickExample, root, scenario, settled, useServerAndBrowser } from './harness.mjs';

const BUDGET_MS = 2500;
useServerAndBrowser(['--budget-ms', String(BUDGET_MS)]);

const paperFig = () => JSON.parse(fs.readFileSync(path.join(root, 'examples', 'paper-fig.json'), 'utf8'));
// paper-fig with the target walled in: no controller exists, every request runs to the budget
// and answers with runs that failed (stopped) and a deadline warning.
// `starts`: how many of paper-fig's starts to keep. The request's budget is shared among them,
// so with one start its single run's line comes at the budget's end (a known slow request).
function cagedFile(starts = 3) {
  const sc = paperFig();
  sc.name = 'caged';
  sc.starts = sc.starts.slice(0, starts);
  sc.params.algorithm = { ...sc.params.algorithm, horizon: 120, max_iterations: 200, restarts: 50 };
  sc.obstacles.push({ id: 'c1', shape: 'box', lower: [3.7, 0.2], upper: [4.8, 0.3] }, { id: 'c2', shape: 'box', lower: [3.7, 1.2], upper: [4.8, 1.3] },
    { id: 'c3', shape: 'box', lower: [3.7, 0.2], upper: [3.8, 1.3] }, { id: 'c4', shape: 'box', lower: [4.7, 0.2], upper: [4.8, 1.3] });
  const file = path.join(OUT, `caged-${starts}.json`);
  fs.writeFileSync(file, JSON.stringify(sc));
  return file;
}
const probe = (page, key) => page.evaluate((k) => window.__funnelras[k], key);
const statusText = (page) => page.locator('#status').textContent();
// The page's state in one step, once the fades' transitions are over: the probe's pending and
// drawn version, the status line, the body's classes and the opacity (through every ancestor)
// of the first element each selector names.
async function pageState(page, selectors) {
  for (const sel of selectors) await page.locator(sel).first().waitFor({ state: 'attached' });
  return page.evaluate(async (list) => {
    // transitions only: the spinner's animation never ends
    const fades = document.getAnimations().filter((a) => a instanceof CSSTransition);
    await Promise.all(fades.map((a) => a.finished.catch(() => {})));
    const opacity = (e) => {
      let o = 1;
      for (let n = e; n && n.nodeType === 1; n = n.parentElement || n.parentNode) o *= Number(getComputedStyle(n).opacity);
      return o;
    };
    return { pending: window.__funnelras.pending, drawnVersion: window.__funnelras.drawnVersion,
      status: document.querySelector('#status').textContent, classes: [...document.body.classList],
      opacity: list.map((sel) => opacity(document.querySelector(sel))) };
  }, selectors);
}
const opacityOf = async (page, sel) => (await pageState(page, [sel])).opacity[0];
const b64url = (s) => Buffer.from(s, 'utf8').toString('base64').replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
// Holds back the page's synthesis answers (fetched from the server, not yet given to the page)
// until the returned function is called; it gives them and waits until each is given.
async function holdAnswers(page) {
  let release;
  const held = new Promise((resolve) => { release = resolve; });
  const synthesis = (url) => url.href.split('?')[0] === base + '/api/v1/synthesize';
  const answers = [];
  const hold = (route) => {
    const answer = (async () => { const response = await route.fetch(); await held; await route.fulfill({ response }); })();
    answers.push(answer);
    return answer;
  };
  await page.route(synthesis, hold);
  return async () => {
    release();
    await Promise.all(answers);
    await page.unroute(synthesis, hold);
  };
}

test('a pending result is faded under "synthesizing…" and restored when the answer is drawn', async () => {
  const page = await openPage();
  await importFile(page, cagedFile(1), 'caged');
  // T1's ring, not its path: the budget may stop T1 just as an iteration begins its simulation,
  // and a path of one sample is not drawn (the CI run that found it was under load)
  const runLayer = '[data-testid="fail-ring-0"]';
  assert.ok(await opacityOf(page, runLayer) > 0.99);
  // a slow edit: nudge an obstacle's radius from the selection panel
  await page.click('[data-testid="obstacle-2"]');
  const v = await probe(page, 'version');
  // The answer is held back in the page until the pending state has been read: on a loaded
  // machine each call to the page takes a while, and a server's budget is no clock to race.
  const release = await holdAnswers(page);
  await page.fill('input[aria-label="radius"]', '0.3');
  await page.press('input[aria-label="radius"]', 'Enter');
  await page.waitForFunction(() => window.__funnelras.pending);
  // the funnels view's first child: its plots, or the hint that says T1 has no trajectory (the
  // budget may stop T1 before its first simulation, as a CI run under load found)
  const seen = await pageState(page, [runLayer, '#runs table', '#view-funnels > *']);
  await release();
  assert.equal(seen.pending, true, 'the answer came before the pending state was read');
  assert.equal(seen.drawnVersion, v);
  assert.equal(seen.status, 'synthesizing…');
  assert.ok(seen.classes.includes('result-pending'));
  const [ring, table, plot] = seen.opacity;
  assert.ok(ring < 0.5, `the ring's opacity while pending ${ring}`);
  assert.ok(table < 0.5, `the runs table's opacity while pending ${table}`);
  assert.ok(plot < 0.5, `the funnels view's opacity while pending ${plot}`);
  await page.screenshot({ path: path.join(OUT, 'honest-pending.png') });
  await settled(page);
  assert.equal(await probe(page, 'pending'), false);
  await page.waitForFunction(() => !document.body.classList.contains('result-stale') && !document.body.classList.contains('result-pending'));
  assert.ok(await opacityOf(page, runLayer) > 0.99);
  assert.match(await statusText(page), /last synthesis took [0-9.]+ ms, 0\/1 runs succeeded/);
  assert.equal(await page.locator('#runs .st-failed').count(), 1);
  assert.match(await page.getByTestId('fail-ring-0').locator('title').textContent(), /^T1 failed: stopped before a controller was found/);
  // a quick answer does not flash it (asserted when paper-fig answered well within 150 ms)
  await pickExample(page, 'paper-fig');
  await page.evaluate(() => {
    window.__flashed = false;
    new MutationObserver(() => { if (document.body.classList.contains('result-pending')) window.__flashed = true; })
      .observe(document.body, { attributes: true, attributeFilter: ['class'] });
  });
  const c = await centerOf(page, 'obstacle-2');
  const before = await page.evaluate(() => performance.now());
  await drag(page, c, { x: c.x + 6, y: c.y }, 1);
  await settled(page);
  // Quick means both: the request sent at the drag's move was superseded by the release's within
  // 150 ms (a CI run under load once took longer between the two, and the first request's
  // timer faded the result), and the release's request was answered within it.
  const rtt = await probe(page, 'lastRoundTripMs');
  const dragMs = (await probe(page, 'lastSentAt')) - before;
  if (rtt < 120 && dragMs < 120) {
    assert.equal(await page.evaluate(() => window.__flashed), false, `flashed for a ${rtt} ms answer, the drag ${dragMs} ms`);
  }
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test("a loaded scenario that the server rejects shows its errors, not the previous scenario's runs", async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  assert.equal(await page.locator('[data-testid^="traj-"]').count(), 3);
  await pickExample(page, 'task1-paper-mu');
  assert.equal((await scenario(page)).name, 'task1-paper-mu');
  assert.equal(await page.evaluate(() => window.__funnelras.getResult()), null);
  assert.equal(await page.locator('[data-testid^="traj-"], [data-testid^="marker-"], [data-testid^="fail-ring-"]').count(), 0);
  assert.match(await page.locator('#runs').textContent(), /no result: the server rejected the scenario/);
  assert.equal(await page.locator('#runs table').count(), 0);
  assert.equal(await page.locator('#view-funnels canvas').count(), 0);
  assert.match(await page.locator('#view-funnels').textContent(), /no result/);
  assert.match(await statusText(page), /the server rejected the scenario \(422\).*\/params\/adaptation\/mu/);
  assert.match(await page.locator('[data-error-for="/params/adaptation/mu"]').textContent(), /μ = 10 cannot work here/);
  await page.click('#tab-tube');
  await page.waitForSelector('#tube canvas');
  await page.screenshot({ path: path.join(OUT, 'honest-rejected-load.png') });
  await page.click('#tab-funnels');
  // while a loaded scenario's first answer is out, nothing of the previous one is drawn either
  await pickExample(page, 'paper-fig');
  await page.setInputFiles('#import-file', cagedFile());
  await page.waitForFunction(() => window.__funnelras.getScenario().name === 'caged' && window.__funnelras.inFlight);
  assert.equal(await page.locator('[data-testid^="traj-"], [data-testid^="fail-ring-"]').count(), 0);
  assert.match(await page.locator('#runs').textContent(), /no result yet/);
  await settled(page);
  assert.equal(await page.locator('[data-testid^="fail-ring-"]').count(), 3);
  // an undo back across the load is a load too
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await page.waitForFunction(() => window.__funnelras.getScenario().name === 'paper-fig');
  assert.equal(await page.locator('[data-testid^="fail-ring-"]').count(), 0);
  await settled(page);
  assert.equal(await page.locator('[data-testid^="traj-"]').count(), 3);
  await page.close();
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});

test('a long status line wraps in its column: the page is never wider than the viewport, nor the arena smaller', async () => {
  const page = await openPage();
  // the status bar has room for two lines whatever it says: a status that wraps must not shrink
  // the arena under the user's pointer (it did by 11.6 px, and a fitted view rescaled)
  const arenaBox = async () => JSON.stringify(await page.locator('#arena').boundingBox());
  const fits = async (what) => {
    const m = await page.evaluate(() => ({ sw: document.documentElement.scrollWidth, w: innerWidth,
      side: document.querySelector('.side').getBoundingClientRect().right, status: document.getElementById('status').getBoundingClientRect().right }));
    assert.ok(m.sw <= m.w, `${what}: scrollWidth ${m.sw} > innerWidth ${m.w}`);
    assert.ok(m.side <= m.w + 0.5 && m.status <= m.w + 0.5, `${what}: side panel ends at ${m.side}, status at ${m.status}, viewport ${m.w}`);
  };
  for (const [w, h] of [[1440, 900], [1280, 800]]) {
    await page.setViewportSize({ width: w, height: h });
    await page.locator('#arena').focus();  // a focused field keeps its text through a load
    await pickExample(page, 'paper-fig');
    const short = await statusText(page), before = await arenaBox();
    await openParamGroup(page, 'adaptation');
    await page.fill('#p-adaptation-mu', '10');
    await page.press('#p-adaptation-mu', 'Enter');
    await settled(page);
    const text = await statusText(page);
    assert.ok(text.length > 150, text);
    assert.equal(await page.locator('#status').getAttribute('title'), text);
    await fits(`μ = 10 at ${w}x${h}`);
    assert.equal(await arenaBox(), before, `the arena's box with the status "${short}", then with the long one`);
    await page.screenshot({ path: path.join(OUT, `honest-long-status-${w}.png`) });
  }
  // a deadline's warnings are long too
  await importFile(page, cagedFile(), 'caged');
  assert.match(await statusText(page), /stopped by the deadline/);
  await fits('a deadline at 1280x800');
  await page.close();
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});

test('a damaged share link warns and keeps the saved design; it never overwrites it', async () => {
  const page = await openPage();
  await pickExample(page, 'task2');
  const saved = await scenario(page);
  const stored = () => page.evaluate(() => localStorage.getItem('funnelras.scenario.v1'));
  const storedBefore = await stored();
  const good = b64url(JSON.stringify(paperFig()));
  const links = {
    garbage: 'garbage',
    'cut short': good.slice(0, Math.floor(good.length / 2)),
    'cut by one character': good.slice(0, good.length - 1),
    'not a scenario': b64url('{"hello": 1}'),
    'not base64url': 'abc%20def',
  };
  // a new page load, not a change of the fragment (tested below)
  const load = async (url) => { await page.goto('about:blank'); await page.goto(url); };
  for (const [what, code] of Object.entries(links)) {
    await load(base + '/#s=' + code);
    await settled(page);
    const warning = page.locator('#link-warning');
    assert.equal(await warning.isVisible(), true, what);
    assert.match(await warning.textContent(), /this share link is damaged: .+; your saved design was kept/, what);
    assert.deepEqual(await scenario(page), saved, what);
    assert.equal(await stored(), storedBefore, what);
  }
  await page.screenshot({ path: path.join(OUT, 'honest-damaged-link.png') });
  await page.click('#link-warning button');
  assert.equal(await page.locator('#link-warning').isVisible(), false);
  // pasted into the open page: the design on screen stays
  const v = await probe(page, 'version');
  await page.evaluate(() => { location.hash = '#s=garbage'; });
  await page.waitForSelector('#link-warning', { state: 'visible' });
  assert.match(await page.locator('#link-warning').textContent(), /damaged: .+; your design was kept/);
  assert.equal(await probe(page, 'version'), v);
  assert.deepEqual(await scenario(page), saved);
  // a good link still opens its design, without a warning
  await load(base + '/#s=' + good);
  await settled(page);
  assert.equal((await scenario(page)).name, 'paper-fig');
  assert.equal(await page.locator('#link-warning').isVisible(), false);
  // nothing saved: the default example, and the warning says so
  await page.evaluate(() => localStorage.clear());
  await load(base + '/#s=garbage');
  await settled(page);
  assert.equal((await scenario(page)).name, 'paper-fig');
  assert.match(await page.locator('#link-warning').textContent(), /damaged: .+; no design was saved here, so the paper-fig example was opened/);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('a failed start is marked in the arena: a red ring, its partial path dashed red, the reason on hover', async () => {
  const page = await openPage();
  const sc = paperFig();
  sc.name = 'failing-starts';
  sc.starts[1] = [1.6, 1.0, 0.0];                 // inside wall-1: rejected, no path
  sc.params.algorithm.max_iterations = 1;        // T1 cannot get round both walls: failed, a partial path
  sc.params.algorithm.restarts = 0;
  const file = path.join(OUT, 'failing-starts.json');
  fs.writeFileSync(file, JSON.stringify(sc));
  await importFile(page, file, 'failing-starts');
  const runs = await page.evaluate(() => window.__funnelras.getResult().runs.map((r) => ({ status: r.status, reason: r.reason, n: r.trajectory ? r.trajectory.t.length : 0 })));
  assert.equal(runs[0].status, 'failed'); assert.ok(runs[0].n > 1);
  assert.equal(runs[1].status, 'rejected'); assert.equal(runs[1].n, 0);
  assert.equal(runs[2].status, 'success');
  for (const k of [0, 1]) {
    const ring = page.getByTestId(`fail-ring-${k}`);
    assert.equal(await ring.count(), 1, `ring ${k}`);
    assert.equal(await ring.evaluate((e) => getComputedStyle(e).stroke), 'rgb(198, 40, 40)');
    const [rc, sc2] = [await centerOf(page, `fail-ring-${k}`), await centerOf(page, `start-${k}`)];
    assert.ok(Math.hypot(rc.x - sc2.x, rc.y - sc2.y) < 1, `ring ${k} is round its start`);
    assert.equal(await ring.locator('title').textContent(), `T${k + 1} ${runs[k].status}: ${runs[k].reason}`);
    assert.equal(await page.getByTestId(`start-${k}`).locator('title').textContent(), `T${k + 1} ${runs[k].status}: ${runs[k].reason}`);
  }
  assert.equal(await page.getByTestId('fail-ring-2').count(), 0);
  assert.equal(await page.getByTestId('start-2').locator('title').textContent(), 'start T3');
  const t0 = page.getByTestId('traj-0');
  assert.equal(await t0.getAttribute('stroke'), '#c62828');
  assert.notEqual(await t0.evaluate((e) => getComputedStyle(e).strokeDasharray), 'none');
  assert.equal(await page.getByTestId('traj-1').count(), 0);
  assert.equal(await page.getByTestId('traj-2').evaluate((e) => getComputedStyle(e).strokeDasharray), 'none');
  // hovering the ring finds it (the start on top of it still takes the drag)
  const r = await boxOf(page, 'fail-ring-1');
  const hit = await page.evaluate(([x, y]) => document.elementFromPoint(x, y).getAttribute('data-testid'), [r.x + 1.5, r.y + r.height / 2]);
  assert.equal(hit, 'fail-ring-1');
  await page.screenshot({ path: path.join(OUT, 'honest-failed-starts.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('a field being typed in keeps its text and its focus when an answer arrives, and nothing is entered for the user', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('[data-testid="obstacle-2"]');
  const radius = 'input[aria-label="radius"]', id = 'input[aria-label="obstacle id"]';
  const v0 = await probe(page, 'version');
  // An edit whose answer is held back until the next field is typed in (not entered). Once with
  // an answer that leaves the panel as it was, once with one that draws an error in it (a
  // negative radius, refused by the server at its pointer).
  const typedThrough = async (field, text, edit, value) => {
    const release = await holdAnswers(page);
    await page.fill(radius, edit);
    await page.press(radius, 'Enter');
    await page.waitForFunction(() => window.__funnelras.inFlight);
    const version = await probe(page, 'version');
    await page.fill(field, text);
    await release();
    await page.waitForFunction((v) => !window.__funnelras.inFlight && window.__funnelras.drawnVersion >= v, version);
    const seen = await page.$eval(field, (e) => ({ value: e.value, focused: document.activeElement === e,
      error: (document.querySelector('#selection .field-error') || {}).textContent || '' }));
    assert.equal(seen.value, text, 'the text typed before the answer came');
    assert.ok(seen.focused, 'the field typed in has the focus');
    assert.equal(await probe(page, 'version'), version, 'the answer entered the typed text');
    assert.equal((await scenario(page)).obstacles[2].radius, value);
    return seen;
  };
  const first = await typedThrough(radius, '0.32', '0.3', 0.3);
  assert.equal(first.error, '');
  await page.press(radius, 'Enter');
  await settled(page);
  assert.equal((await scenario(page)).obstacles[2].radius, 0.32);
  const second = await typedThrough(id, 'round-1', '-1', -1);
  assert.match(second.error, /\/obstacles\/2\/radius/);
  await page.press(id, 'Enter');
  await page.waitForFunction(() => window.__funnelras.getScenario().obstacles[2].id === 'round-1');
  assert.ok(await probe(page, 'version') > v0 + 2);
  // the page keeps the design for the next test's page: a valid one
  await page.fill(radius, '0.3');
  await page.press(radius, 'Enter');
  await settled(page);
  assert.equal(await page.locator('#selection .field-error').count(), 0);
  await page.close();
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});

test('Tab from a field typed in commits it and moves the focus to the next field, which takes the typing on', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('[data-testid="obstacle-0"]');
  const before = (await scenario(page)).obstacles[0];
  const v0 = await probe(page, 'version');
  await page.fill('input[aria-label="lower x1"]', String(before.lower[0] - 0.1));
  await page.keyboard.press('Tab');
  await page.waitForFunction((v) => window.__funnelras.version > v, v0);
  assert.equal(await page.evaluate(() => document.activeElement.getAttribute('aria-label')), 'lower x2', 'the focus after Tab');
  await page.keyboard.press('Control+a');
  await page.keyboard.type(String(before.lower[1] + 0.1));
  await page.keyboard.press('Shift+Tab');
  await page.waitForFunction((v) => window.__funnelras.version > v + 1, v0);
  assert.equal(await page.evaluate(() => document.activeElement.getAttribute('aria-label')), 'lower x1', 'the focus after Shift+Tab');
  const after = (await scenario(page)).obstacles[0];
  assert.deepEqual(after.lower, [before.lower[0] - 0.1, before.lower[1] + 0.1]);
  // put back for the next test's page, which opens the saved design
  await page.keyboard.press('Escape');
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.deepEqual((await scenario(page)).obstacles[0].lower, before.lower);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('an edit that supersedes a slow request aborts it; the newest answer comes one budget later', async () => {
  const page = await openPage();
  await importFile(page, cagedFile(1), 'caged');
  const a0 = await probe(page, 'aborted'), net0 = abortedRequests.length, r0 = await probe(page, 'requests');
  // every synthesis request names the page's session, so the server stops the stale one's work
  // as soon as the newer request arrives (tests/session_test.cpp)
  const sessions = () => page.evaluate(async () => (await (await fetch('/api/v1/health')).json()).load.sessions);
  const named = [];
  const noteSession = (r) => { if (r.url().split('?')[0] === base + '/api/v1/synthesize') named.push(r.headers()['funnelras-session']); };
  page.on('request', noteSession);
  const entered0 = (await sessions()).entered;
  await page.click('[data-testid="obstacle-2"]');
  const setRadius = async (v) => { await page.fill('input[aria-label="radius"]', String(v)); await page.press('input[aria-label="radius"]', 'Enter'); };
  await setRadius(0.3);
  // well within the first request's quick budget, and past the 150 ms after which it is stale
  await page.waitForTimeout(300);
  const t0 = await page.evaluate(() => performance.now());
  const out = await probe(page, 'inFlight');
  await setRadius(0.32);
  // said, if it fails: what the page was doing (a CI run under load once timed out here)
  const what = async () => JSON.stringify({ inFlightAtTheEdit: out, ...await page.evaluate(() => {
    const p = window.__funnelras;
    return { aborted: p.aborted, requests: p.requests, refinements: p.refinements, version: p.version,
      drawnVersion: p.drawnVersion, radius: p.getScenario().obstacles[2].radius };
  }) });
  await page.waitForFunction((a) => window.__funnelras.aborted > a, a0, { timeout: 15000 })
    .catch(async () => assert.fail(`no request was aborted: ${await what()}`));
  assert.equal(await probe(page, 'inFlight'), true);
  await settled(page);
  const waited = await page.evaluate((t) => performance.now() - t, t0);
  // The newest answer: its quick request, cut short, then the same version with the whole
  // budget. Without the abort it would come after the stale request's budget too.
  const quick = await probe(page, 'quickBudgetMs');
  assert.ok(waited < quick + 1.6 * BUDGET_MS, `waited ${waited.toFixed(0)} ms for the newest answer (budget ${BUDGET_MS} ms)`);
  assert.equal((await scenario(page)).obstacles[2].radius, 0.32);
  assert.equal(await probe(page, 'requests') - r0, 2);
  const session = await probe(page, 'session');
  assert.match(session, /^[0-9a-f]{32}$/);
  assert.ok(named.length >= 2 && named.every((h) => h === session), JSON.stringify(named));
  assert.equal((await sessions()).entered - entered0, named.length);
  page.off('request', noteSession);
  // the stale request (radius 0.3) was aborted on the wire; the page aborted nothing else. Chromium
  // may also report the newest answer, read to its end, as ERR_ABORTED once it is streamed
  // (seen here in 6 of 7 runs of this test; curl reads the same answer as a whole, its gzip
  // complete): not counted, neither for its quick request nor for the whole budget's
  const stale = abortedRequests.slice(net0);
  assert.ok(stale.length >= 1 && stale.length <= 3, JSON.stringify(stale));
  assert.equal(await probe(page, 'aborted') - a0, 1);
  assert.equal(await probe(page, 'maxInFlight'), 1);
  assert.doesNotMatch(await statusText(page), /failed: /);
  assert.equal(await page.locator('#status').evaluate((e) => e.classList.contains('error')), false);
  // a drag during a slow request: the stale request is aborted at the first move, the request
  // sent during the drag at the release; a few requests a drag, not one a pointer move (one
  // more for each quick budget the drag lasts: an answer cut short by it during the drag is
  // followed by the drag's newest state)
  await setRadius(0.34);
  await page.waitForTimeout(300);
  const r1 = await probe(page, 'requests');
  const c = await centerOf(page, 'obstacle-0');
  const t0drag = await page.evaluate(() => performance.now());
  await drag(page, c, { x: c.x + 30, y: c.y }, 20);
  const t1 = await page.evaluate(() => performance.now());
  await settled(page);
  const afterDrag = await page.evaluate((t) => performance.now() - t, t1);
  assert.ok(afterDrag < quick + 1.6 * BUDGET_MS, `waited ${afterDrag.toFixed(0)} ms after the drag`);
  const sent = await probe(page, 'requests') - r1;
  const most = 3 + Math.floor((t1 - t0drag) / quick);
  assert.ok(sent >= 1 && sent <= most, `sent ${sent} requests for one drag of ${(t1 - t0drag).toFixed(0)} ms (at most ${most})`);
  assert.equal(await probe(page, 'maxInFlight'), 1);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('a streamed answer draws its first run while the last is still being computed', async () => {
  const page = await openPage();
  // the target up in the corner, a first start beside it (solved at once) and paper-fig's T1,
  // which the paper's rule does not solve within the budget: the first run's line comes at once,
  // the last one when the budget runs out
  const sc = paperFig();
  sc.name = 'fast-then-slow';
  sc.target = { lower: [4.0, 4.25], upper: [4.5, 4.75] };
  sc.params.algorithm.strategy = 'paper';
  // the printed window: the first start is hit before δt, and the clipped one (the default)
  // takes it two iterations and 14 times as long
  sc.params.circumvent = { ...(sc.params.circumvent || {}), early_window: 'paper' };
  sc.starts = [[4.25, 3.9, 0.0], sc.starts[0]];
  const file = path.join(OUT, 'fast-then-slow.json');
  fs.writeFileSync(file, JSON.stringify(sc));
  // One request: the page's quick budget set to the server's, so the answer is not cut short at
  // 0.8 s and asked for again while the partial state is read (a CI run under load saw that)
  await page.evaluate((ms) => { window.__funnelras.quickBudgetMs = ms; }, BUDGET_MS);
  await page.setInputFiles('#import-file', file);
  await page.waitForFunction(() => window.__funnelras.getScenario().name === 'fast-then-slow');
  await page.waitForFunction(() => {
    const p = window.__funnelras, r = p.getResult();
    return p.inFlight && r && r.partial && !r.runs[0].pending && r.runs[1].pending && document.querySelector('[data-testid="traj-0"]');
  });
  // drawn before the last run's line came: T1 in full, T2 pending (no ring: not a failure)
  assert.ok(await opacityOf(page, '[data-testid="traj-0"]') > 0.99);
  assert.equal(await page.getByTestId('fail-ring-1').count(), 0);
  assert.match(await statusText(page), /^synthesizing… 1\/2 runs in, 1 succeeded$/);
  assert.ok(await opacityOf(page, '#runs tr.pending') < 0.5);
  assert.ok(await opacityOf(page, '#runs tr.active') > 0.99);
  const version = await probe(page, 'version');
  await settled(page);
  const arrived = (await probe(page, 'runsArrived')).filter((a) => a.version === version);
  assert.deepEqual(arrived.map((a) => a.index), [0, 1]);
  const result = await page.evaluate(() => window.__funnelras.getResult());
  assert.equal(result.partial, undefined);
  assert.equal(result.runs[0].status, 'success');
  assert.equal(result.runs[1].stopped, true);
  assert.equal(await page.locator('.a-pending, #runs tr.pending').count(), 0);
  assert.match(await statusText(page), /last synthesis took [0-9.]+ ms, 1\/2 runs succeeded/);
  await page.screenshot({ path: path.join(OUT, 'honest-streamed.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('an edit is answered within its quick budget, then asked for again with the whole budget', async () => {
  const page = await openPage();
  await importFile(page, cagedFile(1), 'caged');
  await page.click('[data-testid="obstacle-2"]');
  const v0 = await probe(page, 'version'), q0 = await probe(page, 'refinements');
  const asked = [];
  const note = (r) => { if (r.url().split('?')[0] === base + '/api/v1/synthesize') asked.push(new URL(r.url()).searchParams.get('budget_ms')); };
  page.on('request', note);
  await page.fill('input[aria-label="radius"]', '0.3');
  await page.press('input[aria-label="radius"]', 'Enter');
  // the quick answer is drawn while the second request is still out
  await page.waitForFunction((v) => window.__funnelras.drawnVersion > v && window.__funnelras.inFlight, v0);
  const quick = await probe(page, 'quickBudgetMs');
  assert.match(await statusText(page), new RegExp(`^first answer within ${(quick / 1000).toFixed(1)} s: 0/1 runs succeeded, 1 stopped; synthesizing on with the server's whole budget…$`));
  assert.equal(await probe(page, 'refinements') - q0, 1);
  const drawn = await page.evaluate(() => window.__funnelras.getResult());
  assert.equal(drawn.stopped, true);
  assert.ok(drawn.warnings.some((w) => w.includes(`${quick} ms this request asked for (budget_ms)`)), JSON.stringify(drawn.warnings));
  await settled(page);
  page.off('request', note);
  assert.deepEqual(asked, [String(quick), null]);
  const final = await page.evaluate(() => window.__funnelras.getResult());
  assert.ok(final.warnings.some((w) => w.includes(`${BUDGET_MS} ms per request (--budget-ms)`)), JSON.stringify(final.warnings));
  assert.match(await statusText(page), /^last synthesis took [0-9.]+ ms, 0\/1 runs succeeded/);
  // a scenario answered in full within the quick budget is asked for once
  const q1 = await probe(page, 'refinements');
  await pickExample(page, 'paper-fig');
  assert.equal(await probe(page, 'refinements'), q1);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});
