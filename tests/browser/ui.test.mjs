// Real-browser tests of the front-end: Debian's chromium driven by playwright-core against the
// real `funnelras serve` on an ephemeral port (harness.mjs). Run: FUNNELRAS_BIN=build/server/funnelras node --test tests/browser/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { OUT, base, centerOf, consoleErrors, drag, openPage, openParamGroup, pickExample, scenario, settled, useServerAndBrowser } from './harness.mjs';

useServerAndBrowser();
const freshPaperFig = (page) => pickExample(page, 'paper-fig');

test('the page loads paper-fig synthesized, with no console errors', async () => {
  const page = await openPage();
  await page.evaluate(() => localStorage.clear());
  await page.goto(base + '/');
  await settled(page);
  const sc = await scenario(page);
  assert.equal(sc.name, 'paper-fig');
  await page.waitForFunction(() => /last synthesis took [0-9.]+ ms, 3\/3 runs succeeded/.test(document.getElementById('status').textContent));
  for (const k of [0, 1, 2]) assert.ok((await page.getByTestId(`traj-${k}`).getAttribute('points')).split(' ').length > 10);
  assert.equal(await page.locator('#runs .st-success').count(), 3);
  const shot = path.join(OUT, 'ui-paper-fig.png');
  await page.screenshot({ path: shot });
  for (const tab of ['input', 'tube', 'iterations', 'funnels']) {
    await page.click(`#tab-${tab}`);
    await page.waitForTimeout(tab === 'tube' ? 800 : 200);
    await page.screenshot({ path: path.join(OUT, `ui-tab-${tab}.png`) });
  }
  await page.setViewportSize({ width: 1920, height: 1080 });
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(OUT, 'ui-paper-fig-1920.png') });
  await page.setViewportSize({ width: 1280, height: 800 });
  // the scrubber and the keyboard move the markers
  const m0 = await page.getByTestId('marker-0').getAttribute('cx');
  await page.locator('#arena').focus();
  for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowRight');
  assert.notEqual(await page.getByTestId('marker-0').getAttribute('cx'), m0);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('picking an example draws its trajectories', async () => {
  const page = await openPage();
  await pickExample(page, 'task2');
  assert.equal((await scenario(page)).name, 'task2');
  const pts = (await page.getByTestId('traj-0').getAttribute('points')).split(' ');
  assert.ok(pts.length > 10);
  await page.screenshot({ path: path.join(OUT, 'ui-task2.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('dragging an obstacle onto a path sends a request and redraws', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  const before = await page.getByTestId('traj-2').getAttribute('points');
  const requests = await page.evaluate(() => window.__funnelras.requests);
  // T3 runs along the top; drop the disc onto the middle of its path
  const pts = before.split(' ').map((p) => p.split(',').map(Number));
  const [mx, my] = pts[Math.floor(pts.length * 0.25)];
  const box = await page.locator('#arena').boundingBox();
  await drag(page, await centerOf(page, 'obstacle-2'), { x: box.x + mx, y: box.y + my });
  await settled(page);
  assert.ok(await page.evaluate(() => window.__funnelras.requests) > requests);
  const after = await page.getByTestId('traj-2').getAttribute('points');
  assert.notEqual(after, before);
  const sc = await scenario(page);
  assert.notDeepEqual(sc.obstacles[2].center, [3.9, 3.6]);
  await page.screenshot({ path: path.join(OUT, 'ui-drag.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('toolbar adds a box, a disc and a start; Delete removes; a fast drag does not queue requests', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  const n0 = (await scenario(page)).obstacles.length;
  const box = await page.locator('#arena').boundingBox();
  await page.click('button[data-tool=box]');
  await page.mouse.click(box.x + box.width * 0.3, box.y + box.height * 0.8);
  await settled(page);
  let sc = await scenario(page);
  assert.equal(sc.obstacles.length, n0 + 1);
  assert.equal(sc.obstacles[n0].shape, 'box');
  await page.click('button[data-tool=disc]');
  await page.mouse.click(box.x + box.width * 0.6, box.y + box.height * 0.5);
  await settled(page);
  sc = await scenario(page);
  assert.equal(sc.obstacles[n0 + 1].shape, 'ball');
  // the rim handle resizes the disc
  const rim = await centerOf(page, 'handle-rim');
  await drag(page, rim, { x: rim.x + 15, y: rim.y });
  await settled(page);
  assert.ok((await scenario(page)).obstacles[n0 + 1].radius > 0.3);
  await page.keyboard.press('Delete');
  await settled(page);
  assert.equal((await scenario(page)).obstacles.length, n0 + 1);
  await page.click('button[data-tool=start]');
  await page.mouse.click(box.x + box.width * 0.45, box.y + box.height * 0.15);
  await settled(page);
  assert.equal((await scenario(page)).starts.length, 4);
  // Shift keeps a drag on one axis
  const s3 = await centerOf(page, 'start-3');
  const before = (await scenario(page)).starts[3];
  await page.keyboard.down('Shift');
  await drag(page, s3, { x: s3.x + 40, y: s3.y + 12 });
  await page.keyboard.up('Shift');
  await settled(page);
  const after = (await scenario(page)).starts[3];
  assert.equal(after[1], before[1]);
  assert.ok(after[0] > before[0]);
  // 40 pointer moves in a row: at most one request in flight, the newest edit drawn last
  const r0 = await page.evaluate(() => window.__funnelras.requests);
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 60, y: c.y }, 40);
  await settled(page);
  const sent = (await page.evaluate(() => window.__funnelras.requests)) - r0;
  assert.ok(sent >= 1 && sent <= 41, `sent ${sent}`);
  assert.equal(await page.evaluate(() => window.__funnelras.maxInFlight), 1);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test("a bad value shows the server's error next to its field", async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await openParamGroup(page, 'adaptation');
  await page.fill('#p-adaptation-mu', '10');
  await page.press('#p-adaptation-mu', 'Enter');
  await settled(page);
  const slot = page.locator('[data-error-for="/params/adaptation/mu"]');
  await page.waitForFunction(() => document.querySelector('[data-error-for="/params/adaptation/mu"]').textContent.length > 0);
  const sc = await scenario(page);
  const res = await fetch(base + '/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(sc) });
  assert.equal(res.status, 422);
  const problem = await res.json();
  const err = problem.errors.find((e) => e.pointer === '/params/adaptation/mu');
  assert.ok(err);
  assert.equal(await slot.locator('.msg').textContent(), err.message);
  assert.ok(await page.locator('[data-param="adaptation.mu"]').evaluate((e) => e.classList.contains('has-error')));
  await page.screenshot({ path: path.join(OUT, 'ui-error.png') });
  // an obstacle's error highlights the obstacle in the arena (undo from the arena, not the field)
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.equal(await slot.textContent(), '');
  await page.click('[data-testid="obstacle-2"]');
  await page.fill('input[aria-label="radius"]', '-1');
  await page.press('input[aria-label="radius"]', 'Enter');
  await settled(page);
  await page.waitForFunction(() => document.querySelector('[data-testid="obstacle-2"]').classList.contains('hl'));
  assert.match(await page.locator('#arena-error').textContent(), /\/obstacles\/2\/radius/);
  assert.match(await page.locator('#selection .field-error').textContent(), /\/obstacles\/2\/radius/);
  await page.screenshot({ path: path.join(OUT, 'ui-error-obstacle.png') });
  // leave a valid design behind (it is kept in localStorage for the next page)
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.equal(await page.locator('#arena-error').isHidden(), true);
  await page.close();
  // the 422 responses are expected; the page itself must not log errors
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});

test('undo restores the previous arena, redo reapplies', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  const a = await scenario(page);
  const trajA = await page.getByTestId('traj-0').getAttribute('points');
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 40, y: c.y - 30 });
  await settled(page);
  const b = await scenario(page);
  assert.notDeepEqual(b.obstacles[0], a.obstacles[0]);
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.deepEqual(await scenario(page), a);
  assert.equal(await page.getByTestId('traj-0').getAttribute('points'), trajA);
  await page.keyboard.press('Control+Shift+z');
  await settled(page);
  assert.deepEqual(await scenario(page), b);
  await page.keyboard.press('Control+z');
  await page.keyboard.press('Control+y');
  await settled(page);
  assert.deepEqual(await scenario(page), b);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('a slider drag is one undo step, and the undo and redo buttons follow the history', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  const a = await scenario(page);
  assert.equal(await page.locator('#btn-redo').isDisabled(), true);
  // three input events and a change: one continuous edit
  await page.evaluate(() => {
    const r = document.querySelector('[data-param="funnel.decay"] input[type=range]');
    for (const v of [600, 650, 700]) { r.value = String(v); r.dispatchEvent(new Event('input', { bubbles: true })); }
    r.dispatchEvent(new Event('change', { bubbles: true }));
  });
  await settled(page);
  const b = await scenario(page);
  assert.notEqual(b.params.funnel.decay, a.params.funnel.decay);
  assert.equal(Number(await page.locator('#p-funnel-decay').inputValue()), b.params.funnel.decay);
  assert.ok(await page.locator('[data-param="funnel.decay"]').evaluate((e) => e.classList.contains('changed')));
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.deepEqual(await scenario(page), a);
  assert.equal(Number(await page.locator('#p-funnel-decay').inputValue()), a.params.funnel.decay);
  assert.equal(await page.locator('#btn-redo').isDisabled(), false);
  await page.click('#btn-redo');
  await settled(page);
  assert.deepEqual(await scenario(page), b);
  assert.equal(await page.locator('#btn-redo').isDisabled(), true);
  // a new edit after an undo drops what could be redone
  await page.click('#btn-undo');
  await settled(page);
  assert.equal(await page.locator('#btn-redo').isDisabled(), false);
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 30, y: c.y });
  await settled(page);
  assert.equal(await page.locator('#btn-redo').isDisabled(), true);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('the controller downloads as a C header for the selected run', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await page.selectOption('#run-picker', '1');
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#btn-controller')]);
  assert.equal(dl.suggestedFilename(), 'paper-fig-controller.h');
  const file = path.join(OUT, 'paper-fig-controller.h');
  await dl.saveAs(file);
  const header = fs.readFileSync(file, 'utf8');
  assert.match(header, /^#ifndef FUNNELRAS_CONTROLLER_H$/m);
  assert.match(header, /static inline int funnelras_control\(/);
  assert.match(header, /Scenario "paper-fig".*, run 1, start/);
  assert.match(await page.textContent('#status'), /run T2/);
  await page.close();
});

test('export and re-import give the same scenario', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  const c = await centerOf(page, 'start-1');
  await drag(page, c, { x: c.x + 20, y: c.y + 25 });
  await settled(page);
  const exported = await scenario(page);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.selectOption('#export-picker', 'scenario')]);
  const file = path.join(OUT, 'exported-scenario.json');
  await dl.saveAs(file);
  assert.deepEqual(JSON.parse(fs.readFileSync(file, 'utf8')), exported);
  // other exports work too
  const [csv] = await Promise.all([page.waitForEvent('download'), page.selectOption('#export-picker', 'csv')]);
  await csv.saveAs(path.join(OUT, 'exported-trajectories.csv'));
  assert.match(fs.readFileSync(path.join(OUT, 'exported-trajectories.csv'), 'utf8').split('\n')[2], /^run,status,t \[s\],x1,x2,x3,u1,u2,u3,x1 lower,x1 upper,x2 lower,x2 upper$/);
  await pickExample(page, 'task1');
  assert.notDeepEqual(await scenario(page), exported);
  const task1 = await scenario(page);
  await page.setInputFiles('#import-file', file);
  await settled(page);
  await page.waitForFunction(() => window.__funnelras.getScenario().name === 'paper-fig');
  await settled(page);
  assert.deepEqual(await scenario(page), exported);
  // the result export is the result drawn, with its scenario
  const [res] = await Promise.all([page.waitForEvent('download'), page.selectOption('#export-picker', 'result')]);
  await res.saveAs(path.join(OUT, 'exported-result.json'));
  assert.deepEqual(JSON.parse(fs.readFileSync(path.join(OUT, 'exported-result.json'), 'utf8')),
    { ...await page.evaluate(() => JSON.parse(JSON.stringify(window.__funnelras.getResult()))), scenario: exported });
  // an import is one undoable load
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.deepEqual(await scenario(page), task1);
  // a file that is not a scenario is refused and changes nothing
  const bad = path.join(OUT, 'not-a-scenario.json');
  fs.writeFileSync(bad, '{"hello": 1}\n');
  await page.setInputFiles('#import-file', bad);
  await page.waitForFunction(() => /^import failed: not a funnel-ras\/1 scenario/.test(document.getElementById('status').textContent));
  assert.ok(await page.locator('#status').evaluate((e) => e.classList.contains('error')));
  assert.deepEqual(await scenario(page), task1);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// paper-fig with obstacle 1 dragged by (dx, dy) pixels, then shared: { design, url }.
async function shareEdited(page, dx, dy) {
  await freshPaperFig(page);
  const c = await centerOf(page, 'obstacle-1');
  await drag(page, c, { x: c.x + dx, y: c.y + dy });
  await settled(page);
  const design = await scenario(page);
  await page.click('#btn-share');
  await page.waitForFunction(() => document.getElementById('share-note').textContent !== '');
  assert.match(page.url(), /#s=/);
  return { design, url: page.url() };
}

test('the URL reopens the same design', async () => {
  const page = await openPage();
  const { design, url } = await shareEdited(page, -30, 10);
  // a later edit changes what localStorage holds; the link must still give the shared design
  await pickExample(page, 'task3');
  await page.close();
  const again = await openPage(url);
  assert.deepEqual(await scenario(again), design);
  // the last design is kept in localStorage: a plain address reopens it
  await pickExample(again, 'task3');
  await again.close();
  const last = await openPage(base + '/');
  assert.equal((await scenario(last)).name, 'task3');
  await last.close();
  assert.deepEqual(consoleErrors, []);
});

test('a share link pasted into an open page loads its design, undoably', async () => {
  const page = await openPage();
  const { design, url } = await shareEdited(page, 25, -15);
  const hash = new URL(url).hash;
  await pickExample(page, 'task3');
  const v = await page.evaluate(() => window.__funnelras.version);
  await page.evaluate((h) => { location.hash = h; }, hash);
  await page.waitForFunction((old) => window.__funnelras.version > old, v);
  await settled(page);
  assert.deepEqual(await scenario(page), design);
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  assert.equal((await scenario(page)).name, 'task3');
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('tabs follow the arrow keys, the 3D tube loads on first show, play runs the clock', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await page.click('#tab-funnels');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.locator('#tab-input').getAttribute('aria-selected'), 'true');
  assert.equal(await page.locator('#view-input').isHidden(), false);
  assert.equal(await page.locator('#view-funnels').isHidden(), true);
  assert.equal(await page.locator('#tube canvas').count(), 0);
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.locator('#tab-tube').getAttribute('aria-selected'), 'true');
  await page.waitForSelector('#tube canvas');
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#btn-tube-png')]);
  assert.match(png.suggestedFilename(), /^paper-fig\.tube\.png$/);
  await page.focus('#tab-tube');
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowLeft');
  assert.equal(await page.locator('#tab-funnels').getAttribute('aria-selected'), 'true');
  await page.keyboard.press('ArrowLeft');
  assert.equal(await page.locator('#tab-iterations').getAttribute('aria-selected'), 'true');
  // the scrubber and the play button
  await page.evaluate(() => { const r = document.getElementById('time'); r.value = '0'; r.dispatchEvent(new Event('input', { bubbles: true })); });
  assert.equal(await page.locator('#time-label').textContent(), 't = 0.00 s');
  await page.click('#btn-play');
  assert.equal(await page.locator('#btn-play').getAttribute('aria-label'), 'Pause');
  await page.waitForFunction(() => Number(document.getElementById('time').value) > 0.5);
  await page.click('#btn-play');
  assert.equal(await page.locator('#btn-play').getAttribute('aria-label'), 'Play');
  const t = await page.locator('#time').inputValue();
  await page.waitForTimeout(200);
  assert.equal(await page.locator('#time').inputValue(), t);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// paper-fig names the paper's rule; with the target moved behind the disc some start fails
// with it. The runs panel offers the other strategies; one click reruns with one (one undo step).
test('a failed run offers the other strategies, and one click reruns with it', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await importVariant(page, 'paper-fig', 'target-behind-disc', (sc) => { sc.target = { lower: [4.0, 4.25], upper: [4.5, 4.75] }; });
  const statuses = () => page.evaluate(() => window.__funnelras.getResult().runs.map((r) => r.status));
  assert.ok((await statuses()).includes('failed'), String(await statuses()));
  assert.match(await page.locator('.try-strategy').textContent(), /failed with the paper strategy\. Try search, projection or guided\./);
  await page.getByTestId('try-strategy-search').click();
  await settled(page, 60000);
  assert.equal((await scenario(page)).params.algorithm.strategy, 'search');
  assert.deepEqual(await statuses(), ['success', 'success', 'success']);
  assert.equal(await page.locator('.try-strategy').count(), 0);
  await page.click('#btn-undo');
  assert.equal((await scenario(page)).params.algorithm.strategy, 'paper');
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// Save what is picked in the export picker; returns the download's file name and the path it
// was saved to (numbered: two exports of one name are two files).
let exports = 0;
async function exportAs(page, kind) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.selectOption('#export-picker', kind)]);
  const file = path.join(OUT, `export-${++exports}-${dl.suggestedFilename()}`);
  await dl.saveAs(file);
  return { name: dl.suggestedFilename(), file };
}

test('exports are named after the design; the arena PNG has no handles; the CSV holds the funnel bounds; the result embeds its scenario; the tab PNG follows the tab', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  assert.equal((await exportAs(page, 'scenario')).name, 'paper-fig.json');
  // the selection's handles and highlight are not in the picture: the same PNG with and without
  const plain = await exportAs(page, 'arena-png');
  assert.equal(plain.name, 'paper-fig.arena.png');
  await page.click('[data-testid="obstacle-1"]');
  assert.ok(await page.locator('[data-testid^="handle-"]').count() > 0);
  const selected = await exportAs(page, 'arena-png');
  assert.ok(fs.readFileSync(plain.file).equals(fs.readFileSync(selected.file)), 'the arena PNG changed with the selection');
  // every row of a success lies in its funnel, one row a sample of each run
  const csv = fs.readFileSync((await exportAs(page, 'csv')).file, 'utf8').trim().split('\n');
  assert.match(csv[0], /^# FunnelRAS trajectories of "paper-fig"/);
  assert.match(csv[1], /^# t in seconds/);
  const head = csv[2].split(',');
  const result = await page.evaluate(() => window.__funnelras.getResult());
  assert.equal(csv.length - 3, result.runs.reduce((n, r) => n + r.trajectory.t.length, 0));
  const rows = csv.slice(3).map((l) => l.split(','));
  let checked = 0;
  for (const row of rows) {
    if (row[1] !== 'success') continue;
    for (const c of ['x1', 'x2']) {
      const x = Number(row[head.indexOf(c)]), lo = Number(row[head.indexOf(`${c} lower`)]), hi = Number(row[head.indexOf(`${c} upper`)]);
      assert.ok(lo <= x && x <= hi, `${c} = ${x} outside [${lo}, ${hi}] in row ${row.join(',')}`);
      checked++;
    }
  }
  assert.ok(checked > 100);
  // an edit renames the exports; an undo back to the loaded design drops the suffix
  const c = await centerOf(page, 'obstacle-2');
  await drag(page, c, { x: c.x + 8, y: c.y });
  await settled(page);
  const edited = await exportAs(page, 'result');
  assert.equal(edited.name, 'paper-fig-edited.result.json');
  const doc = JSON.parse(fs.readFileSync(edited.file, 'utf8'));
  assert.deepEqual(doc.scenario, await scenario(page));
  await page.click('#btn-undo');
  await settled(page);
  assert.equal((await exportAs(page, 'scenario')).name, 'paper-fig.json');
  // the exported result imports as its design
  await pickExample(page, 'task1');
  await page.setInputFiles('#import-file', edited.file);
  await page.waitForFunction(() => window.__funnelras.getScenario().name === 'paper-fig');
  await settled(page);
  assert.deepEqual(await scenario(page), doc.scenario);
  // the tab PNG names its tab, and the Iterations log has none
  const png = page.locator('#export-picker option[value="plots-png"]');
  assert.equal(await png.textContent(), 'funnel plots PNG');
  assert.equal((await exportAs(page, 'plots-png')).name, 'paper-fig.funnels.png');
  await page.click('#tab-input');
  assert.equal(await png.textContent(), 'input plots PNG');
  assert.equal((await exportAs(page, 'plots-png')).name, 'paper-fig.input.png');
  await page.click('#tab-iterations');
  assert.ok(await png.evaluate((o) => o.disabled));
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// Shows the 3D tab and waits until the tube has drawn the result.
async function showTube(page) {
  await page.click('#tab-tube');
  await page.waitForFunction(() => { const t = window.__funnelras.tube; return t && t.built && t.markers.length > 0; });
}
// Moves the scrubber to `t` as a user's drag would.
const scrubTo = (page, t) => page.evaluate((v) => {
  const r = document.getElementById('time'); r.value = String(v); r.dispatchEvent(new Event('input', { bubbles: true }));
}, t);

test('the 3D tube has axes with ticks and labels, a floor grid, and a time plane that follows the scrubber', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await showTube(page);
  const labels = await page.evaluate(() => window.__funnelras.tube.labelTexts());
  for (const name of ['x1', 'x2', 't [s]', '0', '1', '5']) assert.ok(labels.includes(name), `no label ${name} in ${labels}`);
  // in the short pane every label is still legible: its box, projected, at least 13 pixels tall
  const smallest = await page.evaluate(() => {
    const t = window.__funnelras.tube, h = t.renderer.getSize(new t.scratch.constructor()).y;
    let least = Infinity;
    t.scene.traverseVisible((o) => {
      if (!o.isSprite) return;
      const c = o.getWorldPosition(o.position.clone()), up = c.clone().setFromMatrixColumn(t.camera.matrixWorld, 1).multiplyScalar(o.scale.y);
      const a = c.clone().project(t.camera), b = c.clone().add(up).project(t.camera);
      least = Math.min(least, Math.hypot(b.x - a.x, b.y - a.y) * h / 2);
    });
    return least;
  });
  assert.ok(smallest >= 13, `a label ${smallest.toFixed(1)} pixels tall`);
  // the t axis is numbered up to the longest run's end
  const tMax = await page.evaluate(() => Number(document.getElementById('time').max));
  const tTicks = await page.evaluate(() => window.__funnelras.tube.tLabels.filter((s) => s.visible).map((s) => Number(s.userData.text)));
  assert.ok(tTicks.length >= 3 && tTicks[0] === 0 && tTicks.at(-1) <= tMax && tTicks.at(-1) > tMax / 2, `t ticks ${tTicks} for t ≤ ${tMax}`);
  const plane = () => page.evaluate(() => {
    const t = window.__funnelras.tube;
    return { z: t.timePlane.position.z, expected: Number(document.getElementById('time').value) * t.tScale, visible: t.timePlane.visible };
  });
  for (const t of [tMax / 2, tMax, 0]) {
    await scrubTo(page, t);
    const p = await plane();
    assert.ok(p.visible);
    assert.ok(Math.abs(p.z - p.expected) < 1e-9 && (t === 0 || p.z > 0), `the time plane at z = ${p.z}, the scrubber's time at ${p.expected}`);
  }
  await scrubTo(page, tMax * 0.4);
  await page.screenshot({ path: path.join(OUT, 'ui-tube-axes.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('the views pane maximises and resizes, and the 3D renderer follows it without stretching', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await showTube(page);
  // the renderer's drawing buffer and the camera's aspect match the pane's box
  const fits = () => page.evaluate(() => {
    const t = window.__funnelras.tube, r = document.getElementById('tube').getBoundingClientRect(), c = t.renderer.domElement;
    const dpr = t.renderer.getPixelRatio();
    return { w: r.width, h: r.height, ok: Math.abs(c.width - Math.floor(r.width * dpr)) <= 1 && Math.abs(c.height - Math.floor(r.height * dpr)) <= 1 &&
      Math.abs(t.camera.aspect - r.width / r.height) < 1e-6 && Math.abs(c.getBoundingClientRect().height - r.height) <= 1 };
  });
  const waitFits = () => page.waitForFunction(() => {
    const t = window.__funnelras.tube, r = document.getElementById('tube').getBoundingClientRect();
    return Math.abs(t.camera.aspect - r.width / r.height) < 1e-6;
  });
  const small = await fits();
  assert.ok(small.ok);
  await page.click('#btn-maximise');
  assert.equal(await page.locator('#btn-maximise').getAttribute('aria-pressed'), 'true');
  await page.waitForFunction((h) => document.getElementById('tube').getBoundingClientRect().height > 1.8 * h, small.h);
  await waitFits();
  assert.ok((await fits()).ok);
  assert.equal(await page.locator('#arena').isVisible(), false);
  await page.screenshot({ path: path.join(OUT, 'ui-tube-maximised.png') });
  // M restores it
  await page.locator('#tab-tube').focus();
  await page.keyboard.press('m');
  assert.equal(await page.locator('#btn-maximise').getAttribute('aria-pressed'), 'false');
  await page.waitForFunction((h) => Math.abs(document.getElementById('tube').getBoundingClientRect().height - h) < 2, small.h);
  assert.equal(await page.locator('#arena').isVisible(), true);
  // the pane's top edge drags it taller, and ↓ on it makes it shorter
  const edge = await page.locator('#pane-edge').boundingBox();
  const from = { x: edge.x + edge.width / 2, y: edge.y + edge.height / 2 };
  await drag(page, from, { x: from.x, y: from.y - 150 });
  await page.waitForFunction((h) => document.getElementById('tube').getBoundingClientRect().height > h + 140, small.h);
  await waitFits();
  const tall = await fits();
  assert.ok(tall.ok && Math.abs(tall.h - small.h - 150) < 3, `dragged 150 px: ${small.h} -> ${tall.h}`);
  const now = () => page.evaluate(() => Number(document.getElementById('pane-edge').getAttribute('aria-valuenow')));
  const paneTall = await now();
  await page.locator('#pane-edge').focus();
  await page.keyboard.press('ArrowDown');
  await page.waitForFunction((h) => document.getElementById('tube').getBoundingClientRect().height < h - 20, tall.h);
  assert.equal(await now(), paneTall - 24);
  await waitFits();
  assert.ok((await fits()).ok);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// A PNG file's size and how much of it is drawn: the share of pixels that are not near white,
// and the box they fill as a share of the picture's width and height (decoded in the page).
async function pngInk(page, file) {
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let ink = 0, x0 = c.width, x1 = 0, y0 = c.height, y1 = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] > 230 && d[i + 1] > 230 && d[i + 2] > 230) continue;
      ink++;
      const x = (i / 4) % c.width, y = Math.floor(i / 4 / c.width);
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    return { width: c.width, height: c.height, ink: ink / (c.width * c.height), boxW: (x1 - x0) / c.width, boxH: (y1 - y0) / c.height };
  }, fs.readFileSync(file).toString('base64'));
}

test("Save PNG gives the 3D scene at the size picked, with the scene's content, and leaves the view as it was", async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await showTube(page);
  const save = async (size) => {
    await page.selectOption('#tube-png-size', size);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#btn-tube-png')]);
    assert.equal(dl.suggestedFilename(), 'paper-fig.tube.png');
    const file = path.join(OUT, `ui-tube-${size}.png`);
    await dl.saveAs(file);
    return pngInk(page, file);
  };
  const png = await save('1600x1200');
  assert.equal(png.width, 1600);
  assert.equal(png.height, 1200);
  // the scene fills the picture: not a strip of white with the tube small in its middle
  assert.ok(png.ink > 0.1 && png.boxW > 0.5 && png.boxH > 0.7, JSON.stringify(png));
  const shown = await page.evaluate(() => window.__funnelras.tube.shownSize());
  const twice = await save('2x');
  assert.equal(twice.width, Math.round(2 * shown.width));
  assert.equal(twice.height, Math.round(2 * shown.height));
  assert.ok(twice.ink > 0.05, JSON.stringify(twice));
  // the view on the page is back at its own size and aspect
  const after = await page.evaluate(() => {
    const t = window.__funnelras.tube, r = document.getElementById('tube').getBoundingClientRect();
    return { aspect: t.camera.aspect, want: r.width / r.height, canvas: t.renderer.domElement.width, px: Math.floor(r.width * t.renderer.getPixelRatio()) };
  });
  assert.ok(Math.abs(after.aspect - after.want) < 1e-6 && after.canvas === after.px, JSON.stringify(after));
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// A variant of an example, written to OUT and imported; waits until it is drawn.
async function importVariant(page, example, name, change) {
  const sc = JSON.parse(fs.readFileSync(path.join(path.dirname(new URL(import.meta.url).pathname), '..', '..', 'examples', `${example}.json`), 'utf8'));
  sc.name = name;
  change(sc);
  const file = path.join(OUT, `${name}.json`);
  fs.writeFileSync(file, JSON.stringify(sc));
  await page.setInputFiles('#import-file', file);
  await page.waitForFunction((n) => window.__funnelras.getScenario().name === n, name);
  await settled(page, 60000);
}
// The runs table's warning signs: { testid: "role|what a screen reader hears|what hover shows" }.
const runWarnings = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#runs .run-warn')]
  .map((e) => [e.dataset.testid, `${e.getAttribute('role')}|${e.getAttribute('aria-label')}|${e.dataset.why}`])));

test('the runs table flags an input peak over the limit or 100× the median input, and a clearance under 1% of the smallest obstacle', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  // paper-fig's inputs spike far above their medians (T1: 7507 against a median near 0.15); no
  // path comes within 1% of the 0.25 wide walls
  let warn = await runWarnings(page);
  assert.deepEqual(Object.keys(warn).sort(), ['warn-input-0', 'warn-input-1', 'warn-input-2']);
  assert.match(warn['warn-input-0'], /^img\|warning: input peak 7507 is \d+ times the run's median input 0\.15\d \(over 100×\): .*\|input peak 7507 is/);
  assert.match(await page.locator('#runs tr[data-run="0"]').getAttribute('aria-label'), /^run T1: success, input peak 7507 is \d+ times/);
  // the reason shows on hover, not only in a colour
  await page.locator('#runs').scrollIntoViewIfNeeded();
  await page.hover('[data-testid="warn-input-0"]');
  assert.match(await page.$eval('[data-testid="warn-input-0"]', (e) => getComputedStyle(e, '::after').content), /input peak 7507/);
  await page.screenshot({ path: path.join(OUT, 'ui-runs-warnings.png') });
  // task 1 with an input limit of 0.5 the projection strategy cannot meet: its best peak, 4.6,
  // is over it (and only 34 times its median); with a limit of 5 it is met and nothing is flagged
  await importVariant(page, 'task1', 'limit-half', (sc) => { sc.params.algorithm.strategy = 'projection'; sc.params.controller.input_limit = 0.5; });
  warn = await runWarnings(page);
  assert.deepEqual(Object.keys(warn), ['warn-input-0']);
  assert.match(warn['warn-input-0'], /warning: input peak 4\.61 is over the input limit 0\.5\|/);
  await openParamGroup(page, 'controller');
  await page.fill('#p-controller-input_limit', '5');
  await page.press('#p-controller-input_limit', 'Enter');
  await settled(page, 60000);
  assert.equal((await page.evaluate(() => window.__funnelras.getResult().runs[0].status)), 'success');
  assert.deepEqual(await runWarnings(page), {});
  // a post 0.894 wide 0.006 left of task 1's start: 0.006 is under 1% of 0.894; 0.0095 is not
  const post = (right) => (sc) => { sc.obstacles.push({ id: 'post', shape: 'box', lower: [0.1, 1], upper: [right, 3] }); };
  await importVariant(page, 'task1', 'graze', post(0.994));
  warn = await runWarnings(page);
  assert.match(warn['warn-clearance-0'], /^img\|warning: clearance 0\.006 is under 1% of the smallest obstacle's size 0\.894 \(0\.00894\)/);
  await page.hover('[data-testid="warn-clearance-0"]');
  await page.screenshot({ path: path.join(OUT, 'ui-runs-clearance.png') });
  await importVariant(page, 'task1', 'near', post(0.9905));
  assert.equal((await page.evaluate(() => window.__funnelras.getResult().runs[0].metrics.min_clearance)).toFixed(4), '0.0095');
  assert.equal((await runWarnings(page))['warn-clearance-0'], undefined);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// The view shown: { tab, run, time, camera }, and whether the damaged-link warning is up.
const viewOf = (page) => page.evaluate(() => ({ ...window.__funnelras.view(), warning: document.getElementById('link-warning').hidden ? '' : document.querySelector('#link-warning span').textContent }));
// Opens `url` and waits until the view a link asked for is shown (its time set once the result
// is drawn), or at most `timeout` ms for a link that asks for none.
async function openLinkView(url, time) {
  const page = await openPage(url);
  if (time !== undefined) await page.waitForFunction((t) => Math.abs(window.__funnelras.view().time - t) < 1e-3, time);
  return page;
}

test('Share puts the tab, the run, the time and the 3D camera in the link beside the design; opening it restores them; an older link opens as before', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await page.selectOption('#run-picker', '1');
  await showTube(page);
  await page.click('[data-view="top"]');
  const canvas = await page.locator('#tube canvas').boundingBox();
  const mid = { x: canvas.x + canvas.width / 2, y: canvas.y + canvas.height / 2 };
  await drag(page, mid, { x: mid.x + 60, y: mid.y - 40 });
  await scrubTo(page, 2.5);
  await page.click('#btn-share');
  await page.waitForFunction(() => /&tab=tube&run=T2&t=2\.(5|49[0-9]*)&cam=[-0-9.e,]+$/.test(location.hash));
  const shared = await viewOf(page);
  const design = await scenario(page);
  const url = page.url();
  assert.equal(shared.camera.length, 6); console.log("CAM", JSON.stringify(shared), url.replace(/#s=[^&]*/, ""));
  // a later change elsewhere does not change what the link opens
  await pickExample(page, 'task3');
  await page.close();
  const again = await openLinkView(url, shared.time);
  await again.waitForFunction(() => { const t = window.__funnelras.tube; return t && t.built && t.markers.length > 0; });
  assert.deepEqual(await scenario(again), design);
  const restored = await viewOf(again);
  assert.equal(restored.tab, 'tube');
  assert.equal(restored.run, 1);
  assert.equal(await again.locator('#run-picker').inputValue(), '1');
  assert.equal(await again.locator('#tab-tube').getAttribute('aria-selected'), 'true');
  assert.equal(await again.locator('#time-label').textContent(), 't = 2.50 s');
  restored.camera.forEach((v, i) => assert.ok(Math.abs(v - shared.camera[i]) < 1e-3 * (1 + Math.abs(v)), `camera ${restored.camera} vs ${shared.camera}`));
  assert.equal(restored.warning, '');
  await again.screenshot({ path: path.join(OUT, 'ui-link-view.png') });
  await again.close();
  // the same link as before this change (the design alone) opens the design in the default view
  const old = await openPage(url.replace(/&.*$/, ''));
  assert.deepEqual(await scenario(old), design);
  const plain = await viewOf(old);
  assert.deepEqual({ tab: plain.tab, run: plain.run, time: plain.time, warning: plain.warning }, { tab: 'funnels', run: 0, time: 0, warning: '' });
  await old.close();
  assert.deepEqual(consoleErrors, []);
});

test('a damaged view part of a share link is ignored with a warning naming it; the design and the rest of the view still load', async () => {
  const page = await openPage();
  const { design, url } = await shareEdited(page, -20, 10);
  const s = url.replace(/&.*$/, '');
  await page.close();
  const bad = await openLinkView(`${s}&tab=plots&run=T3&t=1.5&cam=1,2,oops`, 1.5);
  assert.deepEqual(await scenario(bad), design);
  const v = await viewOf(bad);
  assert.equal(v.run, 2);
  assert.equal(v.tab, 'funnels');
  assert.match(v.warning, /^this share link's view is damaged: tab=plots is not a tab \(funnels, input, tube, iterations\); cam=1,2,oops is not a camera/);
  assert.match(v.warning, /the design was loaded/);
  await bad.screenshot({ path: path.join(OUT, 'ui-link-view-damaged.png') });
  await bad.close();
  // a run the result does not have is named once the result is in; the first run is shown
  const none = await openPage(`${s}&run=T9&t=zz`);
  await none.waitForFunction(() => /run=T9 is not in this design's result \(3 runs\)/.test(document.querySelector('#link-warning span').textContent));
  assert.deepEqual(await scenario(none), design);
  assert.equal((await viewOf(none)).run, 0);
  await none.close();
  assert.deepEqual(consoleErrors, []);
});

// (before the ρ∞ test, which leaves a refused design saved in the browser)
test('the where-it-works map colours each cell by the server\'s outcome, names it under the pointer, adds a start on a click and fades after an edit', async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await page.selectOption('#map-grid', '10');
  await page.click('#btn-map');
  await page.getByTestId('map-layer').waitFor({ timeout: 60000 });
  const text = await page.getByTestId('map-status').textContent();
  const shown = /where it works \(10 × 10\): (\d+) succeed, (\d+) fail/.exec(text);
  assert.ok(shown, text);
  // the server's own result for that job, fetched apart from the page's drawing
  const doc = await page.evaluate(async () => (await fetch(document.getElementById('map-status').dataset.job + '/result')).json());
  assert.equal(Number(shown[1]), doc.counts.success);
  assert.equal(Number(shown[2]), doc.counts.failed);
  const n = doc.grid.n;
  // a success whose mirror image across the middle row is not one, so a flipped layer shows
  const index = doc.cells.findIndex((c, k) => c.status === 'success'
    && doc.cells[(n - 1 - Math.floor(k / n)) * n + (k % n)].status !== 'success');
  assert.ok(index >= 0, 'paper-fig has a success cell whose mirror cell is not one');
  const row = Math.floor(index / n), col = index % n;
  // the layer's pixel for that cell is green (the image's rows run down, the arena's y up)
  const pixel = await page.evaluate(async ([x, y]) => {
    const img = new Image();
    img.src = document.querySelector('[data-testid="map-layer"]').getAttribute('href');
    await img.decode();
    const c = document.createElement('canvas'); c.width = img.width; c.height = img.height;
    const ctx = c.getContext('2d'); ctx.drawImage(img, 0, 0);
    return Array.from(ctx.getImageData(x, y, 1, 1).data);
  }, [col, n - 1 - row]);
  assert.ok(pixel[1] > pixel[0] && pixel[1] > pixel[2] && pixel[3] > 0, `pixel ${pixel}`);
  // the pointer over the cell's centre names it; a click adds a start there
  const box = await page.getByTestId('map-layer').boundingBox();
  const at = { x: box.x + (col + 0.5) / n * box.width, y: box.y + (n - 1 - row + 0.5) / n * box.height };
  await page.mouse.move(at.x, at.y);
  await page.waitForFunction((k) => document.getElementById('arena-readout').textContent.includes(`cell ${k}: success with `), index);
  const before = (await scenario(page)).starts.length;
  await page.mouse.click(at.x, at.y);
  await page.waitForFunction((k) => window.__funnelras.getScenario().starts.length === k, before + 1);
  const added = (await scenario(page)).starts[before];
  for (const [k, i] of [[0, col], [1, row]]) {
    const centre = doc.grid.lower[k] + (i + 0.5) * (doc.grid.upper[k] - doc.grid.lower[k]) / n;
    assert.ok(Math.abs(added[k] - centre) < 1e-6, `start ${added} against the cell centre ${centre}`);
  }
  await page.screenshot({ path: path.join(OUT, 'ui-map-layer.png') });
  // an edit that changes what the map answers (wall-1 moved right: it stands on the floor)
  // fades it and says so
  const ob = await centerOf(page, 'obstacle-0');
  await drag(page, ob, { x: ob.x + 30, y: ob.y + 20 });
  await page.waitForFunction(() => document.querySelector('[data-testid="map-layer"]').classList.contains('stale'));
  assert.match(await page.getByTestId('map-status').textContent(), /of an earlier design/);
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test("the ρ∞ slider stops below this arena's bound and says why; a refused value offers its fix in one click", async () => {
  const page = await openPage();
  await freshPaperFig(page);
  await openParamGroup(page, 'funnel');
  // paper-fig's target bounds ρ∞ below 0.25 / 4.25 = 0.0588 (POST /api/v1/bounds): the
  // slider's right end is 0.058, not the table's 0.2
  await page.waitForFunction(() => window.__funnelras.arenaBounds !== null);
  const slider = page.locator('[data-param="funnel.rho_inf"] input[type=range]');
  await page.waitForFunction(() => document.querySelector('[data-param="funnel.rho_inf"] input[type=range]').dataset.max === '0.058');
  assert.match(await slider.getAttribute('title'), /stops it at 0\.058: it must stay below 0\.05882, because the funnel must end inside the target/);
  await slider.focus();
  await page.keyboard.press('End');
  await settled(page);
  assert.equal((await scenario(page)).params.funnel.rho_inf, 0.058);
  assert.equal(await page.locator('[data-error-for="/params/funnel/rho_inf"]').textContent(), '');
  // typed past the bound: refused, with the fix as a button; one click applies it, undoably
  await page.fill('#p-funnel-rho_inf', '0.2');
  await page.press('#p-funnel-rho_inf', 'Enter');
  const fix = page.locator('[data-error-for="/params/funnel/rho_inf"] button.fix');
  await fix.waitFor();
  assert.equal(await fix.textContent(), 'set ρ∞ = 0.058');
  assert.match(await page.locator('[data-error-for="/params/funnel/rho_inf"] .msg').textContent(), /^ρ∞ = 0\.2 cannot work here: it must be below 0\.05882/);
  await page.screenshot({ path: path.join(OUT, 'param-fix.png') });
  await fix.click();
  await settled(page);
  assert.equal((await scenario(page)).params.funnel.rho_inf, 0.058);
  assert.equal(await page.locator('[data-error-for="/params/funnel/rho_inf"]').textContent(), '');
  assert.ok(await page.locator('[data-testid^="traj-"]').count() > 0);
  await page.click('#btn-undo');
  await settled(page);
  assert.equal((await scenario(page)).params.funnel.rho_inf, 0.2);
  await page.close();
  // the refused design's answers (422) are the only errors the page logged
  assert.ok(consoleErrors.every((e) => /status of 422/.test(e)), consoleErrors.join('\n'));
  consoleErrors.length = 0;
});
