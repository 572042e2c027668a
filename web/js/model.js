// Reading the service's JSON. docs/model.md fixes which figures exist, not every key's spelling;
// each accessor names the keys it accepts (web/README.md lists them), first match wins, and a
// missing figure shows as "—" instead of a made-up value.

function at(obj, path) {
  let cur = obj;
  for (const key of path.split('.')) {
    if (cur === null || cur === undefined || typeof cur !== 'object') return undefined;
    cur = cur[key];
  }
  return cur;
}

export function first(obj, ...paths) {
  for (const p of paths) {
    const v = at(obj, p);
    if (v !== undefined && v !== null) return v;
  }
  return undefined;
}

function numberOrUndefined(v) {
  const n = typeof v === 'string' && v.trim() !== '' ? Number(v) : v;
  return typeof n === 'number' && Number.isFinite(n) ? n : undefined;
}

// ---- runs -------------------------------------------------------------------------------

export const runFields = {
  id: (r) => first(r, 'id', 'run_id'),
  kind: (r) => first(r, 'kind'),
  status: (r) => first(r, 'status', 'state'),
  config: (r) => first(r, 'config', 'configuration'),
  created: (r) => first(r, 'created_at', 'created', 'started_at'),
  tc: (r) => numberOrUndefined(first(r, 'tc', 'analysis.tc', 'config.analysis.tc', 'configuration.analysis.tc')),
  particles: (r) => numberOrUndefined(first(r, 'sample.particles', 'particles', 'sample.particle_count')),
  beams: (r) => numberOrUndefined(first(r, 'sample.beams', 'beams', 'sample.beam_count')),
  porosity: (r) => numberOrUndefined(first(r, 'sample.porosity', 'porosity')),
  meanContacts: (r) => numberOrUndefined(first(r, 'sample.mean_contacts', 'sample.mean_contact_number',
    'sample.contacts', 'mean_contacts', 'mean_contact_number')),
  peakStress: (r) => numberOrUndefined(first(r, 'peak_stress', 'peak.stress', 'peak.sigma')),
  peakStrain: (r) => numberOrUndefined(first(r, 'peak_strain', 'peak.strain', 'peak.epsilon')),
  breaks: (r) => numberOrUndefined(first(r, 'break_events', 'counts.break_events', 'n_break_events',
    'counts.breaks', 'breaks')),
  bursts: (r) => numberOrUndefined(first(r, 'bursts', 'counts.bursts', 'n_bursts', 'burst_count')),
  reason: (r) => first(r, 'reason', 'error'),
  finished: (r) => first(r, 'finished_at', 'finished'),
  sampleReused: (r) => first(r, 'sample_reused'),
  // Time unit of t, durations and t_c: integration steps for simulated runs, the catalogue's own
  // for imported ones.
  timeUnit: (r) => first(r, 'time_unit') ?? 'step',
  // The configured target particle count, for runs whose sample figures are not known yet.
  targetParticles: (r) => numberOrUndefined(first(r, 'config.sample.particles', 'configuration.sample.particles')),
};

/// How a simulated run kept time and drove its platen (GET /runs/<id> "time"), in words:
/// "physical time, adiabatic driving (held 40 % of 1 324 801 steps)"; undefined when the answer
/// has no time record (imported runs, runs stored before the store recorded it).
export function timeKeeping(r) {
  const mode = first(r, 'time.mode');
  if (typeof mode !== 'string') return undefined;
  const driving = first(r, 'time.driving') ?? 'constant';
  let text = `${mode} time, ${driving} driving`;
  const held = numberOrUndefined(first(r, 'time.held_steps'));
  const steps = numberOrUndefined(first(r, 'steps'));
  if (driving === 'adiabatic' && held !== undefined && steps) {
    text += ` (held ${Math.round((100 * held) / steps)} % of ${steps.toLocaleString('en-US').replace(/,/g, '\u2009')} steps)`;
  }
  return text;
}

// ---- jobs -------------------------------------------------------------------------------

export const ACTIVE_STATES = new Set(['queued', 'running']);

export const jobFields = {
  id: (j) => first(j, 'id', 'job_id'),
  runId: (j) => first(j, 'run_id', 'run'),
  state: (j) => first(j, 'state', 'status'),
  phase: (j) => first(j, 'progress.phase'),
  step: (j) => numberOrUndefined(first(j, 'progress.step')),
  strain: (j) => numberOrUndefined(first(j, 'progress.strain')),
  fraction: (j) => numberOrUndefined(first(j, 'progress.fraction')),
  error: (j) => first(j, 'error'),
};

// The newest job of each run (jobs are numbered in submission order).
export function latestJobByRun(jobs) {
  const byRun = new Map();
  for (const j of jobs) {
    const runId = jobFields.runId(j);
    if (runId === undefined) continue;
    const prev = byRun.get(String(runId));
    if (!prev || Number(jobFields.id(j)) > Number(jobFields.id(prev))) byRun.set(String(runId), j);
  }
  return byRun;
}

// ---- curve and bursts -------------------------------------------------------------------

export function curveColumns(points) {
  const rows = points
    .map((p) => [numberOrUndefined(p.strain), numberOrUndefined(p.stress), numberOrUndefined(p.broken),
      numberOrUndefined(p.step)])
    .filter(([e, s]) => e !== undefined && s !== undefined)
    .sort((a, b) => a[0] - b[0]);
  return { strain: rows.map((r) => r[0]), stress: rows.map((r) => r[1]), broken: rows.map((r) => r[2] ?? null),
    step: rows.map((r) => r[3] ?? null) };
}

// ---- stats --------------------------------------------------------------------------------

export const QUANTITIES = [
  { key: 'size', title: 'Burst size', symbol: 'Δ', exponent: 'τ', cutoff: 'Δ*', shape: 'c', time: false,
    aliases: ['size', 'sizes', 'delta'] },
  { key: 'energy', title: 'Burst energy', symbol: 'E', exponent: 'α', cutoff: 'E*', shape: 'c_E', time: false,
    aliases: ['energy', 'energies'] },
  { key: 'duration', title: 'Burst duration', symbol: 'T', exponent: 'β', cutoff: 'T*', shape: 'c_T', time: true,
    aliases: ['duration', 'durations'] },
  { key: 'waiting', title: 'Waiting time', symbol: 't_w', exponent: 'z', cutoff: 't_w*', shape: 'c_w', time: true,
    aliases: ['waiting', 'waiting_time', 'wait'] },
];

// One quantity of one phase from a stats answer. The answer to `?phase=P` may hold the
// quantities at the top, under `distributions`, or per phase (`P.size`, `phases.P.size`).
export function statsQuantity(stats, phase, q) {
  const roots = [stats?.[phase], stats?.phases?.[phase], stats?.distributions?.[phase], stats?.distributions, stats];
  for (const root of roots) {
    if (!root || typeof root !== 'object') continue;
    for (const name of q.aliases) if (root[name] && typeof root[name] === 'object') return root[name];
  }
  return undefined;
}

export function bins(quantity) {
  const list = Array.isArray(quantity?.bins) ? quantity.bins : [];
  return list
    .map((b) => ({ x: numberOrUndefined(b.x), p: numberOrUndefined(b.p ?? b.density), count: numberOrUndefined(b.count) }))
    .filter((b) => b.x > 0 && b.p > 0);
}

// The paper’s fit p(x) ∝ x^-a exp(-(x/x*)^c) with its uncertainties.
export function fitOf(quantity) {
  const f = quantity?.fit ?? quantity?.stretched ?? quantity?.fit_stretched;
  if (!f || typeof f !== 'object') return undefined;
  const val = (...names) => numberOrUndefined(first(f, ...names));
  const fit = {
    exponent: val('exponent', 'a', 'tau'),
    exponentErr: val('exponent_err', 'exponent_sigma', 'exponent_error', 'sigma.exponent', 'errors.exponent',
      'uncertainty.exponent', 'bootstrap.exponent'),
    cutoff: val('cutoff', 'x_star', 'xstar'),
    cutoffErr: val('cutoff_err', 'cutoff_sigma', 'cutoff_error', 'sigma.cutoff', 'errors.cutoff',
      'uncertainty.cutoff', 'bootstrap.cutoff'),
    shape: val('shape', 'c'),
    shapeErr: val('shape_err', 'shape_sigma', 'shape_error', 'sigma.shape', 'errors.shape',
      'uncertainty.shape', 'bootstrap.shape'),
    xmin: val('xmin', 'x_min') ?? numberOrUndefined(quantity?.xmin),
    n: val('n', 'n_fit', 'n_fitted') ?? numberOrUndefined(quantity?.n),
    discrete: Boolean(first(f, 'discrete') ?? quantity?.discrete),
    // The fit's cutoff ran to its upper bound: the data resolve no cutoff in their range.
    cutoffAtBound: Boolean(first(f, 'cutoff_at_bound')),
    // Too few values, too little range or a degenerate cutoff (docs/model.md §8.5): the
    // service says so, and the page keeps the numbers out of its tables.
    reliable: first(f, 'reliable') !== false,
    unreliable: Array.isArray(f.unreliable) ? f.unreliable.map(String) : [],
    curve: Array.isArray(f.curve) ? f.curve : undefined,
  };
  return Number.isFinite(fit.exponent) ? fit : undefined;
}

// The pure power law in the vocabulary of the Python `powerlaw` package.
export function powerLawOf(quantity) {
  const p = quantity?.power_law ?? quantity?.powerlaw ?? quantity?.pure;
  if (!p || typeof p !== 'object') return undefined;
  const alpha = numberOrUndefined(p.alpha);
  return Number.isFinite(alpha) ? { alpha, sigma: numberOrUndefined(p.sigma), xmin: numberOrUndefined(p.xmin),
    D: numberOrUndefined(p.D) } : undefined;
}

export const SCALINGS = [
  { key: 'energy_vs_size', symbol: '⟨E⟩', exponent: 'ν_E', aliases: ['energy_vs_size'] },
  { key: 'duration_vs_size', symbol: '⟨T⟩', exponent: 'ν_T', aliases: ['duration_vs_size'] },
];

export function scalingOf(stats, phase, s) {
  const roots = [stats?.[phase], stats?.phases?.[phase], stats?.scaling?.[phase], stats?.scaling, stats];
  for (const root of roots) {
    if (!root || typeof root !== 'object') continue;
    for (const name of s.aliases) {
      const v = root[name];
      if (v && typeof v === 'object') {
        const list = Array.isArray(v.bins) ? v.bins : Array.isArray(v) ? v : [];
        const points = list
          .map((b) => ({ x: numberOrUndefined(b.x ?? b.size), y: numberOrUndefined(b.mean ?? b.y), count: numberOrUndefined(b.count) }))
          .filter((b) => b.x > 0 && b.y > 0);
        const fitSrc = v.fit && typeof v.fit === 'object' ? v.fit : v;
        return {
          points,
          exponent: numberOrUndefined(first(fitSrc, 'exponent', 'nu', 'slope')),
          exponentErr: numberOrUndefined(first(fitSrc, 'exponent_err', 'exponent_sigma', 'exponent_error', 'sigma')),
          prefactor: numberOrUndefined(first(fitSrc, 'prefactor', 'amplitude', 'coefficient')),
          xmin: numberOrUndefined(first(fitSrc, 'xmin', 'x_min', 'range.0')),
          xmax: numberOrUndefined(first(fitSrc, 'xmax', 'x_max', 'range.1')),
        };
      }
    }
  }
  return undefined;
}

export function peakStrainOf(stats) {
  return numberOrUndefined(first(stats, 'peak_strain', 'peak.strain', 'split_strain'));
}

// ---- finite-size scaling (GET /scaling) -----------------------------------------------------

// The collapse as the page draws it: one series per N of the points (Δ/N^D, Δ^τ p_N(Δ)), and
// the title with τ and D (± their bootstrap errors when the answer has them).
export function collapseOf(answer) {
  const tau = numberOrUndefined(answer?.tau);
  const d = numberOrUndefined(answer?.D);
  const groups = Array.isArray(answer?.groups) ? answer.groups : [];
  const series = groups.map((g) => ({
    n: numberOrUndefined(g.n),
    particles: numberOrUndefined(g.particles),
    runs: Array.isArray(g.runs) ? g.runs.length : 0,
    bins: (Array.isArray(g.collapse) ? g.collapse : [])
      .map((p) => ({ x: numberOrUndefined(p.x), p: numberOrUndefined(p.y), count: numberOrUndefined(p.count) }))
      .filter((p) => p.x > 0 && p.p > 0),
  }));
  return { tau, tauErr: numberOrUndefined(answer?.tau_err), d, dErr: numberOrUndefined(answer?.D_err), series };
}
