// The studio's edit -> redraw latency in Debian's headless chromium (playwright-core from web/),
// against a `funnelras serve` it starts itself; printed, not asserted (issue 15's goals: the
// paper-fig drag painted within 50 ms median and 100 ms p90, within 100 ms with the 3D tab open;
// every edit of the new-user walk painted within 1 s).
//
//   node bench/studio_latency.mjs [--bin build/server/funnelras] [--web web] [--drags 20] [--rows]
//   (--rows: each drag's and each walk edit's own timings too)
//
// 1. `--drags` real mouse drags of wall-1 on paper-fig at 1440x900 (mouse down, 5 moves of a few
//    pixels, up), measured from the last pointermove to the newest edit's answer drawn in the DOM
//    (the page's drawnVersion reaching the edit's version) and to the next frame
//    (requestAnimationFrame after that), median and p90; the same with the 3D tube tab open; the
//    time from the last move to the newest edit's request sent, its fetch round trip and, of
//    that, the server's synthesis (the result's timing.total_ms), and the page's time to draw one
//    result (results.js: redrawResult).
// 2. The new-user walk on paper-fig, each edit's time from its last input event to its first
//    painted answer (and to the final one, when the quick budget cut the first short): drag wall-1, resize it by a corner, add a box, delete it, move the target to
//    (4.25, 4.5) with the target tool (the slow edit: the first run's painted frame too),
//    change the controller gain.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, fallback) => { const k = process.argv.indexOf(`--${name}`); return k > 0 ? process.argv[k + 1] : fallback; };
const BIN = path.resolve(arg('bin', path.join(root, 'build', 'server', 'funnelras')));
const WEB = path.resolve(arg('web', path.join(root, 'web')));
const DRAGS = Number(arg('drags', '20'));
const ROWS = process.argv.includes('--rows');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const { chromium } = createRequire(path.join(root, 'web', 'package.json'))('playwright-core');

function startServer() {
  return new Promise((resolve, reject) => {
    const p = spawn(BIN, ['serve', '--host', '127.0.0.1', '--port', '0', '--examples', path.join(root, 'examples'), '--web', WEB],
      { stdio: ['ignore', 'ignore', 'pipe'] });
    let err = '';
    p.stderr.setEncoding('utf8');
    p.stderr.on('data', (d) => { err += d; const m = err.match(/listening on (http:\/\/[0-9.]+:\d+)/); if (m) resolve({ p, base: m[1] }); });
    p.on('exit', (code) => reject(new Error(`server exited ${code}: ${err}`)));
    setTimeout(() => reject(new Error('server did not start: ' + err)), 15000);
  });
}

const quantile = (xs, q) => { const s = [...xs].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor(q * s.length))] : NaN; };
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const n = s.length; return n ? (n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2) : NaN; };
const ms = (v) => (Number.isFinite(v) ? `${v.toFixed(0)} ms` : '—');

// In the page: the time of the last input event, and of every change of drawnVersion (the DOM
// holds that version's answer then) with the next animation frame after it.
function instrument() {
  const p = window.__funnelras;
  const w = window.__bench = { lastInput: 0, lastMove: 0, draws: [] };
  for (const type of ['pointermove', 'pointerdown', 'pointerup', 'keydown', 'change', 'input']) {
    window.addEventListener(type, (e) => { w.lastInput = performance.now(); if (type === 'pointermove' && e.buttons) w.lastMove = w.lastInput; }, true);
  }
  let drawn = p.drawnVersion;
  Object.defineProperty(p, 'drawnVersion', {
    get: () => drawn,
    set: (v) => {
      drawn = v;
      const entry = { version: v, dom: performance.now(), frame: null, renderMs: p.lastRenderMs, rtt: p.lastRoundTripMs, sent: p.lastSentAt, server: ((p.getResult() || {}).timing || {}).total_ms };
      w.draws.push(entry);
      requestAnimationFrame(() => { entry.frame = performance.now(); });
    },
  });
}

// Waits until the page has drawn and painted version >= `version` and has no request out; the
// first draw entry of that version (the edit's first answer: its quick one when the quick
// budget cut it short and it was asked for again) and the last (the final answer).
async function painted(page, version, timeout = 60000) {
  await page.waitForFunction((v) => {
    const p = window.__funnelras;
    const d = window.__bench.draws.filter((e) => e.version >= v);
    return !p.inFlight && d.length && d[d.length - 1].frame !== null && p.drawnVersion === p.version;
  }, version, { timeout });
  return page.evaluate((v) => {
    const d = window.__bench.draws.filter((e) => e.version >= v);
    return { first: d[0], last: d[d.length - 1] };
  }, version);
}

// Screen point of world point `q` in the arena (the state-space rectangle's box).
async function screenOf(page, q) {
  return page.evaluate(([x, y]) => {
    const sc = window.__funnelras.getScenario();
    const r = document.querySelector('#arena .a-space').getBoundingClientRect();
    const lo = sc.state_space.lower, hi = sc.state_space.upper;
    return { x: r.left + (x - lo[0]) / (hi[0] - lo[0]) * r.width, y: r.bottom - (y - lo[1]) / (hi[1] - lo[1]) * r.height };
  }, q);
}
async function centerOf(page, selector) {
  const b = await page.locator(selector).first().boundingBox();
  return { x: b.x + b.width / 2, y: b.y + b.height / 2 };
}
async function drag(page, from, dx, dy) {
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let k = 1; k <= 5; k++) await page.mouse.move(from.x + dx * k / 5, from.y + dy * k / 5);
  await page.mouse.up();
}
const version = (page) => page.evaluate(() => window.__funnelras.version);
const settle = (page) => page.waitForFunction(() => { const p = window.__funnelras; return p && !p.inFlight && p.drawnVersion === p.version && p.version > 0; }, null, { timeout: 60000 });

// One edit: `act` performs it; the latency from its last input (or last drag move) to the DOM
// and to the painted frame.
async function timed(page, act, fromMove = false) {
  await settle(page);
  await page.evaluate(() => { window.__bench.lastMove = 0; });
  await act();
  const v = await version(page);
  const d = await painted(page, v);
  const t0 = await page.evaluate((m) => (m && window.__bench.lastMove) || window.__bench.lastInput, fromMove);
  const { first, last } = d;
  return { dom: first.dom - t0, frame: first.frame - t0, rtt: first.rtt, renderMs: first.renderMs, sent: first.sent - t0, server: first.server,
    finalFrame: last.frame - t0, refined: last !== first && last.frame !== first.frame, v, t0 };
}

async function drags(page, label) {
  const rows = [];
  for (let k = 0; k < DRAGS; k++) {
    const c = await centerOf(page, '[data-testid="obstacle-0"]');
    rows.push(await timed(page, () => drag(page, c, k % 2 ? -6 : 6, 0), true));
    await page.waitForTimeout(150);
  }
  const col = (f) => rows.map(f);
  console.log(`${label}: ${DRAGS} drags of wall-1`);
  console.log(`  trajectory updated in the DOM   median ${ms(median(col((r) => r.dom)))}  p90 ${ms(quantile(col((r) => r.dom), 0.9))}`);
  console.log(`  next painted frame              median ${ms(median(col((r) => r.frame)))}  p90 ${ms(quantile(col((r) => r.frame), 0.9))}`);
  console.log(`  last move → its request sent    median ${ms(median(col((r) => r.sent)))}  p90 ${ms(quantile(col((r) => r.sent), 0.9))}`);
  console.log(`  fetch round trip (last request) median ${ms(median(col((r) => r.rtt)))}  p90 ${ms(quantile(col((r) => r.rtt), 0.9))}`);
  console.log(`    of which the server's synthesis median ${ms(median(col((r) => r.server)))}  p90 ${ms(quantile(col((r) => r.server), 0.9))}`);
  console.log(`  one result drawn (redrawResult) median ${ms(median(col((r) => r.renderMs)))}  p90 ${ms(quantile(col((r) => r.renderMs), 0.9))}`);
  if (ROWS) for (const r of rows) console.log(`    drag: sent ${ms(r.sent)}, round trip ${ms(r.rtt)} (server ${ms(r.server)}), drawn in ${ms(r.renderMs)}, DOM ${ms(r.dom)}, painted ${ms(r.frame)}`);
}

async function walk(page) {
  console.log('new-user walk on paper-fig (from the last input event to the painted answer):');
  const report = (what, r, extra = '') => console.log(`  ${what.padEnd(38)} DOM ${ms(r.dom).padStart(8)}  painted ${ms(r.frame).padStart(8)}` +
    (r.refined ? `  (cut short by the quick budget; the whole budget's answer painted at ${ms(r.finalFrame)})` : '') + extra +
    (ROWS ? `  [sent ${ms(r.sent)}, round trip ${ms(r.rtt)}, server ${ms(r.server)}]` : ''));
  let c = await centerOf(page, '[data-testid="obstacle-0"]');
  report('drag wall-1', await timed(page, () => drag(page, c, 8, 0), true));
  await page.mouse.click(c.x + 8, c.y);  // selects wall-1: its handles
  await settle(page);
  c = await centerOf(page, '[data-testid="handle-ur"]');
  report('resize wall-1 (its upper-right corner)', await timed(page, () => drag(page, c, 6, -6), true));
  await page.click('[data-tool="box"]');
  const spot = await screenOf(page, [3.0, 0.6]);
  report('add a box', await timed(page, () => page.mouse.click(spot.x, spot.y)));
  report('delete it', await timed(page, async () => { await page.locator('#arena').focus(); await page.keyboard.press('Delete'); }));
  await page.click('[data-tool="target"]');
  const goal = await screenOf(page, [4.25, 4.5]);
  const before = await page.evaluate(() => window.__funnelras.runsArrived ? window.__funnelras.runsArrived.length : 0);
  const moved = await timed(page, () => page.mouse.click(goal.x, goal.y));
  const first = await page.evaluate(([n, t0]) => {
    const a = (window.__funnelras.runsArrived || []).slice(n);
    return a.length ? a[0].at - t0 : null;
  }, [before, moved.t0]);
  report('move the target to (4.25, 4.5)', moved, first === null ? '' : `  (first run in after ${ms(first)})`);
  report('change the gain to 1.5', await timed(page, async () => { await page.fill('#p-controller-gain', '1.5'); await page.press('#p-controller-gain', 'Enter'); }));
}

const { p: server, base } = await startServer();
// The server goes with the script however it ends (a closed pipe, a timeout's SIGTERM).
process.on('exit', () => server.kill('SIGTERM'));
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => process.exit(1));
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'funnelras-bench-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM, headless: true, viewport: { width: 1440, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader'],
});
try {
  console.log(`server ${BIN}, page ${WEB}, chromium at 1440x900`);
  const page = await context.newPage();
  let asked = '';
  page.on('request', (r) => { if (r.url().includes('/api/v1/synthesize')) asked = r.url().slice(base.length); });
  await page.goto(base + '/');
  await settle(page);
  await page.evaluate(instrument);
  await drags(page, 'funnels tab');
  console.log(`  the page asks: POST ${asked}`);
  await page.click('#tab-tube');
  await page.waitForSelector('#tube canvas');
  await page.waitForTimeout(500);
  await drags(page, '3D tube tab open');
  await page.click('#tab-funnels');
  await page.close();
  const fresh = await context.newPage();
  await fresh.goto(base + '/');
  await fresh.evaluate(() => localStorage.clear());  // the drags' design: paper-fig again
  await fresh.reload();
  await settle(fresh);
  await fresh.evaluate(instrument);
  await walk(fresh);
  await fresh.close();
} finally {
  await context.close();
  server.kill('SIGTERM');
  fs.rmSync(profile, { recursive: true, force: true });
}
