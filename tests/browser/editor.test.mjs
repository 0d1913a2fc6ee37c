// The arena editor in a real browser (harness.mjs): zoom about the cursor, pan and fit; edits
// kept in the state space; the polygon tool and a polygon's vertex handles; the robot's radius;
// the pointer's coordinates; the selection kept on its object across undo and redo; the side
// panel as one scroll area of collapsible groups, and the example picker naming the design. Real
// mouse and keyboard through playwright. Run: FUNNELRAS_BIN=build/server/funnelras node --test tests/browser/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { OUT, consoleErrors, drag, openPage, pickExample, scenario, settled, useServerAndBrowser } from './harness.mjs';

useServerAndBrowser();

// The state space as drawn: its box on the page and the pixels per state unit.
async function space(page) {
  const r = await rectOf(page, '#arena rect.a-space');
  const sc = await scenario(page);
  const lo = sc.state_space.lower, hi = sc.state_space.upper;
  const s = r.width / (hi[0] - lo[0]);
  return { r, s, lo, hi, screen: ([x, y]) => ({ x: r.x + (x - lo[0]) * s, y: r.y + (hi[1] - y) * s }) };
}
// An arena element's box on the page, and its middle, read in one step (the arena redraws itself
// as answers come in, and most checks here do not wait for them).
const rectOf = (page, selector) => page.evaluate((q) => {
  const r = document.querySelector(q).getBoundingClientRect();
  return { x: r.x, y: r.y, width: r.width, height: r.height };
}, selector);
const byId = (id) => `[data-testid="${id}"]`;
async function centerOf(page, testid) { const r = await rectOf(page, byId(testid)); return { x: r.x + r.width / 2, y: r.y + r.height / 2 }; }
const readout = (page) => page.locator('#arena-readout').textContent();
const version = (page) => page.evaluate(() => window.__funnelras.version);
const note = (page) => page.locator('#arena-note');
// The id of the arena element drawn selected, or '' when none is.
const selected = (page) => page.evaluate(() => { const e = document.querySelector('#arena .a-sel'); return e ? e.getAttribute('data-testid') || e.getAttribute('data-kind') : ''; });
// A point of the arena with nothing under it to drag (empty space or the margin), near the middle.
const emptySpot = (page) => page.evaluate(() => {
  const r = document.getElementById('arena').getBoundingClientRect();
  for (let ring = 0; ring < 20; ring++) {
    for (let a = 0; a < 16; a++) {
      const x = r.x + r.width / 2 + ring * r.width / 42 * Math.cos(a * Math.PI / 8), y = r.y + r.height / 2 + ring * r.height / 42 * Math.sin(a * Math.PI / 8);
      const e = document.elementFromPoint(x, y);
      if (e && e.closest('#arena') && !e.closest('[data-kind]')) return { x, y };
    }
  }
  return null;
});
async function paperFig() { const page = await openPage(); await pickExample(page, 'paper-fig'); return page; }
// Closes the page once its newest edit is drawn (the checks before read the scenario, which an
// edit changes at once, and so wait for no synthesis); it must have logged no error.
async function done(page) { await settled(page); await page.close(); assert.deepEqual(consoleErrors, []); }
async function key(page, k) { await page.locator('#arena').focus(); await page.keyboard.press(k); }

test('the wheel zooms about the cursor, a drag on empty space pans, Fit frames the state space; edits and tools work zoomed', async () => {
  const page = await paperFig();
  const sp = await space(page);
  const box0 = await rectOf(page, byId('obstacle-1'));
  // the point under the cursor stays under it
  const at = sp.screen([2.4, 1.2]);
  await page.mouse.move(at.x, at.y);
  const before = await readout(page);
  assert.match(before, /^x1 2\.\d+ {2}x2 1\.\d+$/);
  const v0 = await version(page);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction((w) => document.querySelector('[data-testid="obstacle-1"]').getBoundingClientRect().width > 1.5 * w, box0.width);
  await page.mouse.move(at.x + 1, at.y);
  await page.mouse.move(at.x, at.y);
  const zoomed = await space(page);
  const k = zoomed.s / sp.s;
  const [wx, wy] = (await readout(page)).match(/-?\d+\.\d+/g).map(Number);
  const [bx, by] = before.match(/-?\d+\.\d+/g).map(Number);
  assert.ok(Math.abs(wx - bx) <= 2 / sp.s && Math.abs(wy - by) <= 2 / sp.s, `${before} -> ${await readout(page)}`);
  // a drag on empty space pans by the pointer's motion
  const b1 = await rectOf(page, byId('obstacle-0'));
  const empty = await emptySpot(page);
  await drag(page, empty, { x: empty.x + 60, y: empty.y + 40 });
  const b2 = await rectOf(page, byId('obstacle-0'));
  assert.ok(Math.abs(b2.x - b1.x - 60) < 1.5 && Math.abs(b2.y - b1.y - 40) < 1.5, `moved by ${b2.x - b1.x}, ${b2.y - b1.y}`);
  assert.equal(await version(page), v0, 'zoom and pan are not edits');
  // a drag of an obstacle at this zoom moves it by the pointer's motion in state units, and the
  // redraw after it keeps the view
  const o0 = (await scenario(page)).obstacles[0];
  const other = await rectOf(page, '#arena [data-kind=target]');
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 40, y: c.y });
  await settled(page);
  const o1 = (await scenario(page)).obstacles[0];
  assert.ok(Math.abs(o1.lower[0] - o0.lower[0] - 40 / zoomed.s) < 2 / zoomed.s, `moved ${o1.lower[0] - o0.lower[0]}, zoom ×${k.toFixed(2)}`);
  assert.equal(o1.lower[1], o0.lower[1]);
  assert.deepEqual(await rectOf(page, '#arena [data-kind=target]'), other);
  assert.ok(Math.abs((await space(page)).s - zoomed.s) < 1e-6, 'the view is kept across the redraw');
  // an adding tool: a click adds where the cursor is, a drag pans
  await page.click('button[data-tool=start]');
  const pt = (await space(page)).screen([2.2, 1.5]);
  await page.mouse.move(pt.x, pt.y);
  const [sx, sy] = (await readout(page)).match(/-?\d+\.\d+/g).map(Number);
  await page.mouse.click(pt.x, pt.y);
  const st = (await scenario(page)).starts[3];
  assert.ok(Math.abs(st[0] - sx) < 2 / zoomed.s && Math.abs(st[1] - sy) < 2 / zoomed.s, `${st} vs ${sx}, ${sy}`);
  await page.click('button[data-tool=box]');
  const n = (await scenario(page)).obstacles.length, v1 = await version(page);
  const t1 = await rectOf(page, byId('start-3'));
  await drag(page, pt, { x: pt.x - 30, y: pt.y + 20 });
  const t2 = await rectOf(page, byId('start-3'));
  assert.ok(Math.abs(t2.x - t1.x + 30) < 1.5 && Math.abs(t2.y - t1.y - 20) < 1.5, 'a drag with an adding tool pans');
  assert.equal((await scenario(page)).obstacles.length, n);
  assert.equal(await version(page), v1);
  await key(page, 'Escape');
  await page.screenshot({ path: path.join(OUT, 'editor-zoomed.png') });
  // Fit (the button, or F) frames the whole state space again; + and - zoom about the middle
  // Framed: the state space in the middle of the arena, as large as its 28-pixel margins let it
  // be. Not "as at the start": the page's layout may change the arena's size while the test runs
  // (a clean-clone CI run saw it).
  await page.click('#btn-fit');
  const framed = async () => {
    const a = await page.locator('#arena').boundingBox(), f = await space(page), r = f.r;
    const w = a.width - 56, h = a.height - 56;
    const centred = Math.abs(r.x + r.width / 2 - (a.x + a.width / 2)) < 0.5 && Math.abs(r.y + r.height / 2 - (a.y + a.height / 2)) < 0.5;
    const fills = r.width < w + 0.5 && r.height < h + 0.5 && (Math.abs(r.width - w) < 0.5 || Math.abs(r.height - h) < 0.5);
    return { ok: centred && fills, f, what: JSON.stringify({ arena: a, space: r }) };
  };
  const fit = await framed();
  assert.ok(fit.ok, fit.what);
  const isFitted = async () => { const f = await space(page); return Math.abs(f.s - fit.f.s) < 1e-6 && Math.abs(f.r.x - fit.f.r.x) < 0.5 && Math.abs(f.r.y - fit.f.r.y) < 0.5; };
  await key(page, '=');   // the + key, unshifted
  const plus = await space(page);
  assert.ok(Math.abs(plus.s / fit.f.s - 1.25) < 5e-3, String(plus.s / fit.f.s));
  const mid = await page.locator('#arena').boundingBox();
  const c0 = fit.f.screen([(sp.lo[0] + sp.hi[0]) / 2, (sp.lo[1] + sp.hi[1]) / 2]);
  const c1 = plus.screen([(sp.lo[0] + sp.hi[0]) / 2, (sp.lo[1] + sp.hi[1]) / 2]);
  assert.ok(Math.abs(c1.x - c0.x) < 1 && Math.abs(c1.y - c0.y) < 1, 'about the middle of the view');
  assert.ok(Math.abs(c0.x - (mid.x + mid.width / 2)) < 1);
  await key(page, '-');
  assert.ok(await isFitted());
  await key(page, '=');
  await key(page, 'f');
  assert.ok(await isFitted());
  await done(page);
});

test('drags stay in the state space: a body, a start, a corner and a rim stop at its faces', async () => {
  const page = await paperFig();
  const sp = await space(page);
  const arena = await page.locator('#arena').boundingBox();
  const margin = { bl: { x: arena.x + 3, y: arena.y + arena.height - 3 }, tl: { x: arena.x + 3, y: arena.y + 3 },
    tr: { x: arena.x + arena.width - 3, y: arena.y + 3 } };
  // the disc, dragged into the margin, stops touching the faces
  await drag(page, await centerOf(page, 'obstacle-2'), margin.tr, 12);
  let sc = await scenario(page);
  assert.deepEqual(sc.obstacles[2].center, [4.65, 4.65]);
  // its rim handle cannot grow it out of the space
  const rim = await centerOf(page, 'handle-rim');
  await drag(page, rim, { x: margin.tr.x, y: rim.y });
  assert.equal((await scenario(page)).obstacles[2].radius, 0.35);
  // a box stops at the faces (wall-1 already touches the bottom: it may stay there)
  await drag(page, await centerOf(page, 'obstacle-0'), margin.bl, 12);
  sc = await scenario(page);
  assert.deepEqual([sc.obstacles[0].lower, sc.obstacles[0].upper], [[0, 0], [0.25, 3]]);
  // the target's corner stops at the right face
  await page.locator('#arena [data-kind=target]').click();
  const ur = await centerOf(page, 'handle-ur');
  await drag(page, ur, { x: margin.tr.x, y: ur.y });
  assert.equal((await scenario(page)).target.upper[0], 5);
  // a start stays inside by 1% of the longest side
  await drag(page, await centerOf(page, 'start-2'), margin.tl, 12);
  sc = await scenario(page);
  assert.deepEqual(sc.starts[2].slice(0, 2), [0.05, 4.95]);
  // the target tool and a new box, clicked near a face, place the body inside
  await page.click('button[data-tool=target]');
  let q = sp.screen([4.98, 0.02]);
  await page.mouse.click(q.x, q.y);
  sc = await scenario(page);
  assert.deepEqual([sc.target.lower, sc.target.upper], [[4, 0], [5, 0.5]]);   // 1 wide since its corner was dragged
  await page.click('button[data-tool=box]');
  q = sp.screen([2.0, 4.98]);
  await page.mouse.click(q.x, q.y);
  await settled(page);
  sc = await scenario(page);
  assert.equal(sc.obstacles[3].upper[1], 5);
  assert.ok(Math.abs(sc.obstacles[3].lower[1] - 4.5) < 1e-9);
  assert.equal(await page.locator('#arena-error').isHidden(), true);
  await page.screenshot({ path: path.join(OUT, 'editor-clamped.png') });
  for (const o of sc.obstacles) {
    const lo = o.lower || o.center.map((c) => c - o.radius), hi = o.upper || o.center.map((c) => c + o.radius);
    assert.ok(lo[0] >= 0 && lo[1] >= 0 && hi[0] <= 5 && hi[1] <= 5, JSON.stringify(o));
  }
  await done(page);
});

test('the polygon tool places a convex polygon in one undo step; its vertex handles move, add and delete vertices, refusing a dent', async () => {
  const page = await paperFig();
  const sp = await space(page);
  const at = (x, y) => sp.screen([x, y]);
  const click = async (x, y) => { const p = at(x, y); await page.mouse.click(p.x, p.y); };
  const n0 = (await scenario(page)).obstacles.length;
  await page.check('#snap');   // vertices on the 0.1 grid
  const v0 = await version(page);
  // Escape cancels a polygon being placed
  await page.click('button[data-tool=polygon]');
  await click(3.5, 1.6); await click(4.3, 1.6);
  assert.equal(await page.locator('[data-testid^="draft-"]').count(), 2);
  await key(page, 'Escape');
  assert.equal(await page.locator('[data-testid^="draft-"]').count(), 0);
  assert.equal(await version(page), v0);
  // a vertex that would make a dent is refused with the reason, the others are placed
  await click(3.5, 1.6); await click(4.3, 1.6); await click(4.3, 2.6); await click(3.6, 2.7);
  await click(3.9, 2.1);
  await page.waitForFunction(() => /not be convex/.test(document.getElementById('arena-note').textContent));
  assert.equal(await page.locator('[data-testid^="draft-"]').count(), 4);
  assert.equal(await version(page), v0, 'placing vertices is not an edit yet');
  await page.screenshot({ path: path.join(OUT, 'editor-polygon-draft.png') });
  // clicking the first vertex closes it: one obstacle, one edit, selected, accepted by the server
  await click(3.5, 1.6);
  await settled(page);
  let sc = await scenario(page);
  assert.equal(sc.obstacles.length, n0 + 1);
  const poly = sc.obstacles[n0];
  assert.equal(poly.shape, 'polygon');
  assert.deepEqual(poly.vertices, [[3.5, 1.6], [4.3, 1.6], [4.3, 2.6], [3.6, 2.7]]);
  assert.equal(await selected(page), `obstacle-${n0}`);
  assert.equal(await page.locator('#arena-error').isHidden(), true);
  assert.equal(await note(page).isHidden(), true);
  // move a vertex: one undo step
  const v2 = await centerOf(page, 'handle-v2');
  await drag(page, v2, { x: v2.x + 0.2 * sp.s, y: v2.y });
  sc = await scenario(page);
  assert.ok(Math.abs(sc.obstacles[n0].vertices[2][0] - 4.5) < 0.02, JSON.stringify(sc.obstacles[n0].vertices));
  const moved = sc.obstacles[n0];
  // a vertex dragged into a dent stays where it was, and the page says why
  const v3 = await centerOf(page, 'handle-v3');
  await drag(page, v3, at(4.2, 2.0), 1);
  assert.deepEqual((await scenario(page)).obstacles[n0], moved);
  assert.match(await note(page).textContent(), /not be convex.*stays at its last convex position/);
  // an edge's midpoint handle, dragged out, adds a vertex there (selected)
  const m2 = await centerOf(page, 'handle-m2');
  await drag(page, m2, { x: m2.x, y: m2.y - 0.3 * sp.s });
  sc = await scenario(page);
  assert.equal(sc.obstacles[n0].vertices.length, 5);
  assert.ok(Math.abs(sc.obstacles[n0].vertices[3][1] - 2.95) < 0.06, JSON.stringify(sc.obstacles[n0].vertices));
  assert.ok(await page.getByTestId('handle-v3').evaluate((e) => e.classList.contains('on')));
  // Delete removes the selected vertex, Alt+click another, right-click a third is refused at 3
  await key(page, 'Delete');
  assert.deepEqual((await scenario(page)).obstacles[n0], moved);
  const v1 = await centerOf(page, 'handle-v1');
  await page.keyboard.down('Alt');
  await page.mouse.click(v1.x, v1.y);
  await page.keyboard.up('Alt');
  assert.deepEqual((await scenario(page)).obstacles[n0].vertices, [moved.vertices[0], moved.vertices[2], moved.vertices[3]]);
  const w = await centerOf(page, 'handle-v0');
  await page.mouse.click(w.x, w.y, { button: 'right' });
  await page.waitForFunction(() => /at least 3 vertices/.test(document.getElementById('arena-note').textContent));
  assert.equal((await scenario(page)).obstacles[n0].vertices.length, 3);
  // each change was one undo step
  for (const expect of [4, 5, 4, 4]) {
    await key(page, 'Control+z');
    assert.equal((await scenario(page)).obstacles[n0].vertices.length, expect);
  }
  assert.deepEqual((await scenario(page)).obstacles[n0].vertices, poly.vertices);
  assert.equal(await note(page).isHidden(), true, 'the next edit takes the refusal away');
  await key(page, 'Control+z');
  assert.equal((await scenario(page)).obstacles.length, n0);
  // Enter and a double click finish a polygon too
  await page.click('button[data-tool=polygon]');
  await click(3.6, 1.8); await click(4.6, 1.8); await click(4.6, 2.6);
  await key(page, 'Enter');
  assert.equal((await scenario(page)).obstacles[n0].vertices.length, 3);
  await page.click('button[data-tool=polygon]');
  await click(0.2, 3.2); await click(1.2, 3.2); await click(1.2, 3.9);
  const last = at(0.4, 3.9);
  await page.mouse.dblclick(last.x, last.y);
  await settled(page);
  assert.deepEqual((await scenario(page)).obstacles[n0 + 1].vertices, [[0.2, 3.2], [1.2, 3.2], [1.2, 3.9], [0.4, 3.9]]);
  await page.screenshot({ path: path.join(OUT, 'editor-polygon.png') });
  await done(page);
});

test("the robot's radius is drawn around each start and, on demand, along each path; the readout follows the pointer and the dragged object", async () => {
  const page = await paperFig();
  assert.equal(await page.locator('[data-testid^="robot-"]').count(), 0, 'a point robot has no disc');
  await page.click('details[data-group=robot] > summary');
  await page.fill('#p-robot-radius', '0.1');
  await page.press('#p-robot-radius', 'Enter');
  await settled(page);
  const sp = await space(page);
  assert.equal(await page.locator('[data-testid^="robot-"]').count(), 3);
  const r0 = await rectOf(page, byId('robot-0'));
  assert.ok(Math.abs(r0.width - 2 * 0.1 * sp.s) < 1, `${r0.width} vs ${0.2 * sp.s}`);
  const s0 = await centerOf(page, 'start-0');
  assert.ok(Math.abs(r0.x + r0.width / 2 - s0.x) < 0.5 && Math.abs(r0.y + r0.height / 2 - s0.y) < 0.5);
  assert.equal(await page.locator('[data-testid^="sweep-"]').count(), 0);
  await page.check('#sweep');
  assert.equal(await page.locator('[data-testid^="sweep-"]').count(), 3);
  assert.ok(Math.abs(Number(await page.getByTestId('sweep-0').getAttribute('stroke-width')) - 0.2 * sp.s) < 0.2, `${await page.getByTestId('sweep-0').getAttribute('stroke-width')} vs ${0.2 * sp.s}`);
  assert.equal(await page.getByTestId('sweep-0').getAttribute('points'), await page.getByTestId('traj-0').getAttribute('points'));
  await page.screenshot({ path: path.join(OUT, 'editor-robot-radius.png') });
  await page.uncheck('#sweep');
  assert.equal(await page.locator('[data-testid^="sweep-"]').count(), 0);
  // the pointer's coordinates in state units
  const p = sp.screen([1.0, 4.0]);
  await page.mouse.move(p.x, p.y);
  const [rx, ry] = (await readout(page)).match(/^x1 (\d\.\d\d) {2}x2 (\d\.\d\d)$/).slice(1).map(Number);
  assert.ok(Math.abs(rx - 1) <= 0.015 && Math.abs(ry - 4) <= 0.015, await readout(page));
  // while a start is dragged, its position, as it is in the scenario
  const s1 = await centerOf(page, 'start-1');
  await page.mouse.move(s1.x, s1.y);
  await page.mouse.down();
  await page.mouse.move(s1.x + 0.5 * sp.s, s1.y - 0.25 * sp.s, { steps: 5 });
  const mid = (await scenario(page)).starts[1];
  assert.equal(await readout(page), `T2 at (${mid[0].toFixed(2)}, ${mid[1].toFixed(2)})`);
  assert.ok(Math.abs(mid[0] - 1.0) < 0.02 && Math.abs(mid[1] - 2.75) < 0.02, String(mid));
  await page.mouse.up();
  // and a disc's centre and radius
  const d = await centerOf(page, 'obstacle-2');
  await page.mouse.move(d.x, d.y);
  await page.mouse.down();
  await page.mouse.move(d.x - 0.2 * sp.s, d.y, { steps: 3 });
  const disc = (await scenario(page)).obstacles[2];
  assert.equal(await readout(page), `disc: centre (${disc.center[0].toFixed(2)}, ${disc.center[1].toFixed(2)}), radius 0.35`);
  await page.mouse.up();
  await done(page);
});

test('the selection stays on its object across undo and redo, by obstacle id or by lining the starts up', async () => {
  const page = await paperFig();
  // delete wall-2 and select the disc, which takes wall-2's place in the list
  await page.getByTestId('obstacle-1').click();
  await key(page, 'Delete');
  assert.equal(await selected(page), '');
  await page.getByTestId('obstacle-1').click();
  assert.equal(await page.locator('input[aria-label="obstacle id"]').inputValue(), 'disc');
  // the undo brings wall-2 back before it: the selection stays on the disc
  await key(page, 'Control+z');
  assert.equal(await selected(page), 'obstacle-2');
  assert.equal(await page.locator('input[aria-label="obstacle id"]').inputValue(), 'disc');
  await key(page, 'Control+Shift+z');
  assert.equal(await selected(page), 'obstacle-1');
  assert.equal(await page.locator('input[aria-label="obstacle id"]').inputValue(), 'disc');
  // starts have no id: after deleting T1 and selecting the new T1 (the old T2), the undo
  // restores T1 and the selection follows the old T2 to its place
  await page.getByTestId('start-0').click();
  await key(page, 'Delete');
  await page.getByTestId('start-0').click();
  await key(page, 'Control+z');
  assert.equal(await selected(page), 'start-1');
  // a start the undo removes is no longer selected
  await page.click('button[data-tool=start]');
  const sp = await space(page);
  const q = sp.screen([2.2, 0.4]);
  await page.mouse.click(q.x, q.y);
  assert.equal(await selected(page), 'start-3');
  await key(page, 'Control+z');
  assert.equal(await selected(page), '');
  // an undo of a move keeps the moved object selected
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 20, y: c.y });
  await key(page, 'Control+z');
  assert.equal(await selected(page), 'obstacle-0');
  await done(page);
});

test('the side panel is one scroll area: Selection and Runs in view at 1440×900, nothing over a row, groups fold and are remembered; the picker names the design', async () => {
  const page = await openPage();
  await page.evaluate(() => localStorage.removeItem('funnelras.param-groups.v1'));   // the groups open at first
  await page.setViewportSize({ width: 1440, height: 900 });
  await page.reload();
  await pickExample(page, 'paper-fig');
  const picked = () => page.$eval('#example-picker', (s) => s.selectedOptions[0].textContent);
  assert.equal(await picked(), 'paper-fig');
  // one scroll area: the parameters do not scroll on their own
  assert.equal(await page.$eval('#params', (e) => getComputedStyle(e).overflowY), 'visible');
  const side = await page.locator('aside.side').boundingBox();
  for (const name of ['Selection', 'Runs']) {
    const b = await page.locator('aside.side > details > summary', { hasText: name }).boundingBox();
    assert.ok(b.y >= side.y && b.y + b.height <= side.y + side.height, `${name} at ${b.y} in ${side.y}..${side.y + side.height}`);
  }
  assert.ok(await page.locator('#runs tbody tr').first().isVisible());
  // nothing covers a row: the middle of each shown field is the field itself
  const covered = await page.evaluate(() => [...document.querySelectorAll('#params .prow input[type=number], #params .prow select')]
    .filter((i) => i.checkVisibility() && i.getBoundingClientRect().bottom < document.querySelector('aside.side').getBoundingClientRect().bottom)
    .filter((i) => { const r = i.getBoundingClientRect(); return document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2) !== i; })
    .map((i) => i.id));
  assert.deepEqual(covered, []);
  const reset = await page.locator('#btn-defaults').boundingBox();
  for (const row of await page.locator('#params .prow').all()) {
    const r = await row.boundingBox();
    if (r) assert.ok(r.y >= reset.y + reset.height || r.y + r.height <= reset.y, 'Reset all to defaults lies over a row');
  }
  await page.screenshot({ path: path.join(OUT, 'editor-side-1440.png') });
  // a group folds, says what it holds that is changed, and stays as the reader left it
  await page.click('details[data-group=funnel] > summary');
  assert.equal(await page.locator('#p-funnel-decay').isVisible(), false);
  await page.evaluate(() => { const n = document.getElementById('p-funnel-decay'); n.value = '0.8'; n.dispatchEvent(new Event('change', { bubbles: true })); });
  assert.match(await page.locator('details[data-group=funnel] > summary').textContent(), /1 changed/);
  // a closed group with an error opens to show it
  await page.evaluate(() => { const n = document.getElementById('p-robot-radius'); n.value = '-1'; n.dispatchEvent(new Event('change', { bubbles: true })); });
  await settled(page);
  await page.waitForFunction(() => document.querySelector('details[data-group=robot]').open);
  assert.ok(await page.locator('[data-error-for="/params/robot/radius"]').isVisible());
  await key(page, 'Control+z');
  await settled(page);
  await page.reload();
  await settled(page);
  assert.equal(await page.$eval('details[data-group=funnel]', (d) => d.open), false);
  assert.equal(await page.$eval('details[data-group=robot]', (d) => d.open), true);
  // the picker names each design loaded, and picking the one shown loads it again
  await pickExample(page, 'task2');
  assert.equal(await picked(), 'task2');
  await pickExample(page, 'task2');
  assert.equal(await picked(), 'task2');
  await page.close();
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});
