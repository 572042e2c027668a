// The HTTP API of `rockdem serve` (docs/model.md), as the page uses it. Every failure
// becomes an ApiError that carries the request, the status and the problem+json body, so the
// page can say exactly what went wrong instead of showing an empty plot.

export class ApiError extends Error {
  constructor(method, url, status, body, statusText = '') {
    super(describe(method, url, status, body, statusText));
    this.method = method;
    this.url = url;
    this.status = status;
    this.body = body;  // parsed JSON (problem+json for 4xx/5xx) or raw text
  }

  // The per-field validation errors of a 422 answer: [{field, message}].
  get fieldErrors() {
    const errors = this.body && typeof this.body === 'object' ? this.body.errors : null;
    return Array.isArray(errors) ? errors : [];
  }
}

function describe(method, url, status, body, statusText) {
  const code = status === 0 ? 'no answer' : `${status}${statusText ? ` ${statusText}` : ''}`;
  const head = `${method} /${String(url).replace(/^\//, '')} → ${code}`;
  if (body && typeof body === 'object') {
    const parts = [body.title, body.detail].filter(Boolean);
    return parts.length ? `${head}: ${parts.join(' — ')}` : head;
  }
  // An HTML error page says nothing a researcher needs; plain text is shown, shortened.
  if (typeof body === 'string' && body.trim() && !body.trim().startsWith('<')) return `${head}: ${body.trim().slice(0, 300)}`;
  return head;
}

async function request(method, url, { body, contentType } = {}) {
  const headers = { Accept: 'application/json, application/problem+json' };
  if (contentType) headers['Content-Type'] = contentType;
  let response;
  try {
    response = await fetch(url, { method, headers, body, cache: 'no-store' });
  } catch (e) {
    throw new ApiError(method, url, 0, `the service did not answer (${e.message})`);
  }
  const text = await response.text();
  let parsed = null;
  if (text) {
    try {
      parsed = JSON.parse(text);
    } catch {
      parsed = text;
    }
  }
  if (!response.ok) throw new ApiError(method, url, response.status, parsed, response.statusText);
  return { status: response.status, headers: response.headers, body: parsed };
}

export async function getJson(url) {
  return (await request('GET', url)).body;
}

export async function postJson(url, value) {
  return request('POST', url, { body: JSON.stringify(value), contentType: 'application/json' });
}

// Collections may come as a bare array or wrapped ({runs: [...]}, {items: [...]}); anything
// else is a mismatch with the documented API worth reporting, not an empty list.
export function listOf(body, key, url) {
  if (Array.isArray(body)) return body;
  if (body && typeof body === 'object') {
    for (const k of [key, 'items', 'data']) if (Array.isArray(body[k])) return body[k];
  }
  throw new Error(`${url}: expected a JSON array (or {"${key}": [...]}), got ${JSON.stringify(body)?.slice(0, 120)}`);
}

export function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const s = q.toString();
  return s ? `?${s}` : '';
}

export const api = {
  health: () => request('GET', 'healthz'),
  runs: async () => listOf(await getJson('runs'), 'runs', '/runs'),
  run: (id) => getJson(`runs/${encodeURIComponent(id)}`),
  jobs: async () => listOf(await getJson('jobs'), 'jobs', '/jobs'),
  job: (id) => getJson(`jobs/${encodeURIComponent(id)}`),
  submitJob: (config) => postJson('jobs', config),
  cancelJob: (id) => request('POST', `jobs/${encodeURIComponent(id)}/cancel`),
  curve: async (id) => listOf(await getJson(`runs/${encodeURIComponent(id)}/curve`), 'points', `/runs/${id}/curve`),
  burstsPage: (id, params) => getJson(`runs/${encodeURIComponent(id)}/bursts${query(params)}`),
  eventsPage: (id, params) => getJson(`runs/${encodeURIComponent(id)}/events${query(params)}`),
  stats: (id, params) => getJson(`runs/${encodeURIComponent(id)}/stats${query(params)}`),
  // b-values, Omori sequences and the failure forecast (docs/model.md §8.7).
  precursors: (id, params) => getJson(`runs/${encodeURIComponent(id)}/precursors${query(params)}`),
  ensembles: async () => listOf(await getJson('ensembles'), 'ensembles', '/ensembles'),
  ensemble: (id) => getJson(`ensembles/${encodeURIComponent(id)}`),
  ensembleStats: (id, params) => getJson(`ensembles/${encodeURIComponent(id)}/stats${query(params)}`),
  // The finite-size-scaling collapse over runs of several N (docs/model.md §8.6).
  scaling: (ids, params) => getJson(`scaling${query({ runs: ids.join(','), ...params })}`),
};

// The whole burst catalogue, read in pages (`limit`, `offset`) so no single answer is huge. It
// reads on until a page comes back empty (or `total` is reached, when the answer states it), so
// a service that caps `limit` below ours still yields every burst. Bounded: a catalogue beyond
// maxPages pages is reported, not silently cut.
export async function allBursts(id, { tc, phase = 'all', pageSize = 5000, maxPages = 400 } = {}) {
  const out = [];
  const url = `/runs/${id}/bursts`;
  for (let page = 0; page < maxPages; page++) {
    const body = await api.burstsPage(id, { tc, phase, limit: pageSize, offset: out.length });
    const rows = listOf(body, 'bursts', url);
    const total = body && !Array.isArray(body) ? Number(body.total ?? body.count) : NaN;
    if (rows.length === 0) return out;
    out.push(...rows);
    if (Number.isFinite(total) && out.length >= total) return out;
  }
  throw new Error(`${url}: more than ${maxPages} pages of bursts; not all were read`);
}
