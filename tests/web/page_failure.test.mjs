// The page never goes blank: served from copies of the built page with one part missing, the
// runs list still renders and the failure is shown where the reader looks.
//   - the plot library (vendor/uplot) missing: the list renders and says so; a run's page keeps
//     its figures and tables and each plot says why it is not drawn;
//   - the run's page script (js/run_detail.js) missing: the list renders, the banner names the
//     script, and opening a run shows the failure instead of an empty view;
//   - a module of the list itself (js/runs_list.js) missing, so js/app.js cannot start: the
//     page's fallback lists the runs plainly from GET /runs and says what failed.
// Each case runs a real `rockdem serve --web COPY` on a fresh store holding one imported
// catalogue (POST /runs/import), and headless Chromium.
//
//   node tests/web/page_failure.test.mjs --binary build/service/rockdem --web build/share/rockdem/web --source .
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { cpSync, existsSync, mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, test } from 'node:test';

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && process.argv[i + 1] ? process.argv[i + 1] : fallback;
}
const SOURCE = resolve(argument('source', new URL('../..', import.meta.url).pathname));
const BINARY = resolve(argument('binary', join(SOURCE, 'build/service/rockdem')));
const WEB = resolve(argument('web', join(SOURCE, 'build/share/rockdem/web')));
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const tmp = mkdtempSync(join(tmpdir(), 'rockdem-page-failure-'));
const servers = [];
let browser = null;

function freePort() {
  return new Promise((res, rej) => {
    const srv = createServer();
    srv.once('error', rej);
    srv.listen(0, '127.0.0.1', () => { const { port } = srv.address(); srv.close(() => res(port)); });
  });
}

// 200 events in 20 well separated groups: an imported run with bursts and statistics.
function catalogue() {
  const rows = ['t,x,y,z,energy'];
  for (let g = 0; g < 20; g++) for (let k = 0; k < 10; k++) rows.push(`${g * 100 + k * 0.1},${k},${g},${k + g},${1 + ((g * 7 + k * 3) % 11)}`);
  return `${rows.join('\n')}\n`;
}

// A copy of the built page with `remove` (paths relative to it) deleted, served by a fresh service.
async function serveBroken(name, remove) {
  assert.ok(existsSync(join(WEB, 'index.html')), `no built page at ${WEB}`);
  const web = join(tmp, name, 'web');
  cpSync(WEB, web, { recursive: true });
  for (const r of remove) rmSync(join(web, r), { recursive: true, force: true });
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const server = spawn(BINARY, ['serve', '--db', join(tmp, name, 'rockdem.sqlite'), '--port', String(port), '--web', web],
    { cwd: join(tmp, name), stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  server.stderr.on('data', (c) => { log += c; });
  servers.push(server);
  for (let i = 0; ; i++) {
    try { if ((await fetch(`${base}/healthz`)).status === 200) break; } catch { /* not yet listening */ }
    assert.ok(i < 150, `rockdem serve did not answer: ${log}`);
    await sleep(100);
  }
  const r = await fetch(`${base}/runs/import?tc=5`, { method: 'POST', headers: { 'Content-Type': 'text/csv' }, body: catalogue() });
  const text = await r.text();
  assert.equal(r.status, 201, `POST /runs/import: ${text}`);
  const run = JSON.parse(text);
  return { base, runId: run.id ?? run.run?.id };
}

async function newPage() {
  if (!browser) {
    const require = createRequire(join(SOURCE, 'web/package.json'));
    const { chromium } = require('playwright-core');
    browser = await chromium.launchPersistentContext(join(tmp, 'chromium-profile'), {
      executablePath: CHROMIUM, headless: true, viewport: { width: 1280, height: 900 },
      args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
        '--disable-sync', '--no-first-run', '--disable-quic'],
    });
  }
  return browser.newPage();
}

after(async () => {
  await browser?.close().catch(() => {});
  for (const s of servers) s.kill('SIGTERM');
  await sleep(300);
  for (const s of servers) if (s.exitCode === null) s.kill('SIGKILL');
  rmSync(tmp, { recursive: true, force: true });
});

test('without the plot library the runs list renders, says so, and a run keeps its figures with each plot explaining itself', async () => {
  const { base, runId } = await serveBroken('no-uplot', ['vendor/uplot']);
  assert.equal((await fetch(`${base}/vendor/uplot/uPlot.esm.js`)).status, 404, 'the copy really lacks uPlot');
  const page = await newPage();
  await page.goto(`${base}/#/runs`);
  await page.locator(`#runs-table tr[data-run="${runId}"]`).waitFor({ timeout: 15_000 });
  await page.locator('#banner:not([hidden])').waitFor({ timeout: 10_000 });
  assert.match(await page.locator('#banner').textContent(), /plot library .*failed to load/);

  await page.goto(`${base}/#/runs/${runId}`);
  await page.waitForFunction(() => document.querySelectorAll('.plot[data-state="failed"]').length >= 3, null, { timeout: 20_000 });
  const notes = await page.locator('.plot[data-state="failed"]').allTextContents();
  for (const n of notes) assert.match(n, /Plot not drawn: the plot library \(vendor\/uplot\/uPlot\.esm\.js\) failed to load/);
  // The rest of the run's page is there: its heading and the fit tables from GET /stats.
  assert.match(await page.locator('#view').textContent(), new RegExp(`#${runId}`));
  await page.locator('table.fit-table').first().waitFor({ timeout: 10_000 });
  await page.close();
});

test('without the run page’s script the runs list renders, the banner names the script, and a run shows the failure', async () => {
  const { base, runId } = await serveBroken('no-run-detail', ['js/run_detail.js']);
  const page = await newPage();
  await page.goto(`${base}/#/runs`);
  await page.locator(`#runs-table tr[data-run="${runId}"]`).waitFor({ timeout: 15_000 });
  await page.locator('#banner:not([hidden])').waitFor({ timeout: 10_000 });
  assert.match(await page.locator('#banner').textContent(), /js\/run_detail\.js failed to load/);
  await page.goto(`${base}/#/runs/${runId}`);
  await page.locator('#view .error-box').waitFor({ timeout: 10_000 });
  assert.match(await page.locator('#view .error-box').textContent(), /js\/run_detail\.js failed to load/);
  await page.close();
});

test('when the page’s own modules cannot load, a plain list of the runs and the failure are shown', async () => {
  const { base, runId } = await serveBroken('no-runs-list', ['js/runs_list.js']);
  const page = await newPage();
  await page.goto(`${base}/#/runs`);
  await page.locator(`#runs-fallback tr[data-run="${runId}"]`).waitFor({ timeout: 15_000 });
  assert.match(await page.locator('#banner').textContent(), /script failed/);
  const cells = await page.locator(`#runs-fallback tr[data-run="${runId}"] td`).allTextContents();
  assert.equal(cells[0], `#${runId}`);
  assert.equal(cells[1], 'imported');
  assert.equal(cells[4], '200', 'the fallback shows the run’s 200 break events');
  await page.close();
});
