// A client of rockdem written only against the types that openapi-typescript generated from the
// live GET /openapi.json (./api.d.ts, written by client.test.mjs), through openapi-fetch: it is
// refused a job without the token, submits one with it, waits for it, reads its run, the run's
// bursts and stats, and prints what it read as one JSON line for the test to check.
//
//   ROCKDEM_BASE=http://127.0.0.1:PORT ROCKDEM_TOKEN=T ROCKDEM_CONFIG='{...}' node program.js
import createClient from 'openapi-fetch';
import type { components, paths } from './api.js';

// The little of Node's globals this program uses (no @types/node: the test installs only the
// packages of the client itself).
declare const process: { env: Record<string, string | undefined> };

type RunConfig = components['schemas']['RunConfig'];
type Run = components['schemas']['Run'];
type Burst = components['schemas']['Burst'];

function required(name: string): string {
  const v = process.env[name];
  if (!v) throw new Error(`${name} is not set`);
  return v;
}

const baseUrl = required('ROCKDEM_BASE');
const token = required('ROCKDEM_TOKEN');
const config: RunConfig = JSON.parse(required('ROCKDEM_CONFIG'));

const anonymous = createClient<paths>({ baseUrl });
// The description puts the bearer scheme on the operations that change the store; openapi-fetch
// sends what the caller configures, so this client carries the token for those.
const authorised = createClient<paths>({ baseUrl, headers: { Authorization: `Bearer ${token}` } });

const sleep = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

async function main() {
  const refused = await anonymous.POST('/jobs', { body: config });
  if (refused.data !== undefined || refused.response.status !== 401)
    throw new Error(`POST /jobs without the token: ${refused.response.status}`);
  const refusal: components['schemas']['Problem'] = refused.error;

  const submitted = await authorised.POST('/jobs', { body: config, params: { header: { 'Idempotency-Key': 'generated-client' } } });
  if (!submitted.data) throw new Error(`POST /jobs: ${submitted.response.status} ${JSON.stringify(submitted.error)}`);
  const jobId: number = submitted.data.id;

  let state = submitted.data.state;
  let runId: number | null = submitted.data.run_id;
  for (let i = 0; i < 600 && (state === 'queued' || state === 'running'); i++) {
    await sleep(250);
    const job = await anonymous.GET('/jobs/{id}', { params: { path: { id: jobId } } });
    if (!job.data) throw new Error(`GET /jobs/${jobId}: ${job.response.status} ${JSON.stringify(job.error)}`);
    state = job.data.state;
    runId = job.data.run_id;
  }
  if (state !== 'succeeded' || runId === null) throw new Error(`job ${jobId} ended ${state}`);

  const run = await anonymous.GET('/runs/{id}', { params: { path: { id: runId } } });
  if (!run.data) throw new Error(`GET /runs/${runId}: ${run.response.status}`);
  const summary: Run = run.data;

  const bursts = await anonymous.GET('/runs/{id}/bursts', { params: { path: { id: runId }, query: { phase: 'all' } } });
  if (!bursts.data) throw new Error(`GET /runs/${runId}/bursts: ${bursts.response.status}`);
  const catalogue: Burst[] = bursts.data.bursts;

  const missing = await anonymous.GET('/runs/{id}/stats', { params: { path: { id: 999999 } } });
  const stats = await anonymous.GET('/runs/{id}/stats', { params: { path: { id: runId } } });
  if (!stats.data) throw new Error(`GET /runs/${runId}/stats: ${stats.response.status}`);
  const all = stats.data.phases['all'];

  console.log(JSON.stringify({
    refused: { status: refused.response.status, title: refusal.title },
    job: jobId,
    run: { id: summary.id, status: summary.status, particles: summary.sample?.particles ?? null,
           break_events: summary.break_events, bursts: summary.bursts },
    bursts: { total: bursts.data.total, listed: catalogue.length, size_sum: catalogue.reduce((s, b) => s + b.size, 0),
              tc: bursts.data.tc },
    stats: { tc: stats.data.tc, runs: stats.data.runs.map((r) => ({ run: r.run, bursts: r.bursts })),
             all: all ? { breaks: all.breaks, bursts: all.bursts } : null },
    missing: { status: missing.response.status, error_status: missing.error?.status ?? null },
  }));
}

await main();
