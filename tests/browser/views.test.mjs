// The address bar that keeps the design and the view, the 3D labels in a short pane, and the
// README references in messages that open the help page at their section.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { OUT, base, centerOf, context, consoleErrors, drag, importScenario, openPage, pickExample, root, scenario, settled, useServerAndBrowser } from './harness.mjs';

useServerAndBrowser();

// The address bar's link read here, not by the page's own parser: { design, tab, run, time }.
function readAddress(url) {
  const hash = new URL(url).hash.slice(1), out = {};
  for (const part of hash.split('&')) {
    const [k, v] = [part.slice(0, part.indexOf('=')), part.slice(part.indexOf('=') + 1)];
    if (k === 's') out.design = JSON.parse(Buffer.from(v, 'base64url').toString('utf8'));
    if (k === 'tab') out.tab = v;
    if (k === 'run') out.run = Number(v.slice(1)) - 1;
    if (k === 't') out.time = Number(v);
  }
  return out;
}
// Waits (at most 10 s) until the address bar holds `want` ({ design, tab, run, time }). Read in
// the page (page.url() follows each replaceState by an event of its own, and may be one behind).
async function addressShows(page, want) {
  let got;
  for (let i = 0; i < 100; i++) {
    got = readAddress(await page.evaluate(() => location.href));
    const ok = Object.entries(want).every(([k, x]) => (k === 'time' ? Math.abs(got.time - x) < 1e-3
      : k === 'design' ? JSON.stringify(got.design) === JSON.stringify(x) : got[k] === x));
    if (ok) return got;
    await page.waitForTimeout(100);
  }
  assert.fail(`the address bar holds ${JSON.stringify({ ...got, design: got.design && got.design.name })}, not ${JSON.stringify({ ...want, design: want.design && want.design.name })}`);
}

test('the address bar keeps the design and the view after edits and view changes, one history entry for all, undo and redo followed', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  const entries = await page.evaluate(() => history.length);
  // an edit: the design in the address, and the view beside it
  const c = await centerOf(page, 'obstacle-1');
  await drag(page, c, { x: c.x - 30, y: c.y + 10 });
  await settled(page);
  const edited = await scenario(page);
  await addressShows(page, { design: edited, tab: 'funnels', run: 0, time: 0 });
  // view changes: the tab, the run, the time
  await page.click('#tab-input');
  await page.selectOption('#run-picker', '2');
  // the slider's steps are a thousandth of the longest run: 1.5 s is the step nearest it
  const picked = await page.$eval('#time', (r) => { r.value = '1.5'; r.dispatchEvent(new Event('input', { bubbles: true })); return Number(r.value); });
  assert.ok(Math.abs(picked - 1.5) < 0.01, String(picked));
  await addressShows(page, { design: edited, tab: 'input', run: 2, time: picked });
  // a drag of many frames and the view changes made no history entries
  assert.equal(await page.evaluate(() => history.length), entries);
  // undo: the address follows the design back; redo: forward again
  await page.locator('#arena').focus();
  await page.keyboard.press('Control+z');
  await settled(page);
  const undone = await scenario(page);
  assert.notDeepEqual(undone, edited);
  await addressShows(page, { design: undone, tab: 'input', run: 2 });
  await page.keyboard.press('Control+Shift+z');
  await settled(page);
  assert.deepEqual(await scenario(page), edited);
  await addressShows(page, { design: edited, tab: 'input', run: 2, time: picked });
  // the address bar's link reopens the design and the view, without a warning
  const url = await page.evaluate(() => location.href);
  await page.close();
  const again = await openPage(url);
  await again.waitForFunction((t) => Math.abs(window.__funnelras.view().time - t) < 1e-3, picked);
  assert.deepEqual(await scenario(again), edited);
  const v = await again.evaluate(() => window.__funnelras.view());
  assert.deepEqual([v.tab, v.run], ['input', 2]);
  assert.equal(await again.locator('#link-warning').isVisible(), false);
  await again.close();
  assert.deepEqual(consoleErrors, []);
});

test('a link\'s time is kept in the address bar while its result is on the way', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await addressShows(page, { design: await scenario(page) });
  const s = new URL(await page.evaluate(() => location.href)).hash.match(/#s=[^&]*/)[0];
  await page.close();
  // the answer held back a second: the page writes its address (adding tab=) before the view is applied
  const link = await context.newPage();
  await link.route('**/api/v1/synthesize*', async (route) => { await new Promise((r) => setTimeout(r, 1500)); await route.continue(); });
  await link.goto(`${base}/${s}&run=T2&t=2.25`);
  const early = await addressShows(link, { tab: 'funnels' });
  assert.equal(await link.evaluate(() => window.__funnelras.drawnVersion), -1, 'the result came before the address was written');
  assert.deepEqual([early.run, early.time], [1, 2.25]);
  await settled(link);
  await link.waitForFunction(() => Math.abs(window.__funnelras.view().time - 2.25) < 1e-3);
  await addressShows(link, { run: 1, time: 2.25 });
  await link.close();
  assert.deepEqual(consoleErrors, []);
});

// The labels' boxes on the screen that overlap another's, as "a / b".
const overlaps = (page) => page.evaluate(() => {
  const r = window.__funnelras.tube.labelRects(), out = [];
  for (let i = 0; i < r.length; i++) {
    for (let j = i + 1; j < r.length; j++) {
      const a = r[i], b = r[j];
      if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) out.push(`${a.text} / ${b.text}`);
    }
  }
  return { out, shown: r.length };
});

test('in a short pane the 3D tick labels are thinned until no two overlap; a tall pane shows them all', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('#tab-tube');
  await page.waitForFunction(() => { const t = window.__funnelras.tube; return t && t.built && t.markers.length > 0; });
  const all = await page.evaluate(() => { const t = window.__funnelras.tube; return t.x1Labels.length + t.x2Labels.length + t.tUsed + 3; });
  for (const h of [160, 200, 260]) {
    // the pane as short as it goes, then a little taller
    await page.evaluate((px) => { document.body.style.gridTemplateRows = `auto minmax(0, 1fr) ${px}px auto`; }, h);
    await page.waitForTimeout(150);
    for (const view of ['iso', 'side', 'top']) {
      await page.click(`[data-view="${view}"]`);
      await page.waitForTimeout(50);
      const { out, shown } = await overlaps(page);
      assert.deepEqual(out, [], `pane ${h} px, ${view} view: overlapping labels`);
      assert.ok(shown >= 5, `pane ${h} px, ${view} view: only ${shown} labels shown`);  // the names and some ticks
    }
  }
  await page.click('[data-view="iso"]');
  await page.evaluate(() => { document.body.style.gridTemplateRows = 'auto minmax(0, 1fr) 160px auto'; });
  await page.waitForTimeout(150);
  const short = await overlaps(page);
  assert.ok(short.shown < all, `the short pane shows ${short.shown} of ${all} labels: none thinned`);
  await page.screenshot({ path: path.join(OUT, 'ui-tube-short-labels.png') });
  // maximised, there is room for every label
  await page.keyboard.press('m');
  await page.waitForTimeout(200);
  const tall = await overlaps(page);
  assert.deepEqual(tall.out, []);
  assert.equal(tall.shown, all);
  await page.screenshot({ path: path.join(OUT, 'ui-tube-tall-labels.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

// The item of the README's errata list, read from the file here (not through the page):
// its text without Markdown's backticks, the whitespace collapsed.
function readmeErratum(n) {
  const text = fs.readFileSync(path.join(root, 'README.md'), 'utf8');
  const list = text.slice(text.indexOf("### The paper's errata"));
  const item = list.match(new RegExp(`\\n${n}\\. ([\\s\\S]*?)\\n(?:${n + 1}\\. |\\n)`));
  return item[1].replace(/`/g, '').replace(/\s+/g, ' ').trim();
}

test('a message citing an erratum links to it: the help page opens on that item of the README', async () => {
  const page = await openPage();
  await pickExample(page, 'task1-paper-mu');
  // the server's own message for μ, asked for apart from the page
  const example = await (await fetch(base + '/api/v1/examples/task1-paper-mu')).json();
  const answer = await (await fetch(base + '/api/v1/synthesize', { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(example) })).json();
  const mu = answer.errors.find((e) => e.pointer === '/params/adaptation/mu');
  assert.match(mu.message, /README, "The paper's errata", Erratum 3/);
  const slot = page.locator('[data-error-for="/params/adaptation/mu"] .msg');
  await slot.waitFor();
  assert.equal(await slot.textContent(), mu.message, 'the message is shown whole, link and all');
  const link = slot.locator('a.readme-ref');
  assert.equal(await link.textContent(), 'README, "The paper\'s errata", Erratum 3');
  const [help] = await Promise.all([context.waitForEvent('page'), link.click()]);
  await help.waitForSelector('body[data-ready="true"]');
  assert.match(help.url(), /\/help\.html\?section=/);
  const target = help.locator('.target');
  assert.equal(await target.count(), 1);
  assert.equal((await target.textContent()).replace(/\s+/g, ' ').trim(), readmeErratum(3));
  assert.equal(await target.evaluate((e) => e.tagName), 'LI');
  // scrolled to: the item is on screen, near the top
  const box = await target.boundingBox();
  const height = await help.evaluate(() => innerHeight);
  assert.ok(box.y >= 0 && box.y < height / 2, `the item is at y = ${box.y} of ${height}`);
  await help.screenshot({ path: path.join(OUT, 'help-erratum-3.png') });
  // a section the README does not have is said, not silently shown as the top
  await help.goto(base + '/help.html?section=No%20such%20section');
  await help.waitForSelector('body[data-ready="true"]');
  assert.match(await help.locator('.help-error').textContent(), /no section "No such section"/);
  await help.close();
  // the next page of this browser opens on the design saved here: leave a valid one
  await pickExample(page, 'paper-fig');
  await page.close();
  // the rejected example's answer is the one error the browser logs
  assert.deepEqual(consoleErrors.filter((e) => !/422/.test(e)), []);
  consoleErrors.length = 0;
});

test('an input that never moves is said in its plot title and drawn around its value, not on 0 to 100', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('#tab-input');
  // the server's own answer, asked for apart: which inputs of T1 are flat
  const example = await (await fetch(base + '/api/v1/examples/paper-fig')).json();
  const result = await (await fetch(base + '/api/v1/synthesize', { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(example) })).json();
  const u = result.runs[0].trajectory.u;
  const flat = u[0].map((_, j) => u.every((row) => row[j] === u[0][j]));
  assert.ok(flat.includes(true) && flat.includes(false), `paper-fig's T1 has flat and moving inputs: ${flat}`);
  const plots = await page.evaluate(() => window.__funnelras.inputPlots().map((p) => ({
    title: p.root.parentElement.querySelector('h4').textContent, min: p.scales.y.min, max: p.scales.y.max })));
  assert.equal(plots.length, flat.length);
  plots.forEach((p, j) => {
    if (flat[j]) {
      assert.equal(p.title, `input u${j + 1} (${+u[0][j].toPrecision(4)} throughout)`);
      assert.deepEqual([p.min, p.max], [u[0][j] - 1, u[0][j] + 1]);
    } else {
      assert.equal(p.title, `input u${j + 1}`);
      const values = u.map((row) => row[j]);
      assert.ok(p.min <= Math.min(...values) && p.max >= Math.max(...values), `u${j + 1}'s range [${p.min}, ${p.max}]`);
    }
  });
  await page.screenshot({ path: path.join(OUT, 'ui-input-flat.png') });
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test("an answer is drawn into the plots already there, each plot holding the new run's samples; another run's plots are built anew", async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  // the plots' data against the page's result, column by column (the page's own result, read
  // apart from the plots: the server's answer as the page holds it)
  const check = async (run) => page.evaluate((k) => {
    const p = window.__funnelras, r = p.getResult().runs[k];
    const col = (rows, i) => rows.map((row) => row[i]);
    const f = p.funnelPlots(), u = p.inputPlots();
    const same = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);
    const onFunnelTimes = r.trajectory.t.length === r.funnel.t.length;
    return {
      marked: [...f, ...u].map((x) => Boolean(x.__mark)),
      funnels: f.map((x, i) => same(x.data[0], r.funnel.t) && same(x.data[1], col(r.funnel.lower, i)) && same(x.data[2], col(r.funnel.upper, i))
        && (!onFunnelTimes || same(x.data[3], col(r.trajectory.x, i)))),
      inputs: u.map((x, j) => same(x.data[0], r.trajectory.t) && same(x.data[1], col(r.trajectory.u, j))),
      counts: [f.length, u.length, r.funnel.lower[0].length, r.trajectory.u[0].length],
    };
  }, run);
  const mark = () => page.evaluate(() => { const p = window.__funnelras; for (const x of [...p.funnelPlots(), ...p.inputPlots()]) x.__mark = true; });
  const first = await check(0);
  assert.equal(first.counts[0], first.counts[2]);
  assert.equal(first.counts[1], first.counts[3]);
  await mark();
  const before = await page.evaluate(() => JSON.stringify(window.__funnelras.getResult().runs[0].trajectory.x));
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 8, y: c.y });
  await settled(page);
  assert.notEqual(await page.evaluate(() => JSON.stringify(window.__funnelras.getResult().runs[0].trajectory.x)), before, 'the drag changed T1');
  const edited = await check(0);
  assert.ok(edited.marked.every(Boolean), `the plots were built anew: ${edited.marked}`);
  assert.ok(edited.funnels.every(Boolean) && edited.inputs.every(Boolean), JSON.stringify(edited));
  // another run: its colour, so plots of its own
  await page.selectOption('#run-picker', '1');
  const other = await check(1);
  assert.ok(other.marked.every((m) => !m), `T2's plots: ${other.marked}`);
  assert.ok(other.funnels.every(Boolean) && other.inputs.every(Boolean), JSON.stringify(other));
  await page.close();
  assert.deepEqual(consoleErrors, []);
});

test('the 3D prisms follow an arena edit in place, each the shape it stands for; the frame is kept and a result is drawn once', async () => {
  const page = await openPage();
  await pickExample(page, 'paper-fig');
  await page.click('#tab-tube');
  await page.waitForFunction(() => { const t = window.__funnelras.tube; return t && t.built && t.markers.length > 0; });
  // Each shown prism's box in the world, against the scenario's shapes read here: the target,
  // then the obstacles in order, each from the floor to the tube's height (the arena's span).
  const prismsMatch = () => page.evaluate(() => {
    const p = window.__funnelras, t = p.tube, sc = p.getScenario();
    const shown = t.prisms.children.filter((m) => m.visible);
    const boxOf = (m) => {
      m.updateMatrixWorld(true);
      const a = m.geometry.getAttribute('position'), v = t.scratch, lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      for (let i = 0; i < a.count; i++) {
        v.fromBufferAttribute(a, i).applyMatrix4(m.matrixWorld);
        [v.x, v.y, v.z].forEach((c, k) => { lo[k] = Math.min(lo[k], c); hi[k] = Math.max(hi[k], c); });
      }
      return { lo, hi };
    };
    const want = [sc.target, ...sc.obstacles].map((o) => (o.shape === 'ball'
      ? { lo: [o.center[0] - o.radius, o.center[1] - o.radius], hi: [o.center[0] + o.radius, o.center[1] + o.radius] }
      : o.shape === 'polygon'
        ? { lo: [0, 1].map((k) => Math.min(...o.vertices.map((q) => q[k]))), hi: [0, 1].map((k) => Math.max(...o.vertices.map((q) => q[k]))) }
        : { lo: o.lower, hi: o.upper }));
    const off = [];
    shown.forEach((m, i) => {
      const b = boxOf(m), w = want[i], tol = 1e-6 * t.span;
      const got = [...b.lo, ...b.hi], expect = w ? [...w.lo, 0, ...w.hi, t.span] : [];
      if (!w || got.some((g, k) => Math.abs(g - expect[k]) > tol)) off.push({ i, got, expect });
    });
    return { shown: shown.length, want: want.length, off };
  });
  const first = await prismsMatch();
  assert.equal(first.shown, first.want);
  assert.deepEqual(first.off, []);
  // a drag: the prisms moved in place, the frame kept, each answer drawn in one render
  await page.evaluate(() => {
    const p = window.__funnelras, t = p.tube;
    t.statics.__mark = true;
    for (const m of t.prisms.children) m.__mark = true;
    const render = t.renderer.render.bind(t.renderer);
    window.__renders = 0;
    t.renderer.render = (...a) => { window.__renders++; render(...a); };
    window.__draws = p.draws + p.partialDraws;
  });
  const c = await centerOf(page, 'obstacle-0');
  await drag(page, c, { x: c.x + 8, y: c.y });
  await settled(page);
  const moved = await prismsMatch();
  assert.equal(moved.shown, moved.want);
  assert.deepEqual(moved.off, []);
  const kept = await page.evaluate(() => {
    const p = window.__funnelras, t = p.tube;
    return { frame: Boolean(t.statics.__mark), prisms: t.prisms.children.every((m) => m.__mark), renders: window.__renders, draws: p.draws + p.partialDraws - window.__draws };
  });
  assert.ok(kept.frame, 'the frame was built anew for an obstacle drag');
  assert.ok(kept.prisms, 'prisms were made anew for an obstacle drag');
  assert.ok(kept.draws >= 1 && kept.renders <= kept.draws, `${kept.renders} renders for ${kept.draws} answers drawn`);
  // a design with a polygon and one more obstacle: a prism more, the polygon's its own extrusion
  const sc = await scenario(page);
  sc.name = 'paper-fig-polygon';
  sc.obstacles.push({ id: 'tri', shape: 'polygon', vertices: [[0.3, 4.2], [0.9, 4.2], [0.5, 4.7]] });
  await importScenario(page, sc, 'views-polygon.json');
  const more = await prismsMatch();
  assert.equal(more.shown, 5);
  assert.equal(more.shown, more.want);
  assert.deepEqual(more.off, []);
  // back to the paper's arena: the polygon's prism hidden
  await pickExample(page, 'paper-fig');
  const fewer = await prismsMatch();
  assert.equal(fewer.shown, 4);
  assert.deepEqual(fewer.off, []);
  await page.click('#tab-funnels');
  await page.close();
  assert.deepEqual(consoleErrors, []);
});
