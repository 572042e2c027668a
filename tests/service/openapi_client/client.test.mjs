// A client generated from the live API description, against a real `rockdem serve`: starts the
// service on a fresh store and a free loopback port with a token, fetches GET /openapi.json,
// lints it under Redocly's recommended rules (the engine of `redocly lint`), checks that the
// security it declares is what the service enforces, generates TypeScript types from it
// (openapi-typescript), type-checks program.ts against them (and wrong_calls.ts, which must
// fail), compiles program.ts and runs it: through openapi-fetch it submits a small job, waits
// for it, and reads its run, bursts and stats. No network beyond loopback: the tools come from
// node_modules beside this file (deploy/setup.sh runs `npm ci` here).
//
//   node tests/service/openapi_client/client.test.mjs --binary build/service/rockdem --out build/tests/openapi_client
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { copyFileSync, createWriteStream, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { after, before, test } from 'node:test';
import { fileURLToPath } from 'node:url';

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && process.argv[i + 1] ? process.argv[i + 1] : fallback;
}

const HERE = dirname(fileURLToPath(import.meta.url));
const SOURCE = resolve(HERE, '../../..');
const BINARY = resolve(argument('binary', join(SOURCE, 'build/service/rockdem')));
const OUT = resolve(argument('out', join(SOURCE, 'build/tests/openapi_client')));
const MODULES = join(HERE, 'node_modules');
const TOKEN = 'generated-client-token';
// A small literal run that prepares and fails in seconds.
const SMALL_RUN = { preset: 'literal', seed: 3, sample: { particles: 200 }, loading: { strain_rate_per_step: 1e-6 }, analysis: { tc: 25 } };
// Warnings of the recommended rules the description keeps, each for a reason (deploy/README.md).
const KNOWN_WARNINGS = new Set(['info-license']);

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

/// A tool from node_modules/.bin, run with node (no shell, no npx: nothing is fetched).
function tool(name, args, options = {}) {
  const bin = join(MODULES, '.bin', name);
  const r = spawnSync(bin, args, { encoding: 'utf8', cwd: ctx.work, ...options });
  if (r.error) throw r.error;
  return { status: r.status, output: `${r.stdout}${r.stderr}` };
}

const ctx = { server: null, exited: null, base: '', tmp: '', work: OUT, doc: null, text: '' };

before(async () => {
  assert.ok(existsSync(BINARY), `no rockdem binary at ${BINARY}`);
  for (const pkg of ['openapi-typescript', 'openapi-fetch', 'typescript', '@redocly/openapi-core'])
    assert.ok(existsSync(join(MODULES, pkg, 'package.json')),
      `${pkg} is not installed in ${MODULES} (bash deploy/setup.sh, or npm ci there)`);
  rmSync(OUT, { recursive: true, force: true });
  mkdirSync(OUT, { recursive: true });
  // The program resolves openapi-fetch (and tsc the types) from the installed packages.
  symlinkSync(MODULES, join(OUT, 'node_modules'), 'dir');
  // ES modules, for tsc (NodeNext) and node alike.
  writeFileSync(join(OUT, 'package.json'), '{"type": "module"}\n');

  ctx.tmp = mkdtempSync(join(tmpdir(), 'rockdem-openapi-'));
  const port = await freePort();
  ctx.base = `http://127.0.0.1:${port}`;
  const log = createWriteStream(join(OUT, 'serve.log'));
  ctx.server = spawn(BINARY, ['serve', '--db', join(ctx.tmp, 'rockdem.sqlite'), '--host', '127.0.0.1', '--port', String(port), '--workers', '1'],
    { cwd: ctx.tmp, stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ROCKDEM_TOKEN: TOKEN } });
  ctx.server.stdout.pipe(log);
  ctx.server.stderr.pipe(log);
  ctx.server.on('exit', (code, signal) => { ctx.exited = signal ?? `code ${code}`; });
  // Never leave the service behind, also when ctest's timeout or ^C ends this process.
  process.on('exit', () => { if (!ctx.exited) ctx.server.kill('SIGKILL'); });
  for (const sig of ['SIGTERM', 'SIGINT']) process.on(sig, () => process.exit(1));
  for (let t0 = Date.now(); ; await sleep(200)) {
    if (ctx.exited) throw new Error(`rockdem serve exited (${ctx.exited}); see ${join(OUT, 'serve.log')}`);
    try {
      if ((await fetch(`${ctx.base}/healthz`)).status === 200) break;
    } catch { /* not listening yet */ }
    assert.ok(Date.now() - t0 < 30_000, 'rockdem serve did not answer GET /healthz within 30 s');
  }
  const answer = await fetch(`${ctx.base}/openapi.json`);
  assert.equal(answer.status, 200, 'GET /openapi.json');
  ctx.text = await answer.text();
  ctx.doc = JSON.parse(ctx.text);
  writeFileSync(join(OUT, 'openapi.json'), ctx.text);
});

after(async () => {
  if (ctx.server && !ctx.exited) {
    ctx.server.kill('SIGTERM');
    for (let i = 0; i < 50 && !ctx.exited; i++) await sleep(100);
    if (!ctx.exited) ctx.server.kill('SIGKILL');
  }
  if (ctx.tmp) rmSync(ctx.tmp, { recursive: true, force: true });
});

function operations(doc) {
  const out = [];
  for (const [path, item] of Object.entries(doc.paths))
    for (const [method, op] of Object.entries(item)) out.push({ path, method, op });
  return out;
}

test('the live description passes the recommended lint rules with no error', async () => {
  const require = createRequire(join(MODULES, 'package.json'));
  const { createConfig, lintFromString } = require('@redocly/openapi-core');
  const config = await createConfig({ extends: ['recommended'] });
  const problems = await lintFromString({ source: ctx.text, absoluteRef: join(OUT, 'openapi.json'), config });
  const described = problems.map((p) => `${p.severity} ${p.ruleId} at ${p.location?.[0]?.pointer ?? '?'}: ${p.message}`);
  writeFileSync(join(OUT, 'lint.txt'), `${described.join('\n')}\n`);
  assert.deepEqual(problems.filter((p) => p.severity === 'error').map((p) => p.ruleId), [], described.join('\n'));
  const unexplained = problems.filter((p) => !KNOWN_WARNINGS.has(p.ruleId));
  assert.deepEqual(unexplained.map((p) => p.ruleId), [], described.join('\n'));
});

test('every operation has a unique operationId, a 4xx and a 5xx answer, and the servers are listed', () => {
  const ops = operations(ctx.doc);
  assert.ok(ops.length >= 19, `${ops.length} operations`);
  const ids = ops.map(({ op }) => op.operationId);
  for (const { path, method, op } of ops) {
    assert.match(op.operationId ?? '', /^[a-z][A-Za-z]+$/, `${method} ${path} has no operationId`);
    const codes = Object.keys(op.responses);
    assert.ok(codes.some((c) => /^4\d\d$/.test(c)), `${method} ${path} declares no 4xx answer`);
    assert.ok(codes.some((c) => /^5\d\d$/.test(c)), `${method} ${path} declares no 5xx answer`);
  }
  assert.equal(new Set(ids).size, ids.length, `duplicate operationIds: ${ids}`);
  assert.deepEqual(ctx.doc.servers.map((s) => s.url), ['/']);
});

test('the declared security is what the service enforces: the token on every operation that needs it, none on the reads', async () => {
  for (const { path, method, op } of operations(ctx.doc)) {
    const declared = (op.security ?? ctx.doc.security ?? []).length > 0;
    // Existing or not, id 1 is routed; /scaling needs its runs. Without a token the service
    // refuses a mutating request before it reads the body.
    const url = `${ctx.base}${path.replace('{id}', '1')}${path === '/scaling' ? '?runs=1,2' : ''}`;
    const r = await fetch(url, { method: method.toUpperCase(), ...(method === 'post' ? { headers: { 'Content-Type': 'application/json' }, body: '{}' } : {}) });
    await r.arrayBuffer();
    assert.equal(r.status === 401, declared, `${method} ${path}: ${r.status} without a token, security declared: ${declared}`);
    if (declared) assert.deepEqual(op.security, [{ bearer: [] }], `${method} ${path}`);
  }
  assert.equal(ctx.doc.components.securitySchemes.bearer.scheme, 'bearer');
});

test('types generated from the description accept the client program and refuse wrong calls', () => {
  const gen = tool('openapi-typescript', [join(OUT, 'openapi.json'), '-o', join(OUT, 'api.d.ts')]);
  assert.equal(gen.status, 0, gen.output);
  for (const f of ['program.ts', 'wrong_calls.ts', 'tsconfig.json']) copyFileSync(join(HERE, f), join(OUT, f));
  // One type check of both programs: program.ts without an error, wrong_calls.ts with one on
  // each line marked WRONG and on no other.
  writeFileSync(join(OUT, 'tsconfig.check.json'), JSON.stringify({ extends: './tsconfig.json', files: ['program.ts', 'wrong_calls.ts'] }));
  const check = tool('tsc', ['--noEmit', '-p', 'tsconfig.check.json']);
  const errors = [...check.output.matchAll(/^([\w.]+)\((\d+),\d+\): error/gm)].map((m) => ({ file: m[1], line: Number(m[2]) }));
  assert.deepEqual(errors.filter((e) => e.file !== 'wrong_calls.ts'), [], `tsc --noEmit on program.ts:\n${check.output}`);
  const source = readFileSync(join(HERE, 'wrong_calls.ts'), 'utf8').split('\n');
  const marked = source.flatMap((l, i) => (/\/\/ WRONG/.test(l) ? [i + 1] : []));
  assert.equal(marked.length, 4);
  assert.deepEqual([...new Set(errors.map((e) => e.line))].sort((a, b) => a - b), marked, check.output);
  assert.notEqual(check.status, 0);
});

test('the generated client submits a job with the token and reads its run, bursts and stats', async () => {
  // Checked above; emitted here without a second check.
  const build = tool('tsc', ['-p', 'tsconfig.json', '--noCheck']);
  assert.equal(build.status, 0, build.output);
  const program = spawn(process.execPath, [join(OUT, 'out', 'program.js')], {
    cwd: OUT, env: { ...process.env, ROCKDEM_BASE: ctx.base, ROCKDEM_TOKEN: TOKEN, ROCKDEM_CONFIG: JSON.stringify(SMALL_RUN) },
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  let stdout = '';
  let stderr = '';
  program.stdout.on('data', (c) => { stdout += c; });
  program.stderr.on('data', (c) => { stderr += c; });
  const code = await new Promise((res) => program.on('exit', res));
  assert.equal(code, 0, `program.js: ${stderr}${stdout}`);
  const seen = JSON.parse(stdout.trim().split('\n').pop());

  assert.deepEqual(seen.refused, { status: 401, title: 'Unauthorized' });
  // What the program read through the typed client is what the service answers.
  const raw = async (path) => (await fetch(`${ctx.base}${path}`)).json();
  const job = await raw(`/jobs/${seen.job}`);
  assert.equal(job.state, 'succeeded');
  const run = await raw(`/runs/${job.run_id}`);
  assert.deepEqual(seen.run, { id: run.id, status: 'succeeded', particles: run.sample.particles, break_events: run.break_events, bursts: run.bursts });
  assert.ok(run.break_events > 0, 'the run broke beams');
  // Every break is in exactly one burst, and the stats count the same catalogue.
  assert.equal(seen.bursts.size_sum, run.break_events);
  assert.equal(seen.bursts.listed, seen.bursts.total);
  assert.equal(seen.bursts.total, run.bursts);
  assert.equal(seen.bursts.tc, SMALL_RUN.analysis.tc);
  assert.equal(seen.stats.tc, SMALL_RUN.analysis.tc);
  assert.deepEqual(seen.stats.runs, [{ run: run.id, bursts: run.bursts }]);
  assert.deepEqual(seen.stats.all, { breaks: run.break_events, bursts: run.bursts });
  assert.deepEqual(seen.missing, { status: 404, error_status: 404 });
});
