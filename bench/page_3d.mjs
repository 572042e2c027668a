// Benchmark of the page's 3D view (web/js/cascade3d.js) in headless Chromium with software
// WebGL (SwiftShader): a synthetic catalogue of N break events (default 10⁵) is stored with
// `rockdem import`, `rockdem serve` serves it, and for each of R page loads this measures
//   - the time from navigation to the first picture with points (the first page of events),
//   - the time until every event is loaded and drawn,
//   - frames per second while the camera turns, every frame waited for (gl.finish), with the
//     whole cloud and with the slider at half the catalogue's time,
//   - the time of one slider move (uniform update + one frame).
// Prints one line per load and a JSON summary (medians) on the last line.
//
//   node bench/page_3d.mjs [--binary build/service/rockdem] [--events 100000] [--loads 3] [--seconds 5]
//
// Synthetic events: uniform in a cylinder of the N = 20000 sample's size (D ≈ 38, H ≈ 88 R_min),
// times with exponential gaps, energies with a power-law tail; fixed seed.
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { cpus, loadavg, tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && process.argv[i + 1] ? process.argv[i + 1] : fallback;
}

const SOURCE = resolve(new URL('..', import.meta.url).pathname);
const BINARY = resolve(argument('binary', join(SOURCE, 'build/service/rockdem')));
const EVENTS = Number(argument('events', 100000));
const LOADS = Number(argument('loads', 3));
const SECONDS = Number(argument('seconds', 5));
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const ARGS = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--disable-sync', '--no-first-run', '--disable-quic', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'];

function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function catalogue(n) {
  const rnd = mulberry32(20140206);
  const rows = ['t,x,y,z,energy'];
  let t = 0;
  for (let k = 0; k < n; k++) {
    t += -Math.log(1 - rnd()) * 40;
    const r = 19 * Math.sqrt(rnd());
    const a = 2 * Math.PI * rnd();
    const energy = 1e-4 * Math.pow(1 - rnd(), -1 / 1.5);
    rows.push(`${t.toFixed(3)},${(r * Math.cos(a)).toFixed(4)},${(r * Math.sin(a)).toFixed(4)},${(88 * rnd()).toFixed(4)},${energy.toPrecision(6)}`);
  }
  return `${rows.join('\n')}\n`;
}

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

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const tmp = mkdtempSync(join(tmpdir(), 'rockdem-bench-page-'));
const db = join(tmp, 'bench.sqlite');
let server;
try {
  writeFileSync(join(tmp, 'events.csv'), catalogue(EVENTS));
  const imported = spawnSync(BINARY, ['import', join(tmp, 'events.csv'), '--tc', '100', '--db', db], { encoding: 'utf8' });
  assert.equal(imported.status, 0, `rockdem import: ${imported.stderr}`);
  const runId = imported.stdout.trim().split(/\s+/).pop();
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  server = spawn(BINARY, ['serve', '--db', db, '--host', '127.0.0.1', '--port', String(port), '--workers', '1'], { stdio: 'ignore' });
  for (let i = 0; i < 100; i++) {
    try { if ((await fetch(`${base}/healthz`)).ok) break; } catch { /* not up yet */ }
    await sleep(100);
  }
  const run = await (await fetch(`${base}/runs/${runId}`)).json();
  assert.equal(run.break_events, EVENTS, `run ${runId}: ${JSON.stringify(run).slice(0, 200)}`);

  const { chromium } = createRequire(join(SOURCE, 'web/package.json'))('playwright-core');
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ARGS });
  const results = [];
  for (let load = 0; load < LOADS; load++) {
    const page = await browser.newPage({ viewport: { width: 1360, height: 900 } });
    await page.goto(`${base}/#/runs/${runId}`);
    await page.waitForFunction(() => ['drawn', 'error', 'nowebgl'].includes(document.getElementById('cascade')?.dataset.state),
      null, { timeout: 300_000 });
    const state = await page.evaluate(() => ({ ...document.getElementById('cascade').dataset }));
    assert.equal(state.state, 'drawn', JSON.stringify(state));
    assert.equal(Number(state.loaded), EVENTS);
    await page.locator('#cascade-canvas').scrollIntoViewIfNeeded();
    const renderer = await page.evaluate(() => {
      const gl = document.getElementById('cascade-canvas').getContext('webgl2');
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return { renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
        width: gl.drawingBufferWidth, height: gl.drawingBufferHeight };
    });
    const full = await page.evaluate((ms) => document.getElementById('cascade').__cascade.benchmark(ms), SECONDS * 1000);
    const half = await page.evaluate((ms) => {
      const slider = document.getElementById('cascade-slider');
      slider.value = String((Number(slider.min) + Number(slider.max)) / 2);
      slider.dispatchEvent(new Event('input'));
      return document.getElementById('cascade').__cascade.benchmark(ms);
    }, SECONDS * 1000);
    const drawnAtHalf = Number(await page.locator('#cascade').getAttribute('data-drawn'));
    // One slider move: the input handler (count, uniform, cursor) and one frame, finished.
    const sliderMs = await page.evaluate(() => {
      const slider = document.getElementById('cascade-slider');
      const c = document.getElementById('cascade').__cascade;
      const gl = document.getElementById('cascade-canvas').getContext('webgl2');
      const times = [];
      for (let k = 1; k <= 20; k++) {
        const t0 = performance.now();
        slider.value = String(Number(slider.min) + ((Number(slider.max) - Number(slider.min)) * k) / 20);
        slider.dispatchEvent(new Event('input'));
        c.renderNow();
        gl.finish();
        times.push(performance.now() - t0);
      }
      return times.sort((a, b) => a - b)[10];
    });
    const r = {
      first_picture_ms: Number(state.firstPictureMs), all_loaded_ms: Number(state.allLoadedMs),
      fps_full: full.fps, fps_half: half.fps, drawn_at_half: drawnAtHalf, slider_ms: sliderMs, ...renderer,
    };
    results.push(r);
    console.log(`load ${load + 1}: first picture ${r.first_picture_ms} ms, all ${EVENTS} events ${r.all_loaded_ms} ms, `
      + `${r.fps_full.toFixed(1)} fps (all), ${r.fps_half.toFixed(1)} fps (${drawnAtHalf} drawn), slider move ${sliderMs.toFixed(1)} ms, `
      + `${r.width}×${r.height} px`);
    await page.close();
  }
  await browser.close();
  const summary = {
    events: EVENTS, loads: LOADS, renderer: results[0].renderer, canvas: `${results[0].width}x${results[0].height}`,
    first_picture_ms: median(results.map((r) => r.first_picture_ms)), all_loaded_ms: median(results.map((r) => r.all_loaded_ms)),
    fps_full: +median(results.map((r) => r.fps_full)).toFixed(1), fps_half: +median(results.map((r) => r.fps_half)).toFixed(1),
    slider_ms: +median(results.map((r) => r.slider_ms)).toFixed(1), cores: cpus().length, load_average: loadavg().map((x) => +x.toFixed(2)),
  };
  console.log(JSON.stringify(summary));
} finally {
  server?.kill('SIGTERM');
  rmSync(tmp, { recursive: true, force: true });
}
