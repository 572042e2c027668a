// Browser test of the page at / against the real service: starts `rockdem serve` on a fresh
// store and a free loopback port, runs one small simulation through POST /jobs to the end, then
// drives Debian's headless Chromium (playwright-core) over the runs list, the run's detail (its
// plots, the 3D view of the cascade in Chromium's software WebGL, the downloads), two runs side
// by side, the job form, and the run page with WebGL off, saving a screenshot of each. No mock:
// every answer comes from the service.
//
//   node tests/web/browser.test.mjs --binary build/service/rockdem --source . --out build/tests/web
//       [--expect-page-from DIR]   (the service must say it serves the page from DIR)
//
// Environment: ROCKDEM_WEB_TEST_CONFIG (JSON) replaces the small run's configuration;
// CHROMIUM (default /usr/bin/chromium) names the browser.
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { createWriteStream, existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && process.argv[i + 1] ? process.argv[i + 1] : fallback;
}

const SOURCE = resolve(argument('source', new URL('../..', import.meta.url).pathname));
const BINARY = resolve(argument('binary', join(SOURCE, 'build/service/rockdem')));
const OUT = resolve(argument('out', join(SOURCE, 'build/tests/web')));
const EXPECT_PAGE_FROM = argument('expect-page-from', null);
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
// N ≈ 300 prepares in seconds; the faster loading keeps the run short while it still fails by
// the stress drop like a full-size sample.
const SMALL_RUN = process.env.ROCKDEM_WEB_TEST_CONFIG
  ? JSON.parse(process.env.ROCKDEM_WEB_TEST_CONFIG)
  : { preset: 'literal', seed: 1, sample: { particles: 300 }, loading: { strain_rate_per_step: 1e-6 }, analysis: { tc: 25 } };
// A second run of the same sample (reused from the store, so it starts loading at once) at a
// faster rate, for the compare view.
const SECOND_RUN = { ...SMALL_RUN, loading: { ...(SMALL_RUN.loading ?? {}), strain_rate_per_step: 2 * (SMALL_RUN.loading?.strain_rate_per_step ?? 1e-6) } };
const RUN_TIMEOUT_MS = 300_000;
// Headless Chromium in this sandbox: no sandbox, no GPU, no traffic to anything but loopback,
// and a fresh profile every time; WebGL through SwiftShader, the software renderer.
const CHROMIUM_ARGS = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--disable-sync', '--no-first-run', '--disable-quic', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'];

// The page's own readers and formatters, so the test compares what the page shows with what
// the service answered, through the same field names.
const model = await import(pathToFileURL(join(SOURCE, 'web/js/model.js')));
const format = await import(pathToFileURL(join(SOURCE, 'web/js/format.js')));

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function freePort() {
  return new Promise((res, rej) => {
    const srv = createServer();
    srv.once('error', rej);
    srv.listen(0, '127.0.0.1', () => {
      const { port } = srv.address();
      srv.close(() => res(port));
    });
  });
}

const ctx = { server: null, exited: null, base: '', browser: null, page: null, job: null, runId: null, secondRunId: null, tmp: '', pageErrors: [], log: '' };

async function api(method, path, body) {
  const r = await fetch(`${ctx.base}${path}`, {
    method, headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = text; }
  return { status: r.status, headers: r.headers, json };
}

async function waitFor(what, check, timeoutMs, intervalMs = 500) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeoutMs) {
    if (ctx.exited) throw new Error(`rockdem serve exited (${ctx.exited}) while waiting for ${what}; see ${join(OUT, 'serve.log')}`);
    try {
      last = await check();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await sleep(intervalMs);
  }
  throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what} (last: ${last instanceof Error ? last.message : JSON.stringify(last)})`);
}

before(async () => {
  mkdirSync(OUT, { recursive: true });
  assert.ok(existsSync(BINARY), `no rockdem binary at ${BINARY}`);
  const help = spawnSync(BINARY, ['--help'], { encoding: 'utf8' });
  assert.match(`${help.stdout}${help.stderr}`, /^\s+serve\s/m, `${BINARY} has no serve command`);
  assert.ok(existsSync(CHROMIUM), `no Chromium at ${CHROMIUM} (deploy/setup.sh installs Debian's chromium)`);

  ctx.tmp = mkdtempSync(join(tmpdir(), 'rockdem-web-'));
  const port = await freePort();
  ctx.base = `http://127.0.0.1:${port}`;
  const log = createWriteStream(join(OUT, 'serve.log'));
  ctx.server = spawn(BINARY, ['serve', '--db', join(ctx.tmp, 'rockdem.sqlite'), '--host', '127.0.0.1', '--port', String(port), '--workers', '1'],
    { cwd: ctx.tmp, stdio: ['ignore', 'pipe', 'pipe'] });
  ctx.server.stdout.pipe(log);
  ctx.server.stderr.pipe(log);
  ctx.server.stderr.on('data', (chunk) => { ctx.log += chunk; });
  ctx.server.on('exit', (code, signal) => { ctx.exited = signal ?? `code ${code}`; });
  // Never leave the service behind, also when ctest's timeout or ^C ends this process.
  process.on('exit', () => { if (!ctx.exited) ctx.server.kill('SIGKILL'); });
  for (const sig of ['SIGTERM', 'SIGINT']) process.on(sig, () => process.exit(1));
  await waitFor('GET /healthz → 200', async () => (await fetch(`${ctx.base}/healthz`)).status === 200, 30_000, 200);
  if (EXPECT_PAGE_FROM) {
    await waitFor('the service to name its page directory', async () => /page from |no web page found/.test(ctx.log), 10_000, 100);
    assert.ok(ctx.log.includes(`page from ${resolve(EXPECT_PAGE_FROM)}`), `rockdem serve must serve the page from ${EXPECT_PAGE_FROM}: ${ctx.log}`);
  }

  const require = createRequire(join(SOURCE, 'web/package.json'));
  ctx.chromium = require('playwright-core').chromium;
  ctx.browser = await ctx.chromium.launchPersistentContext(join(ctx.tmp, 'chromium-profile'), {
    executablePath: CHROMIUM, headless: true, viewport: { width: 1360, height: 900 }, acceptDownloads: true, args: CHROMIUM_ARGS,
  });
  ctx.page = await ctx.browser.newPage();
  ctx.page.on('pageerror', (e) => ctx.pageErrors.push(e.message));
});

after(async () => {
  await ctx.browser?.close().catch(() => {});
  if (ctx.server && !ctx.exited) {
    ctx.server.kill('SIGTERM');
    for (let i = 0; i < 50 && !ctx.exited; i++) await sleep(100);
    if (!ctx.exited) ctx.server.kill('SIGKILL');
  }
  if (ctx.tmp) rmSync(ctx.tmp, { recursive: true, force: true });
});

test('the service serves the page and the uPlot copied at build time', async () => {
  const index = await fetch(`${ctx.base}/`);
  assert.equal(index.status, 200, 'GET /');
  assert.match(await index.text(), /<main id="view"/, 'GET / is web/index.html');
  const uplot = await fetch(`${ctx.base}/vendor/uplot/uPlot.esm.js`);
  assert.equal(uplot.status, 200, 'GET /vendor/uplot/uPlot.esm.js (copied from web/node_modules/uplot/dist by the build)');
  assert.match(uplot.headers.get('content-type') ?? '', /javascript/, 'ES modules need a JavaScript content type');
  for (const file of ['three.module.js', 'three.core.js']) {
    const three = await fetch(`${ctx.base}/vendor/three/${file}`, { headers: { 'Accept-Encoding': 'gzip, deflate, br' } });
    assert.equal(three.status, 200, `GET /vendor/three/${file} (web/node_modules/three/build)`);
    assert.match(three.headers.get('content-type') ?? '', /javascript/);
    // Served as stored: compressing megabytes at brotli's top quality stalls the page for seconds.
    assert.equal(three.headers.get('content-encoding'), null, `GET /vendor/three/${file} is not compressed`);
  }
});

test('a small run submitted through POST /jobs succeeds', async () => {
  const answer = await api('POST', '/jobs', SMALL_RUN);
  assert.equal(answer.status, 202, `POST /jobs: ${JSON.stringify(answer.json)}`);
  ctx.job = model.jobFields.id(answer.json);
  ctx.runId = model.jobFields.runId(answer.json);
  assert.ok(ctx.job !== undefined && ctx.runId !== undefined, `POST /jobs answer: ${JSON.stringify(answer.json)}`);
  const final = await waitFor(`job ${ctx.job} to finish`, async () => {
    const j = (await api('GET', `/jobs/${ctx.job}`)).json;
    return ['succeeded', 'failed', 'cancelled'].includes(model.jobFields.state(j)) ? j : null;
  }, RUN_TIMEOUT_MS, 1000);
  assert.equal(model.jobFields.state(final), 'succeeded', `job ${ctx.job}: ${JSON.stringify(final)}`);
  // The compare view's second run queues behind it now and runs while the page is tested.
  const second = await api('POST', '/jobs', SECOND_RUN);
  assert.equal(second.status, 202, `POST /jobs: ${JSON.stringify(second.json)}`);
  ctx.secondJob = model.jobFields.id(second.json);
  ctx.secondRunId = model.jobFields.runId(second.json);
  // An ensemble of two more seeds queues behind them for the ensemble view.
  const { seed: _seed, ...memberConfig } = SMALL_RUN;
  const ensemble = await api('POST', '/ensembles', { config: memberConfig, seeds: [5, 6] });
  assert.equal(ensemble.status, 202, `POST /ensembles: ${JSON.stringify(ensemble.json)}`);
  ctx.ensemble = ensemble.json;
  // A tab on the ensemble while its members wait behind the second run (one worker): it shows
  // them queued, stays open, and its own polling must turn them to succeeded (checked below).
  ctx.ensemblePage = await ctx.browser.newPage();
  ctx.ensemblePage.on('pageerror', (e) => ctx.pageErrors.push(e.message));
  await ctx.ensemblePage.goto(`${ctx.base}/#/ensembles/${ctx.ensemble.id}`);
  await ctx.ensemblePage.locator('#ensemble-members tbody tr').first().waitFor({ timeout: 15_000 });
  const early = await ctx.ensemblePage.locator('#ensemble-members td.member-state').allTextContents();
  assert.equal(early.length, 2);
  for (const st of early) assert.match(st, /^(queued|running)$/, `the members wait: ${early}`);
  assert.match(await ctx.ensemblePage.locator('#ens-plot-size').textContent(), /Waiting for a finished member/);
  await ctx.ensemblePage.screenshot({ path: join(OUT, 'ensemble-queued.png'), fullPage: true });
  // The other tests' tab in front again: a hidden tab gets no animation frames to draw in.
  await ctx.page.bringToFront();
});

test('the runs list shows the run with its figures, linked to its detail', async () => {
  const { page } = ctx;
  const run = (await api('GET', `/runs/${ctx.runId}`)).json;
  await page.goto(`${ctx.base}/#/runs`);
  const row = page.locator(`#runs-table tr[data-run="${ctx.runId}"]`);
  await row.waitFor({ timeout: 15_000 });
  const cells = await row.locator('td').allTextContents();
  assert.equal(cells[0], `#${ctx.runId}`);
  assert.equal(cells[1], model.runFields.kind(run));
  assert.equal(cells[3], format.int(model.runFields.particles(run)), 'particles N as GET /runs/<id> says');
  assert.equal(cells[9], format.int(model.runFields.breaks(run)), 'break events as GET /runs/<id> says');
  assert.equal(cells[10], format.int(model.runFields.bursts(run)), 'bursts as GET /runs/<id> says');
  // The figures are there to read under the names the page knows (web/README.md), not "—".
  for (const f of ['particles', 'beams', 'porosity', 'meanContacts', 'peakStress', 'peakStrain', 'bursts']) {
    assert.ok(Number.isFinite(model.runFields[f](run)), `the page finds ${f} in GET /runs/${ctx.runId}: ${JSON.stringify(run)}`);
  }
  assert.ok(model.runFields.breaks(run) > 0, `the small run broke no beam: ${JSON.stringify(run)}`);
  assert.equal(await page.locator('.error-box').count(), 0, await page.locator('.error-box').allTextContents().then(String));
  // Sorting by particle count flips its direction on a second click.
  const th = page.locator('th:has(button[data-sort="particles"])');
  await th.locator('button').click();
  assert.equal(await th.getAttribute('aria-sort'), 'descending');
  await th.locator('button').click();
  assert.equal(await th.getAttribute('aria-sort'), 'ascending');
  await page.screenshot({ path: join(OUT, 'runs-list.png'), fullPage: true });
  await row.locator('a.run-link').click();
  await page.waitForURL(new RegExp(`#/runs/${ctx.runId}$`));
});

// Pixels of one colour inside a plot's drawing area (uPlot's bbox, axes and labels excluded):
// the series really was drawn, not just the frame.
async function pixelsOfColour(page, plotId, hex) {
  return page.evaluate(([id, colour]) => {
    const container = document.getElementById(id);
    const u = container?.__uplot;
    const canvas = container?.querySelector('canvas');
    if (!u || !canvas) return -1;
    const want = [1, 3, 5].map((k) => parseInt(colour.slice(k, k + 2), 16));
    const { left, top, width, height } = u.bbox;
    const { data } = canvas.getContext('2d').getImageData(Math.round(left), Math.round(top), Math.round(width), Math.round(height));
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] > 200 && Math.abs(data[i] - want[0]) < 40 && Math.abs(data[i + 1] - want[1]) < 40 && Math.abs(data[i + 2] - want[2]) < 40) n++;
    }
    return n;
  }, [plotId, hex]);
}

test('the run detail draws σ(ε) with the bursts, the densities with their fits, and ⟨E⟩, ⟨T⟩ against Δ', async () => {
  const { page } = ctx;
  const { COLORS: colours } = await import(pathToFileURL(join(SOURCE, 'web/js/colors.js')));
  const plots = ['curve', 'size', 'energy', 'duration', 'waiting', 'scaling'];
  await page.waitForFunction((ids) => ids.every((id) => ['drawn', 'empty'].includes(document.getElementById(`plot-${id}`)?.dataset.state)),
    plots, { timeout: 30_000 });
  await page.waitForTimeout(300);  // the fit tables fill in the same pass; let layout settle for the screenshot
  await page.screenshot({ path: join(OUT, 'run-detail.png'), fullPage: true });
  const errors = await page.locator('.error-box').allTextContents();
  assert.deepEqual(errors, [], 'no endpoint of the run failed');
  // The summary says how the run kept time, from GET /runs/<id> "time" (literal time, constant driving here).
  const timeItem = page.locator('.summary-item', { has: page.locator('.summary-label', { hasText: 'time keeping' }) });
  assert.equal(await timeItem.locator('.summary-value').textContent(), 'literal time, constant driving');

  const states = await page.evaluate((ids) => Object.fromEntries(ids.map((id) => {
    const p = document.getElementById(`plot-${id}`);
    return [id, { state: p.dataset.state, points: Number(p.dataset.points) }];
  })), plots);
  const curve = (await api('GET', `/runs/${ctx.runId}/curve`)).json;
  const curvePoints = Array.isArray(curve) ? curve.length : (curve.points ?? []).length;
  assert.ok(curvePoints > 0, 'GET /runs/<id>/curve has points');
  assert.equal(states.curve.state, 'drawn', JSON.stringify(states));
  assert.ok(states.curve.points >= curvePoints, `σ(ε) drew ${states.curve.points} points, the curve has ${curvePoints}`);
  assert.ok(await pixelsOfColour(page, 'plot-curve', colours.stress) > 200, 'the σ(ε) line is on the canvas');
  assert.ok(await pixelsOfColour(page, 'plot-curve', colours.burst) > 5, 'burst bars are on the canvas');
  assert.equal(states.size.state, 'drawn', JSON.stringify(states));
  assert.ok(await pixelsOfColour(page, 'plot-size', colours.pre) > 20, 'p(Δ) pre-peak points are on the canvas');
  for (const id of plots) assert.ok(states[id].state === 'drawn' || states[id].state === 'empty', `${id}: ${states[id].state}`);
  assert.ok(plots.filter((id) => states[id].state === 'drawn').length >= 4, `most figures drawn: ${JSON.stringify(states)}`);

  // The exponents beside the fits are the service's.
  const pre = (await api('GET', `/runs/${ctx.runId}/stats?phase=pre`)).json;
  const sizeFit = model.fitOf(model.statsQuantity(pre, 'pre', model.QUANTITIES[0]));
  if (sizeFit) {
    const shown = await page.locator('#fig-size table.fit-table tbody tr').first().locator('td.exponent').textContent();
    if (sizeFit.reliable) {
      assert.equal(shown, format.withError(sizeFit.exponent, sizeFit.exponentErr), 'τ shown as GET /stats?phase=pre says');
    } else {
      // The service flags the fit unreliable: the page keeps its number out and says why.
      assert.ok(sizeFit.unreliable.length > 0, 'an unreliable fit names its reasons');
      assert.equal(shown, 'unreliable', 'an unreliable τ is not shown as a number');
      const note = await page.locator('#fig-size table.fit-table tfoot').first().textContent();
      assert.ok(note.includes(sizeFit.unreliable[0]), `the page gives the reason: ${note}`);
    }
  }
  assert.deepEqual(ctx.pageErrors, [], 'no uncaught errors in the page');
});

test('the run detail draws b along the loading, the stacked Omori rates and the failure forecast', async () => {
  const { page } = ctx;
  const plots = ['bvalue', 'omori', 'ffm'];
  await page.waitForFunction((ids) => ids.every((id) => ['drawn', 'empty'].includes(document.getElementById(`plot-${id}`)?.dataset.state)),
    plots, { timeout: 30_000 });
  const a = (await api('GET', `/runs/${ctx.runId}/precursors`)).json;
  const fr = a.forecast.runs[0];
  const ffm = await page.evaluate(() => ({ ...document.getElementById('plot-ffm').dataset }));
  const made = fr.forecasts.filter((f) => Number.isFinite(f.failure)).length;
  if (fr.points.length) assert.equal(Number(ffm.points), fr.points.length + made, 'the inverse rates and forecasts of GET /precursors');
  const mc = await page.locator('#precursor-summary tbody td').first().textContent();
  assert.equal(mc, format.num(a.completeness.mc, 3), 'Mc as the service computed it');
  await page.locator('#precursors').screenshot({ path: join(OUT, 'precursors.png') });
  assert.deepEqual(ctx.pageErrors, [], 'no uncaught errors in the page');
});

// What a table cell shows for a fit (web/js/fit_display.js): the numbers, or "unreliable".
function exponentText(fit) {
  if (!fit) return '—';
  return fit.reliable ? format.withError(fit.exponent, fit.exponentErr) : 'unreliable';
}

// Every break event of a run, read from the API in pages.
async function allEvents(runId) {
  const out = [];
  let after = 0;
  for (;;) {
    const page = (await api('GET', `/runs/${runId}/events?after=${after}&limit=100000`)).json;
    out.push(...page.events);
    if (page.next_after === null) return out;
    after = page.next_after;
  }
}

async function setSlider(page, value) {
  await page.locator('#cascade-slider').fill(String(value));
  // Each change renders on the next animation frame; pointPixels renders again before reading.
  return page.evaluate(() => ({ pixels: document.getElementById('cascade').__cascade.pointPixels(),
    drawn: Number(document.getElementById('cascade').dataset.drawn) }));
}

test('the 3D view draws the break events, more of them at a later strain, and the σ(ε) cursor follows its slider', async () => {
  const { page } = ctx;
  const { COLORS: colours } = await import(pathToFileURL(join(SOURCE, 'web/js/colors.js')));
  const cascade = page.locator('#cascade');
  const events = await allEvents(ctx.runId);
  // The view streams the events in pages; a page size of a third of the run's events (the
  // run page's events_page parameter) makes it read this small run in several requests.
  const pageSize = Math.max(1, Math.ceil(events.length / 3));
  const eventRequests = [];
  const onRequest = (r) => { if (new URL(r.url()).pathname === `/runs/${ctx.runId}/events`) eventRequests.push(new URL(r.url()).searchParams); };
  page.on('request', onRequest);
  await page.goto(`${ctx.base}/#/runs/${ctx.runId}?events_page=${pageSize}`);
  await page.waitForFunction(() => ['drawn', 'empty', 'error', 'nowebgl'].includes(document.getElementById('cascade')?.dataset.state),
    null, { timeout: 60_000 });
  page.off('request', onRequest);
  assert.equal(await cascade.getAttribute('data-state'), 'drawn', await page.locator('#fig-cascade').textContent());
  assert.equal(Number(await cascade.getAttribute('data-loaded')), events.length, 'the view read every event of GET /runs/<id>/events');
  // The last page is the first one shorter than the page size (an empty one if the count divides).
  assert.equal(eventRequests.length, Math.floor(events.length / pageSize) + 1,
    `pages of ${pageSize} for ${events.length} events: ${eventRequests.map(String).join(' | ')}`);
  assert.ok(eventRequests.length > 1, 'more than one page');
  assert.ok(eventRequests.every((q) => Number(q.get('limit')) === pageSize), 'every request asks for the chosen page size');
  await page.waitForFunction(() => document.getElementById('plot-curve')?.dataset.state === 'drawn', null, { timeout: 30_000 });
  const strains = events.map((e) => e.strain).sort((a, b) => a - b);
  assert.ok(strains.length >= 10, `the small run has ${strains.length} break events`);

  const none = await setSlider(page, 0);
  assert.equal(none.drawn, strains.filter((e) => e <= 0).length);
  assert.ok(none.pixels < 10, `no points before the first break: ${none.pixels} coloured pixels`);
  const early = strains[Math.floor(strains.length / 4)];
  const some = await setSlider(page, early);
  assert.equal(some.drawn, strains.filter((e) => e <= early).length, 'events drawn = events with strain ≤ the slider');
  assert.ok(some.pixels > 30, `points appear at ε = ${early}: ${some.pixels} coloured pixels`);
  assert.equal(Number(await page.locator('#plot-curve').getAttribute('data-cursor')), early, 'the σ(ε) cursor is at the slider’s strain');
  assert.ok(await pixelsOfColour(page, 'plot-curve', colours.cursor) > 20, 'the cursor line is on the σ(ε) canvas');
  await page.locator('#fig-cascade').screenshot({ path: join(OUT, 'cascade-3d-early.png') });
  const late = strains[strains.length - 1];
  const all = await setSlider(page, late);
  assert.equal(all.drawn, strains.length);
  assert.ok(all.pixels > some.pixels, `more points at the last break (ε = ${late}): ${all.pixels} vs ${some.pixels} pixels`);
  await page.locator('#fig-cascade').screenshot({ path: join(OUT, 'cascade-3d.png') });

  // Orbit, zoom, pan and reset, read back from the drawing buffer (a digest of its pixels) and
  // from the camera: each gesture changes the picture, reset brings back the same one.
  const canvas = page.locator('#cascade-canvas');
  const box = await canvas.boundingBox();
  const cx = box.x + box.width / 2;
  const cy = box.y + box.height / 2;
  const look = () => page.evaluate(() => {
    const c = document.getElementById('cascade').__cascade;
    return { digest: c.digest(), ...c.view() };
  });
  const home = await look();
  const resetBack = async (what, changed) => {
    await page.click('#cascade-reset');
    const back = await look();
    assert.equal(back.digest, home.digest, `reset after ${what} restores the first picture (${what}: ${changed.digest}, first: ${home.digest})`);
    assert.deepEqual([back.position, back.target, back.distance], [home.position, home.target, home.distance], `reset after ${what} restores the camera`);
  };
  const drag = async (dx, dy) => {
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + dx, cy + dy, { steps: 6 });
    await page.mouse.up();
  };

  await drag(180, 40);
  const turned = await look();
  assert.notEqual(turned.digest, home.digest, 'a drag turns the picture');
  assert.notDeepEqual(turned.position, home.position, 'a drag moves the camera');
  assert.deepEqual([turned.target, turned.distance], [home.target, home.distance], 'a drag turns about the target at the same distance');
  await resetBack('the drag', turned);

  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, 400);  // away from the sample
  await page.waitForFunction((d) => document.getElementById('cascade').__cascade.view().distance !== d, home.distance, { timeout: 5_000 });
  const zoomed = await look();
  assert.ok(zoomed.distance > home.distance * 1.5, `the wheel zooms out: distance ${zoomed.distance} from ${home.distance}`);
  assert.notEqual(zoomed.digest, home.digest, 'zooming changes the picture');
  assert.deepEqual(zoomed.target, home.target, 'zooming keeps the target');
  await resetBack('the zoom', zoomed);

  await page.keyboard.down('Shift');
  await drag(-120, 60);
  await page.keyboard.up('Shift');
  const panned = await look();
  assert.notDeepEqual(panned.target, home.target, 'a shift-drag moves the target');
  assert.equal(panned.distance, home.distance, 'panning keeps the distance');
  assert.notEqual(panned.digest, home.digest, 'panning changes the picture');
  await resetBack('the pan', panned);

  // Colour by burst and by phase keep every point drawn.
  for (const mode of ['burst', 'phase']) {
    await page.selectOption('#cascade-colour', mode);
    const px = await page.evaluate(() => document.getElementById('cascade').__cascade.pointPixels());
    assert.ok(px > some.pixels, `colour by ${mode}: ${px} coloured pixels`);
  }
  await page.selectOption('#cascade-colour', 'strain');

  // Play grows the cloud from the start, and the cursor moves with it.
  await setSlider(page, 0);
  await page.click('#cascade-play');
  await page.waitForFunction(() => Number(document.getElementById('cascade').dataset.drawn) > 0, null, { timeout: 15_000 });
  await page.click('#cascade-play');  // pause
  const limit = Number(await cascade.getAttribute('data-limit'));
  assert.ok(limit > 0 && Number(await page.locator('#plot-curve').getAttribute('data-cursor')) === limit, `played to ε = ${limit}`);
  assert.deepEqual(ctx.pageErrors, [], 'no uncaught errors in the page');
});

test('the run’s downloads: events and bursts as CSV, stats as JSON, the ParaView files as a tar', async () => {
  const { page } = ctx;
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-events-csv')]);
  assert.equal(download.suggestedFilename(), `run-${ctx.runId}-events.csv`);
  const { readFileSync } = await import('node:fs');
  const csv = readFileSync(await download.path(), 'utf8').trim().split('\n');
  const events = await allEvents(ctx.runId);
  assert.equal(csv.length, events.length + 1, 'a header and one row per break event');
  assert.equal(csv[0], 'seq,t,beam_id,i,j,x,y,z,energy,axial_strain,stretch_term,bend_term,mode,clamped,strain');
  assert.equal(Number(csv.at(-1).split(',')[0]), events.at(-1).seq);

  const hrefs = await page.locator('#downloads a.download').evaluateAll((as) => as.map((a) => [a.textContent, a.getAttribute('href')]));
  const byText = Object.fromEntries(hrefs);
  const bursts = await fetch(`${ctx.base}/${byText['burst catalogue (CSV)']}`);
  assert.match(bursts.headers.get('content-type'), /^text\/csv/);
  const burstRows = (await bursts.text()).trim().split('\n');
  assert.equal(burstRows.length - 1, model.runFields.bursts((await api('GET', `/runs/${ctx.runId}`)).json), 'one CSV row per burst');
  const stats = await fetch(`${ctx.base}/${byText.pre}`);
  assert.equal(stats.status, 200);
  assert.ok(model.statsQuantity(await stats.json(), 'pre', model.QUANTITIES[0]), 'the pre-peak stats download holds p(Δ)');
  const tar = await fetch(`${ctx.base}/${byText['ParaView files (tar)']}`);
  assert.equal(tar.status, 200);
  assert.equal(tar.headers.get('content-type'), 'application/x-tar');
  const bytes = Buffer.from(await tar.arrayBuffer());
  assert.equal(bytes.subarray(0, 100).toString('latin1').replace(/\0.*$/s, ''), `run-${ctx.runId}-paraview/sample.vtu`);
  await page.locator('#downloads').screenshot({ path: join(OUT, 'downloads.png') });
});

test('two runs side by side: σ(ε) and the densities overlaid in their colours, with a table of their exponents', async () => {
  const { page } = ctx;
  const { RUN_COLORS } = await import(pathToFileURL(join(SOURCE, 'web/js/colors.js')));
  const final = await waitFor(`job ${ctx.secondJob} to finish`, async () => {
    const j = (await api('GET', `/jobs/${ctx.secondJob}`)).json;
    return ['succeeded', 'failed', 'cancelled'].includes(model.jobFields.state(j)) ? j : null;
  }, RUN_TIMEOUT_MS, 1000);
  assert.equal(model.jobFields.state(final), 'succeeded', JSON.stringify(final));
  await page.goto(`${ctx.base}/#/runs`);
  for (const id of [ctx.runId, ctx.secondRunId]) {
    await page.locator(`#runs-table tr[data-run="${id}"] input.pick-run`).check();
  }
  await page.click('#compare-selected');
  await page.waitForURL(/#\/compare\?runs=/);
  const plots = ['curve', ...model.QUANTITIES.map((q) => q.key)];
  await page.waitForFunction((ids) => ids.every((id) => ['drawn', 'empty'].includes(document.getElementById(`cmp-plot-${id}`)?.dataset.state))
    && document.getElementById('compare-table')?.dataset.state === 'drawn', plots, { timeout: 30_000 });
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(OUT, 'compare.png'), fullPage: true });
  assert.deepEqual(await page.locator('.error-box').allTextContents(), [], 'no endpoint failed');
  for (const [k, id] of [ctx.runId, ctx.secondRunId].entries()) {
    assert.ok(await pixelsOfColour(page, 'cmp-plot-curve', RUN_COLORS[k]) > 100, `run ${id}'s σ(ε) is on the overlay`);
    for (const q of model.QUANTITIES) {
      const px = await pixelsOfColour(page, `cmp-plot-${q.key}`, RUN_COLORS[k]);
      assert.ok(px > 10, `run ${id}'s p(${q.symbol}) is on the overlay: ${px} pixels`);
    }
    // Every exponent column as the run's own stats answer says, unreliable fits as such.
    const pre = (await api('GET', `/runs/${id}/stats?phase=pre`)).json;
    const row = page.locator(`#compare-exponents tr[data-run="${id}"]`);
    for (const q of model.QUANTITIES) {
      const fit = model.fitOf(model.statsQuantity(pre, 'pre', q));
      assert.equal(await row.locator(`td.exponent[data-quantity="${q.key}"]`).textContent(), exponentText(fit), `${q.exponent} of run ${id}`);
    }
    for (const sc of model.SCALINGS) {
      const fit = model.scalingOf(pre, 'pre', sc);
      assert.equal(await row.locator(`td.scaling[data-quantity="${sc.key}"]`).textContent(),
        fit && Number.isFinite(fit.exponent) ? format.withError(fit.exponent, fit.exponentErr) : '—', `${sc.exponent} of run ${id}`);
    }
  }
  assert.equal(await page.locator('#compare-exponents tbody tr').count(), 2);
  // Both runs have the same N: the collapse panel says why there is none (the service's 422).
  await page.waitForFunction(() => document.getElementById('cmp-plot-scaling')?.dataset.state === 'empty', null, { timeout: 30_000 });
  assert.match(await page.locator('#cmp-plot-scaling').textContent(), /at least two different N/);
});

// The spread table for one phase, row by row, against each member's own stats answer: mean,
// sd, n and the values of the members' reliable fits, the unreliable ones counted apart.
async function checkSpread(page, id, runs, phase) {
  const stats = (await api('GET', `/ensembles/${id}/stats?phase=${phase}`)).json;
  assert.deepEqual(stats.runs, runs);
  const members = await Promise.all(runs.map(async (r) => (await api('GET', `/runs/${r}/stats?phase=${phase}&tc=${stats.tc}`)).json));
  const meanSd = (v) => {
    const mean = v.length ? v.reduce((a, b) => a + b, 0) / v.length : NaN;
    const sd = v.length >= 2 ? Math.sqrt(v.reduce((a, b) => a + (b - mean) ** 2, 0) / (v.length - 1)) : NaN;
    return [Number.isFinite(mean) ? format.num(mean, 3) : '—', Number.isFinite(sd) ? format.num(sd, 3) : '—'];
  };
  let excludedSomewhere = 0;
  for (const q of model.QUANTITIES) {
    const fits = members.map((m) => model.fitOf(model.statsQuantity(m, phase, q))).filter(Boolean);
    const kept = fits.filter((f) => f.reliable).map((f) => f.exponent);
    excludedSomewhere += fits.length - kept.length;
    const row = page.locator(`#ensemble-spread tr[data-quantity="${q.key}"]`);
    const [mean, sd] = meanSd(kept);
    const cells = {
      pooled: exponentText(model.fitOf(model.statsQuantity(stats.pooled, phase, q))),
      'member-mean': mean, 'member-sd': sd, 'member-n': String(kept.length), 'member-excluded': String(fits.length - kept.length),
      'member-values': kept.map((t) => format.num(t, 3)).join(', '),
    };
    for (const [cls, want] of Object.entries(cells)) {
      assert.equal(await row.locator(`td.${cls}`).textContent(), want, `${phase}: ${q.exponent} ${cls}`);
    }
  }
  for (const sc of model.SCALINGS) {
    const values = members.map((m) => model.scalingOf(m, phase, sc)?.exponent).filter(Number.isFinite);
    const pooled = model.scalingOf(stats.pooled, phase, sc);
    const row = page.locator(`#ensemble-spread tr[data-quantity="${sc.key}"]`);
    const [mean, sd] = meanSd(values);
    assert.equal(await row.locator('td.pooled').textContent(), pooled && Number.isFinite(pooled.exponent) ? format.withError(pooled.exponent, pooled.exponentErr) : '—', `${phase}: pooled ${sc.exponent}`);
    assert.equal(await row.locator('td.member-mean').textContent(), mean, `${phase}: ${sc.exponent} mean`);
    assert.equal(await row.locator('td.member-sd').textContent(), sd, `${phase}: ${sc.exponent} sd`);
    assert.equal(await row.locator('td.member-n').textContent(), String(values.length));
  }
  return { stats, excludedSomewhere };
}

test('an ensemble: its members and states, the pooled densities over the members’ own, and the spread of the members’ reliable exponents', async () => {
  const { page } = ctx;
  const { RUN_COLORS, POOLED, tint } = await import(pathToFileURL(join(SOURCE, 'web/js/colors.js')));
  const id = ctx.ensemble.id;
  // The tab opened while the members were queued turns them to succeeded by its own polling.
  const tab = ctx.ensemblePage;
  await tab.bringToFront();
  await tab.waitForFunction(() => {
    const states = [...document.querySelectorAll('#ensemble-members tbody tr')].map((tr) => tr.dataset.state);
    return states.length === 2 && states.every((s) => s === 'succeeded') && document.getElementById('ensemble-spread-slot')?.dataset.state === 'drawn';
  }, null, { timeout: 2 * RUN_TIMEOUT_MS, polling: 500 });
  assert.deepEqual(await tab.locator('#ensemble-members td.member-state').allTextContents(), ['succeeded', 'succeeded']);
  await tab.close();
  await page.bringToFront();
  const done = (await api('GET', `/ensembles/${id}`)).json;
  assert.deepEqual(done.members.map((m) => m.state), ['succeeded', 'succeeded'], JSON.stringify(done));
  const runs = done.members.map((m) => m.run_id);

  await page.goto(`${ctx.base}/#/ensembles`);
  const listRow = page.locator(`#ensembles-table tr[data-ensemble="${id}"]`);
  await listRow.waitFor({ timeout: 15_000 });
  assert.equal((await listRow.locator('td').allTextContents())[4], '2 succeeded');
  await page.screenshot({ path: join(OUT, 'ensembles-list.png'), fullPage: true });
  await listRow.locator('a').click();
  await page.waitForURL(new RegExp(`#/ensembles/${id}$`));
  const plotsDrawn = () => page.waitForFunction(() => document.getElementById('ensemble-spread-slot')?.dataset.state === 'drawn'
    && ['size', 'energy', 'duration', 'waiting'].every((q) => ['drawn', 'empty'].includes(document.getElementById(`ens-plot-${q}`)?.dataset.state)),
  null, { timeout: 60_000 });
  await plotsDrawn();
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(OUT, 'ensemble.png'), fullPage: true });
  assert.deepEqual(await page.locator('.error-box').allTextContents(), [], 'no endpoint failed');
  // Members: one row each, with its state and a link to its run.
  assert.equal(await page.locator('#ensemble-members tbody tr').count(), 2);
  for (const [k, m] of done.members.entries()) {
    const row = page.locator(`#ensemble-members tr[data-index="${m.index}"]`);
    assert.equal(await row.locator('td.member-state').textContent(), 'succeeded');
    assert.equal(await row.locator('td.member-run a').getAttribute('href'), `#/runs/${runs[k]}`);
  }
  const { stats, excludedSomewhere } = await checkSpread(page, id, runs, 'all');
  // The default small members give unreliable fits (short tails), so the exclusion is exercised.
  if (!process.env.ROCKDEM_WEB_TEST_CONFIG) assert.ok(excludedSomewhere > 0, 'some member fit is unreliable and left out');
  // Each pooled plot: the pooled points and fit in their own colours, each member's density in
  // its swatch colour (tinted) behind them.
  for (const q of model.QUANTITIES) {
    const plot = `ens-plot-${q.key}`;
    assert.equal(await page.locator(`#${plot}`).getAttribute('data-state'), 'drawn', plot);
    assert.equal(await page.locator(`#${plot}`).getAttribute('data-members'), '2', `${plot} draws both members`);
    assert.ok(await pixelsOfColour(page, plot, POOLED.points) > 10, `${plot}: the pooled points`);
    if (model.fitOf(model.statsQuantity(stats.pooled, 'all', q))) assert.ok(await pixelsOfColour(page, plot, POOLED.fit) > 10, `${plot}: the pooled fit`);
    for (const k of [0, 1]) {
      const px = await pixelsOfColour(page, plot, tint(RUN_COLORS[k]));
      assert.ok(px > 10, `${plot}: member #${k}'s density in its colour: ${px} pixels`);
    }
  }
  for (const c of [POOLED.points, POOLED.fit]) {
    for (const m of RUN_COLORS) {
      const d = [1, 3, 5].map((i) => Math.abs(parseInt(c.slice(i, i + 2), 16) - parseInt(m.slice(i, i + 2), 16)));
      assert.ok(Math.max(...d) >= 40, `the pooled colour ${c} is told apart from member colour ${m}`);
    }
  }
  const pooledBursts = stats.pooled.runs.reduce((n, r) => n + r.bursts, 0);
  const singles = await Promise.all(runs.map(async (r) => (await api('GET', `/runs/${r}`)).json.bursts));
  assert.equal(pooledBursts, singles[0] + singles[1], 'the pooled bursts are both members’ bursts');

  // The phase selector: pre-peak bursts only, in the address and in every figure of the table.
  await page.selectOption('#ensemble-phase', 'pre');
  await page.waitForURL(new RegExp(`#/ensembles/${id}\\?phase=pre$`));
  await plotsDrawn();
  await checkSpread(page, id, runs, 'pre');
  assert.deepEqual(ctx.pageErrors, [], 'no uncaught errors in the page');
});

test('the job form shows the service’s validation error beside the field, submits, and its job is cancelled from the page', async () => {
  const { page } = ctx;
  await page.goto(`${ctx.base}/#/new`);
  await page.fill('#f-sample-particles', '-300');
  await page.click('#job-submit');
  const fieldError = page.locator('#f-sample-particles-error');
  await page.waitForFunction(() => document.querySelector('#f-sample-particles-error')?.textContent.trim() !== '', null, { timeout: 10_000 });
  assert.ok((await fieldError.textContent()).trim().length > 0);
  assert.equal(await page.getAttribute('#f-sample-particles', 'aria-invalid'), 'true');
  assert.match(await page.locator('#form-errors').textContent(), /422/);
  await page.screenshot({ path: join(OUT, 'job-form-error.png'), fullPage: true });

  // A valid submission: a sample large enough (N = 2000) that its job is still queued or
  // running while the page shows its progress, and is then cancelled from the page.
  await page.fill('#f-sample-particles', '2000');
  // The form offers the presets and the main knobs; choosing the literal reading's driving on
  // top of the default preset reaches the service as those fields.
  await page.selectOption('#f-preset', 'kun2014');
  await page.selectOption('#f-loading-driving', 'constant');
  assert.match(await page.locator('#job-preview').textContent(), /"preset": "kun2014"[\s\S]*"driving": "constant"/);
  await page.selectOption('#f-loading-driving', '');
  await page.click('#job-submit');
  await page.waitForURL(/#\/runs\/[^/]+$/, { timeout: 10_000 });
  const newRun = decodeURIComponent(new URL(page.url()).hash.split('/').pop());
  assert.notEqual(newRun, String(ctx.runId), 'a new run');
  const all = (await api('GET', '/jobs')).json;
  const job = model.latestJobByRun(Array.isArray(all) ? all : all.jobs ?? all.items ?? []).get(newRun);
  assert.ok(job, `GET /jobs lists a job for run ${newRun}`);
  const jobId = model.jobFields.id(job);
  const jobState = async () => model.jobFields.state((await api('GET', `/jobs/${jobId}`)).json);
  // Queued expanded: the default is the reproduction (physical time, adiabatic driving).
  const queued = (await api('GET', `/jobs/${jobId}`)).json.config;
  assert.equal(queued.loading.time_mode, 'physical', 'the form’s job runs in physical time');
  assert.equal(queued.loading.driving, 'adiabatic', 'the form’s job is driven adiabatically');
  assert.equal(queued.sample.particles, 2000);
  assert.ok(['queued', 'running'].includes(await jobState()), 'the N = 2000 job is still active');

  await page.goto(`${ctx.base}/#/runs`);
  const row = page.locator(`#runs-table tr[data-run="${newRun}"]`);
  await row.locator('[role="progressbar"]').waitFor({ timeout: 10_000 });
  assert.match(await row.locator('.progress-wrap').getAttribute('data-state'), /^(queued|running)$/);
  await page.screenshot({ path: join(OUT, 'runs-list-progress.png'), fullPage: true });

  await row.locator('a.run-link').click();
  const cancel = page.locator('.detail-progress button.link-button');
  await cancel.waitFor({ timeout: 10_000 });
  await page.screenshot({ path: join(OUT, 'job-submitted.png'), fullPage: true });
  await cancel.click();
  await waitFor(`job ${jobId} to stop after cancel`, async () => !['queued', 'running'].includes(await jobState()), 60_000);
  assert.equal(await jobState(), 'cancelled', 'the page cancelled the job');
  await page.waitForFunction(() => document.querySelector('.panel-head .badge')?.textContent !== 'running'
    && document.querySelector('.panel-head .badge')?.textContent !== 'queued', null, { timeout: 10_000 });
});

test('with WebGL off the run page says so where the 3D view would be, and draws everything else', async () => {
  const browser = await ctx.chromium.launch({ executablePath: CHROMIUM, headless: true,
    args: [...CHROMIUM_ARGS, '--disable-webgl', '--disable-3d-apis'] });
  try {
    const page = await browser.newPage({ viewport: { width: 1360, height: 900 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${ctx.base}/#/runs/${ctx.runId}`);
    const message = page.locator('#cascade-nowebgl');
    await message.waitFor({ timeout: 15_000 });
    assert.match(await message.textContent(), /WebGL 2 is not available.*Everything else on this page works/s);
    await page.waitForFunction(() => ['curve', 'size', 'energy', 'duration', 'waiting', 'scaling']
      .every((id) => ['drawn', 'empty'].includes(document.getElementById(`plot-${id}`)?.dataset.state)), null, { timeout: 30_000 });
    assert.equal(await page.locator('#plot-curve').getAttribute('data-state'), 'drawn', 'σ(ε) is drawn without WebGL');
    assert.equal(await page.locator('#downloads a.download').count() > 0, true, 'the downloads are there');
    assert.deepEqual(await page.locator('.error-box').allTextContents(), []);
    assert.deepEqual(errors, [], 'no uncaught errors in the page');
    await page.screenshot({ path: join(OUT, 'cascade-nowebgl.png'), fullPage: true });
  } finally {
    await browser.close();
  }
});
