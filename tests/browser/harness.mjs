// The browser tests' harness: the real `funnelras serve` on an ephemeral port and Debian's
// chromium driven by playwright-core, one of each per test file; pages that record console
// errors, failed and external requests; helpers that wait for the page to settle, load examples
// and drag. Not a test file itself (node --test runs *.test.mjs).
import { before, after } from 'node:test';
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const root = path.resolve(here, '..', '..');
// playwright-core is a devDependency of web/ (one `npm ci` installs the page and the tests).
const { chromium } = createRequire(path.join(root, 'web', 'package.json'))('playwright-core');

const BIN = process.env.FUNNELRAS_BIN || path.join(root, 'build', 'server', 'funnelras');
export const OUT = process.env.FUNNELRAS_BROWSER_OUT || path.join(path.dirname(path.dirname(path.resolve(BIN))), 'browser');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
fs.mkdirSync(OUT, { recursive: true });

export let base = '', context = null;
let server = null, profile = '';
export const consoleErrors = [];
// Synthesis requests the page aborted (a newer edit superseded them): expected, not errors.
export const abortedRequests = [];

function startServer(extraArgs) {
  return new Promise((resolve, reject) => {
    const p = spawn(BIN, ['serve', '--host', '127.0.0.1', '--port', '0', '--examples', path.join(root, 'examples'),
      '--web', path.join(root, 'web'), ...extraArgs], { stdio: ['ignore', 'ignore', 'pipe'] });
    let err = '';
    const timer = setTimeout(() => reject(new Error('server did not report its port: ' + err)), 15000);
    p.stderr.setEncoding('utf8');
    p.stderr.on('data', (d) => {
      err += d;
      const m = err.match(/listening on (http:\/\/[0-9.]+:\d+)/);
      if (m && !base) { clearTimeout(timer); base = m[1]; resolve(p); }
    });
    p.on('exit', (code) => { if (!base) { clearTimeout(timer); reject(new Error(`server exited ${code}: ${err}`)); } });
  });
}

// Starts the server (with `serverArgs` besides the port, examples and web root) and the browser
// before this file's tests; stops both after them.
export function useServerAndBrowser(serverArgs = []) {
  before(async () => {
    server = await startServer(serverArgs);
    profile = fs.mkdtempSync(path.join(os.tmpdir(), 'funnelras-chromium-'));
    context = await chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      acceptDownloads: true,
      viewport: { width: 1280, height: 800 },
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync',
        '--enable-unsafe-swiftshader'],
    });
  });
  after(async () => {
    if (context) await context.close();
    if (server) server.kill('SIGTERM');
    if (profile) fs.rmSync(profile, { recursive: true, force: true });
  });
}

const aborted = (r) => /ERR_ABORTED/.test((r.failure() || {}).errorText || '');
const isAbortedSynthesis = (r) => r.url().split('?')[0] === base + '/api/v1/synthesize' && aborted(r);
// The arena's bounds are asked a moment after each edit; a page closed or reloaded in that
// moment aborts the ask, which is no error (the page itself never aborts one).
const isAbortedBounds = (r) => r.url() === base + '/api/v1/bounds' && aborted(r);

// A page of the studio at `url`, settled; `settle: false` returns it as soon as it is loaded.
export async function openPage(url = base + '/', { settle = true } = {}) {
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(`${m.text()} (${page.url().slice(0, 60)})`); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('requestfailed', (r) => {
    if (isAbortedSynthesis(r)) abortedRequests.push(r.url());
    else if (isAbortedBounds(r)) return;
    else if (!/^blob:|^data:/.test(r.url())) consoleErrors.push(`request failed: ${r.url()}`);
  });
  page.on('request', (r) => { const u = r.url(); if (!u.startsWith(base) && !/^(blob|data):/.test(u)) consoleErrors.push(`external request: ${u}`); });
  await page.goto(url);
  if (settle) await settled(page);
  return page;
}

// Waits until the newest edit has been synthesized and drawn.
export async function settled(page, timeout = 30000) {
  await page.waitForFunction(() => {
    const p = window.__funnelras;
    return p && !p.inFlight && p.drawnVersion === p.version && p.version > 0;
  }, null, { timeout });
}
export const scenario = (page) => page.evaluate(() => window.__funnelras.getScenario());

// Loads an example through the picker and waits until it is drawn.
export async function pickExample(page, name) {
  const v = await page.evaluate(() => window.__funnelras.version);
  await page.selectOption('#example-picker', { value: name });  // by value: the first option is labelled with the design's name
  await page.waitForFunction((old) => window.__funnelras.version > old, v);
  await settled(page);
}

// Imports scenario file `file` through the import button and waits until its design, named
// `name`, is drawn.
export async function importFile(page, file, name, timeout = 30000) {
  await page.setInputFiles('#import-file', file);
  await page.waitForFunction((n) => window.__funnelras.getScenario().name === n, name);
  await settled(page, timeout);
}
// Imports scenario `sc`, written to `file` under OUT first.
export async function importScenario(page, sc, file, timeout = 60000) {
  fs.mkdirSync(OUT, { recursive: true });
  const f = path.join(OUT, file);
  fs.writeFileSync(f, JSON.stringify(sc));
  await importFile(page, f, sc.name, timeout);
}

// Opens a group of the parameters panel (most are closed at first) so its fields can be typed in.
export async function openParamGroup(page, group) {
  await page.$eval(`#params details[data-group="${group}"]`, (d) => { d.open = true; });
}

// The arena redraws its whole layer on every render, so the element found may be replaced before
// it is measured (its box is then null: a clean-clone CI run saw it while an answer streamed in);
// this measures the element that is there a moment later.
export async function boxOf(page, testid) {
  for (let tries = 0; ; ++tries) {
    const b = await page.getByTestId(testid).boundingBox();
    if (b) return b;
    if (tries === 50) throw new Error(`${testid} has no box (not drawn, or hidden)`);
    await page.waitForTimeout(20);
  }
}

export async function centerOf(page, testid) {
  const b = await boxOf(page, testid);
  return { x: b.x + b.width / 2, y: b.y + b.height / 2 };
}

export async function drag(page, from, to, steps = 8) {
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  await page.mouse.move(to.x, to.y, { steps });
  await page.mouse.up();
}
