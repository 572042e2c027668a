// The break events of a run as the 3D view holds them: dense typed arrays (position, energy,
// the loading variable, burst index), read from GET /runs/<id>/events page by page, and the
// pure functions that turn them into colours, sizes and counts. No DOM, no WebGL: the unit test
// runs these under node.

// Events per request: 10⁵ events arrive in a handful of answers, each small enough to parse
// without stalling the page.
export const EVENTS_PAGE = 20000;
// The API's largest page (GET /runs/<id>/events?limit=).
export const EVENTS_PAGE_MAX = 100000;

// The page size the run page's `events_page` parameter asks for, or the default: smaller pages
// show the loading progress more often (the browser test reads a small run in several pages).
export function eventsPageSize(param) {
  const n = Number(param);
  return Number.isInteger(n) && n >= 1 && n <= EVENTS_PAGE_MAX ? n : EVENTS_PAGE;
}

export class EventCloud {
  constructor(capacity = 0) {
    this.n = 0;
    this.reserve(capacity);
  }

  reserve(capacity) {
    if (this.position && capacity <= this.energy.length) return;
    const grow = (Old, k) => {
      const a = new Old.constructor(Math.max(capacity, 1) * k);
      if (Old) a.set(Old.subarray(0, this.n * k));
      return a;
    };
    this.position = grow(this.position ?? new Float32Array(0), 3);
    this.energy = grow(this.energy ?? new Float32Array(0), 1);
    this.progress = grow(this.progress ?? new Float64Array(0), 1);
    this.t = grow(this.t ?? new Float64Array(0), 1);
  }

  // Appends one page of events ({x, y, z, energy, strain, t}); `variable` is 'strain' for
  // simulated runs and 't' for imported catalogues (which have no strain).
  append(events, variable) {
    this.reserve(this.n + events.length);
    for (const e of events) {
      const k = this.n++;
      this.position[3 * k] = e.x;
      this.position[3 * k + 1] = e.y;
      this.position[3 * k + 2] = e.z;
      this.energy[k] = e.energy;
      this.t[k] = e.t;
      this.progress[k] = variable === 't' ? e.t : e.strain ?? NaN;
    }
  }

  // Events drawn up to `limit` of the loading variable (events without a value never are).
  countUpTo(limit) {
    let n = 0;
    for (let k = 0; k < this.n; k++) if (this.progress[k] <= limit) n++;
    return n;
  }

  range() {
    let lo = Infinity;
    let hi = -Infinity;
    for (let k = 0; k < this.n; k++) {
      const v = this.progress[k];
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    return { lo, hi };
  }

  energyRange() {
    let lo = Infinity;
    let hi = -Infinity;
    for (let k = 0; k < this.n; k++) {
      const e = this.energy[k];
      if (e > 0 && e < lo) lo = e;
      if (e > hi) hi = e;
    }
    return { lo, hi };
  }

  bounds() {
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let k = 0; k < this.n; k++) {
      for (let d = 0; d < 3; d++) {
        const v = this.position[3 * k + d];
        if (v < lo[d]) lo[d] = v;
        if (v > hi[d]) hi[d] = v;
      }
    }
    return { lo, hi };
  }
}

// Reads every event of a run in pages (`after` = the last seq seen), calling onPage(events,
// {loaded, total}) after each; stops early when shouldStop() says so. `fetchPage(after, limit)`
// returns the API's answer {events, next_after, total}.
export async function streamEvents(fetchPage, onPage, { pageSize = EVENTS_PAGE, shouldStop = () => false, maxPages = 10000 } = {}) {
  let after = 0;
  let loaded = 0;
  for (let page = 0; page < maxPages; page++) {
    if (shouldStop()) return loaded;
    const body = await fetchPage(after, pageSize);
    const events = Array.isArray(body?.events) ? body.events : [];
    loaded += events.length;
    const total = Number.isFinite(Number(body?.total)) ? Number(body.total) : undefined;
    onPage(events, { loaded, total });
    const next = body?.next_after;
    if (next === null || next === undefined || events.length === 0) return loaded;
    after = next;
  }
  throw new Error(`more than ${maxPages} pages of events; not all were read`);
}

// Burst index of each event: bursts ([{first_t, last_t}], in time order) cover the events
// ([t], in time order) without gaps, so one sweep assigns them; -1 where no burst holds t.
export function burstOfEvents(times, n, bursts) {
  const out = new Int32Array(n).fill(-1);
  const spans = bursts.map((b, i) => [Number(b.first_t), Number(b.last_t), Number(b.index ?? i)])
    .filter(([a, b]) => Number.isFinite(a) && Number.isFinite(b)).sort((p, q) => p[0] - q[0]);
  let j = 0;
  for (let k = 0; k < n; k++) {
    const t = times[k];
    while (j < spans.length && spans[j][1] < t) j++;
    if (j < spans.length && spans[j][0] <= t) out[k] = spans[j][2];
  }
  return out;
}

// A perceptually ordered map (viridis, five stops, linear between): u in [0, 1] → [r, g, b] in [0, 1].
const VIRIDIS = [[0.267, 0.005, 0.329], [0.231, 0.322, 0.545], [0.129, 0.569, 0.549], [0.369, 0.788, 0.384], [0.993, 0.906, 0.144]];
export function viridis(u) {
  const x = Math.min(1, Math.max(0, Number.isFinite(u) ? u : 0)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(x));
  const f = x - i;
  return VIRIDIS[i].map((c, d) => c + f * (VIRIDIS[i + 1][d] - c));
}

export function hexToRgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [((v >> 16) & 255) / 255, ((v >> 8) & 255) / 255, (v & 255) / 255];
}

// A distinct colour per burst index: hues a golden angle apart, saturated enough to tell from
// the grey outline.
export function burstColour(index) {
  if (index < 0) return [0.6, 0.6, 0.6];
  const h = (index * 0.618033988749895) % 1;
  const s = 0.75;
  const l = 0.55;
  const k = (m) => (m + h * 12) % 12;
  const a = s * Math.min(l, 1 - l);
  const f = (m) => l - a * Math.max(-1, Math.min(k(m) - 3, 9 - k(m), 1));
  return [f(0), f(8), f(4)];
}

// The darkest part of viridis is dropped: near-black purple vanishes on the view's dark ground.
export const STRAIN_FLOOR = 0.15;

// Per-event colours (Float32Array, rgb) for a mode: 'strain' (viridis over the loading
// variable), 'phase' (pre / post the peak), 'burst' (one colour per burst).
export function colourEvents(cloud, mode, { peak, bursts, pre, post } = {}) {
  const out = new Float32Array(cloud.n * 3);
  const { lo, hi } = cloud.range();
  const span = hi > lo ? hi - lo : 1;
  const preRgb = hexToRgb(pre ?? '#1f5fa8');
  const postRgb = hexToRgb(post ?? '#d9822b');
  const burstIndex = mode === 'burst' ? burstOfEvents(cloud.t, cloud.n, bursts ?? []) : null;
  for (let k = 0; k < cloud.n; k++) {
    let c;
    if (mode === 'phase') c = cloud.progress[k] <= peak ? preRgb : postRgb;
    else if (mode === 'burst') c = burstColour(burstIndex[k]);
    else c = viridis(STRAIN_FLOOR + (1 - STRAIN_FLOOR) * ((cloud.progress[k] - lo) / span));
    out[3 * k] = c[0];
    out[3 * k + 1] = c[1];
    out[3 * k + 2] = c[2];
  }
  return out;
}

// The diameter range for a cloud of n events: a dense cloud gets finer points (diameters
// shrink as 1/√n past `dense` events, so the inked area stays about the same), which keeps it
// legible and its frames cheap.
export function sizeRangeFor(n, { smallest = 2.5, largest = 9, dense = 20000 } = {}) {
  const k = n > dense ? Math.sqrt(dense / n) : 1;
  return { smallest: Math.max(1.5, smallest * k), largest: Math.max(3, largest * k) };
}

// Point diameters in CSS pixels, growing with log energy from `smallest` (the weakest break)
// to `largest` (the strongest).
export function sizeEvents(cloud, { smallest = 2.5, largest = 9 } = {}) {
  const out = new Float32Array(cloud.n);
  const { lo, hi } = cloud.energyRange();
  const logSpan = hi > lo ? Math.log(hi / lo) : 0;
  for (let k = 0; k < cloud.n; k++) {
    const e = cloud.energy[k];
    const u = logSpan > 0 && e > 0 ? Math.log(e / lo) / logSpan : 0.5;
    out[k] = smallest + (largest - smallest) * Math.min(1, Math.max(0, u));
  }
  return out;
}

// The events as CSV, the columns of GET /runs/<id>/events in that order; empty cells for nulls.
export const EVENT_COLUMNS = ['seq', 't', 'beam_id', 'i', 'j', 'x', 'y', 'z', 'energy', 'axial_strain', 'stretch_term',
  'bend_term', 'mode', 'clamped', 'strain'];
export function eventsCsvRows(events) {
  return events.map((e) => EVENT_COLUMNS.map((c) => {
    const v = e[c];
    if (v === null || v === undefined) return '';
    if (typeof v === 'boolean') return v ? '1' : '0';
    return String(v);
  }).join(',')).join('\n');
}
