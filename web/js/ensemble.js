// #/ensembles (the list) and #/ensembles/<id>[?phase=all|pre|post] (one ensemble): its members
// with their states (polled while any is queued or running), the burst densities pooled over
// the finished members with the pooled fit, and the spread of the members' own exponents (mean
// and standard deviation) beside the pooled exponent. Everything comes from GET /ensembles…
import { api } from './api.js';
import { POOLED, RUN_COLORS, tint } from './colors.js';
import { el, errorBox, int, num, withError } from './format.js';
import { exponentCell, fitAnnotation, fitLegend } from './fit_display.js';
import { fittedDensity } from './fitcurve.js';
import { QUANTITIES, SCALINGS, bins, fitOf, statsQuantity } from './model.js';
import { disposePlot, drawDensity, emptyPlot } from './plots.js';

const PHASES = { all: 'all bursts', pre: 'pre-peak', post: 'post-peak' };
const ACTIVE = new Set(['queued', 'running', 'pending', 'requeued', 'submitted', 'configuring', 'completing']);

export function ensembleHash(id, phase) {
  return `#/ensembles/${encodeURIComponent(id)}${phase && phase !== 'all' ? `?phase=${phase}` : ''}`;
}

function stateChip(state) {
  return el('span', { class: `state state-${String(state).replace(/[^a-z]/g, '')}` }, state);
}

export function mountEnsembleList(view) {
  const body = el('div', {}, el('p', { class: 'muted' }, 'Loading ensembles…'));
  view.replaceChildren(el('section', { class: 'panel' }, el('h1', {}, 'Ensembles'),
    el('p', { class: 'muted' }, 'One configuration run once per seed: POST /ensembles, or rockdem ensemble CONFIG --seeds 1-10.'), body));
  let stopped = false;
  api.ensembles().then((list) => {
    if (stopped) return;
    if (!list.length) {
      body.replaceChildren(el('p', { class: 'muted' }, 'No ensembles yet.'));
      return;
    }
    body.replaceChildren(el('table', { class: 'runs', id: 'ensembles-table' },
      el('thead', {}, el('tr', {}, el('th', {}, 'ensemble'), el('th', {}, 'executor'), el('th', { class: 'num' }, 'members'),
        el('th', {}, 'seeds'), el('th', {}, 'states'), el('th', {}, 'created'))),
      el('tbody', {}, ...list.map((e) => el('tr', { dataset: { ensemble: e.id } },
        el('td', {}, el('a', { href: ensembleHash(e.id) }, `#${e.id}`)),
        el('td', {}, e.executor),
        el('td', { class: 'num' }, int(e.members.length)),
        el('td', {}, e.seeds.join(', ')),
        el('td', {}, Object.entries(e.states).map(([s, n]) => `${n} ${s}`).join(', ')),
        el('td', {}, e.created_at))))));
  }).catch((e) => { if (!stopped) body.replaceChildren(errorBox(e, 'Ensembles')); });
  return () => { stopped = true; };
}

function figure(key, title) {
  const plot = el('div', { class: 'plot', id: `ens-plot-${key}`, dataset: { state: 'loading' } }, el('div', { class: 'plot-empty' }, 'Loading…'));
  return { node: el('figure', { class: 'fig', id: `ens-fig-${key}` }, el('figcaption', {}, el('strong', {}, title)), plot), plot };
}

function spreadCell(s, digits = 3) {
  return el('td', { class: 'num' }, s && Number.isFinite(s.mean) ? (Number.isFinite(s.sd) ? `${num(s.mean, digits)} ± ${num(s.sd, digits)}` : num(s.mean, digits)) : '—');
}

export function mountEnsemble(view, { id, params }) {
  const phase = Object.hasOwn(PHASES, params.get('phase') ?? '') ? params.get('phase') : 'all';
  const state = { stopped: false, timer: null, statsFor: '' };
  const phaseSelect = el('select', { id: 'ensemble-phase', 'aria-label': 'which bursts' },
    ...Object.entries(PHASES).map(([k, label]) => el('option', { value: k, selected: k === phase }, label)));
  phaseSelect.addEventListener('change', () => { location.hash = ensembleHash(id, phaseSelect.value); });
  const memberErrors = el('div', { id: 'ensemble-member-errors' });
  const head = el('div', { id: 'ensemble-head' }, el('p', { class: 'muted' }, 'Loading…'));
  const members = el('div', { id: 'ensemble-members-slot' });
  const spread = el('div', { class: 'fit-slot', id: 'ensemble-spread-slot' }, el('p', { class: 'muted' }, 'Statistics appear once a member has finished.'));
  const figs = QUANTITIES.map((q) => ({ q, ...figure(q.key, `p(${q.symbol}) — ${q.title.toLowerCase()}, pooled`) }));
  view.replaceChildren(
    el('p', { class: 'crumbs' }, el('a', { href: '#/ensembles' }, '← all ensembles')),
    el('section', { class: 'panel' },
      el('div', { class: 'panel-head' }, el('h1', {}, `Ensemble #${id}`), el('label', {}, 'bursts: ', phaseSelect)),
      head, members),
    el('section', { class: 'panel' }, el('h2', {}, 'Pooled distributions'),
      el('p', { class: 'muted' }, 'Log-binned densities of the bursts of every finished member together (dark points) with the pooled maximum-likelihood fit (red line; the bootstrap resamples whole runs), over each member’s own density (faint line in the member’s colour).'),
      memberErrors,
      el('div', { class: 'grid2' }, ...figs.map((f) => f.node))),
    el('section', { class: 'panel' }, el('h2', {}, 'Exponents: pooled and member spread'),
      el('p', { class: 'muted' }, 'Pooled: the fit of all members’ bursts together. Members: mean ± standard deviation of each member’s own exponent (n members with a reliable fit; members whose fit is unreliable are left out and counted).'),
      spread),
  );
  const plots = figs.map((f) => f.plot);

  function drawMembers(e) {
    head.replaceChildren(el('p', {},
      `${e.executor === 'slurm' ? `Slurm array job ${e.slurm_job_id ?? '—'}` : 'this service’s job queue'} · ${e.members.length} members · seeds ${e.seeds.join(', ')} · t_c ${num(e.tc, 3)} · `,
      ...Object.entries(e.states).map(([s, n]) => el('span', { class: 'ens-count' }, `${n} `, stateChip(s), ' '))));
    members.replaceChildren(el('table', { class: 'runs', id: 'ensemble-members' },
      el('thead', {}, el('tr', {}, el('th', {}, 'member'), el('th', { class: 'num' }, 'seed'), el('th', {}, 'state'),
        el('th', {}, 'job'), el('th', {}, 'run'), ...(e.executor === 'slurm' ? [el('th', {}, 'Slurm task'), el('th', {}, 'restarts')] : []))),
      el('tbody', {}, ...e.members.map((m, k) => el('tr', { dataset: { index: m.index, state: m.state } },
        el('th', { scope: 'row' }, el('span', { class: 'swatch', style: `background:${RUN_COLORS[k % RUN_COLORS.length]}` }), `#${m.index}`),
        el('td', { class: 'num' }, String(m.seed)),
        el('td', { class: 'member-state' }, stateChip(m.state)),
        el('td', {}, m.job_id ?? '—'),
        el('td', { class: 'member-run' }, m.run_id ? el('a', { href: `#/runs/${m.run_id}` }, `#${m.run_id}`) : '—'),
        ...(e.executor === 'slurm' ? [el('td', {}, m.slurm_task ?? '—'), el('td', { class: 'num' }, m.slurm_restarts ?? '—')] : []))))));
    const finished = e.members.filter((m) => m.run_id && m.run_status === 'succeeded').map((m) => m.run_id).join(',');
    if (finished && finished !== state.statsFor) {
      state.statsFor = finished;
      loadStats();
    }
    return e.members.some((m) => ACTIVE.has(m.state));
  }

  async function loadStats() {
    const asked = state.statsFor;
    let stats;
    try {
      stats = await api.ensembleStats(id, { phase });
    } catch (e) {
      if (!state.stopped) spread.replaceChildren(errorBox(e, 'Ensemble statistics'));
      return;
    }
    if (state.stopped || asked !== state.statsFor) return;
    const pooled = stats.pooled;
    // Each finished member's own densities, drawn faintly behind the pooled points.
    const memberRows = (stats.members ?? []).map((m, k) => ({ m, color: tint(RUN_COLORS[k % RUN_COLORS.length]) })).filter(({ m }) => m.in_stats);
    const memberStats = await Promise.allSettled(memberRows.map(({ m }) => api.stats(m.run_id, { phase, tc: stats.tc ?? undefined })));
    if (state.stopped || asked !== state.statsFor) return;
    memberErrors.replaceChildren(...memberStats.flatMap((a, k) => (a.status === 'rejected' ? [errorBox(a.reason, `Member run ${memberRows[k].m.run_id}`)] : [])));
    for (const f of figs) {
      const quantity = statsQuantity(pooled, phase, f.q);
      const b = bins(quantity);
      const fit = fitOf(quantity);
      const behind = memberRows.flatMap(({ m, color }, k) => {
        if (memberStats[k].status !== 'fulfilled') return [];
        const mb = bins(statsQuantity(memberStats[k].value, phase, f.q));
        return mb.length ? [{ label: `member #${m.index} (${int(mb.reduce((s, x) => s + (x.count ?? 0), 0))})`, color, bins: mb, faint: true }] : [];
      });
      if (!b.length) emptyPlot(f.plot, `No ${f.q.symbol} values in the pooled bursts.`);
      else drawDensity(f.plot, {
        symbol: f.q.symbol, unit: f.q.key === 'size' ? 'broken beams' : f.q.key === 'energy' ? 'E_b R_min³' : '', time: f.q.time, tc: stats.tc ?? undefined,
        series: [...behind, { label: `pooled (${int(b.reduce((s, x) => s + (x.count ?? 0), 0))})`, color: POOLED.points, bins: b,
          fitPoints: fittedDensity(fit, b), fitColor: POOLED.fit,
          fitLabel: fitLegend(fit, 'pooled fit', f.q.exponent), fitText: fitAnnotation(fit, f.q.exponent) }],
      });
      f.plot.dataset.members = String(behind.length);
    }
    const block = stats.spread?.[phase];
    const rows = QUANTITIES.map((q) => {
      const s = block?.[q.key];
      return el('tr', { dataset: { quantity: q.key } },
        el('th', { scope: 'row' }, `${q.exponent} (${q.symbol})`),
        exponentCell(fitOf(statsQuantity(pooled, phase, q)), 'pooled'),
        el('td', { class: 'num member-mean' }, s && Number.isFinite(s.exponent?.mean) ? num(s.exponent.mean, 3) : '—'),
        el('td', { class: 'num member-sd' }, s && Number.isFinite(s.exponent?.sd) ? num(s.exponent.sd, 3) : '—'),
        el('td', { class: 'num member-n' }, s ? String(s.exponent.n) : '0'),
        el('td', { class: 'num member-excluded' }, s ? String(s.exponent.excluded ?? 0) : '0'),
        el('td', { class: 'member-values' }, s ? s.exponent.values.map((v) => num(v, 3)).join(', ') : ''),
        spreadCell(s?.alpha));
    });
    const scalingRows = SCALINGS.map((sc) => {
      const key = sc.key ?? (sc.exponent.includes('E') ? 'energy_vs_size' : 'duration_vs_size');
      const s = block?.[key];
      return el('tr', { dataset: { quantity: key } },
        el('th', { scope: 'row' }, sc.exponent),
        el('td', { class: 'num pooled' }, s && Number.isFinite(s.pooled_exponent) ? withError(s.pooled_exponent, s.pooled_exponent_err) : '—'),
        el('td', { class: 'num member-mean' }, s && Number.isFinite(s.exponent?.mean) ? num(s.exponent.mean, 3) : '—'),
        el('td', { class: 'num member-sd' }, s && Number.isFinite(s.exponent?.sd) ? num(s.exponent.sd, 3) : '—'),
        el('td', { class: 'num member-n' }, s ? String(s.exponent.n) : '0'),
        el('td', { class: 'num member-excluded' }, '—'),
        el('td', { class: 'member-values' }, s ? s.exponent.values.map((v) => num(v, 3)).join(', ') : ''),
        el('td', {}, ''));
    });
    spread.replaceChildren(el('table', { class: 'fit-table', id: 'ensemble-spread', dataset: { runs: stats.runs.join(',') } },
      el('thead', {}, el('tr', {}, el('th', {}, 'exponent'), el('th', { class: 'num' }, 'pooled fit'),
        el('th', { class: 'num' }, 'members: mean'), el('th', { class: 'num' }, 'sd'), el('th', { class: 'num' }, 'n'),
        el('th', { class: 'num', title: 'members whose fit the service marks unreliable: not in the mean and sd' }, 'left out (unreliable)'),
        el('th', {}, 'each member'), el('th', { class: 'num' }, 'pure power law α (mean ± sd)'))),
      el('tbody', {}, ...rows, ...scalingRows)));
    spread.dataset.state = 'drawn';
  }

  async function poll() {
    try {
      const e = await api.ensemble(id);
      if (state.stopped) return;
      const active = drawMembers(e);
      if (active) state.timer = setTimeout(poll, 2000);
    } catch (e) {
      if (!state.stopped) head.replaceChildren(errorBox(e, `Ensemble ${id}`));
    }
  }
  for (const p of plots) emptyPlot(p, 'Waiting for a finished member…');
  poll();
  return () => {
    state.stopped = true;
    clearTimeout(state.timer);
    for (const p of plots) disposePlot(p);
  };
}
