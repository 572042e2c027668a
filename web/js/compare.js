// #/compare?runs=1,2[,…][&phase=pre|post|all] — several runs side by side: their σ(ε) curves on
// one plot, p(Δ), p(E), p(T), p(t_w) overlaid with the fitted curves, and one table of their
// exponents. Each run keeps one colour throughout; imported catalogues have no curve and no
// peak, so they always contribute all their bursts.
import { ApiError, api } from './api.js';
import { compareHash, parseRunIds } from './compare_route.js';
import { RUN_COLORS } from './colors.js';
import { el, errorBox, int, num, withError } from './format.js';
import { exponentCell, fitLegend } from './fit_display.js';
import { fittedDensity } from './fitcurve.js';
import { QUANTITIES, SCALINGS, bins, collapseOf, curveColumns, fitOf, runFields, scalingOf, statsQuantity } from './model.js';
import { disposePlot, drawCurves, drawDensity, emptyPlot } from './plots.js';

const PHASES = { pre: 'pre-peak', post: 'post-peak', all: 'all bursts' };

export { compareHash, parseRunIds } from './compare_route.js';

function figure(id, title) {
  const plot = el('div', { class: 'plot', id: `cmp-plot-${id}`, dataset: { state: 'loading' } }, el('div', { class: 'plot-empty' }, 'Loading…'));
  return { node: el('figure', { class: 'fig', id: `cmp-fig-${id}` }, el('figcaption', {}, el('strong', {}, title)), plot), plot };
}

function phaseFor(run, phase) {
  return runFields.kind(run) === 'imported' ? 'all' : phase;
}

export function mountCompare(view, { params }) {
  const ids = parseRunIds(params.get('runs'));
  const phase = Object.hasOwn(PHASES, params.get('phase') ?? '') ? params.get('phase') : 'pre';
  const colourOf = new Map(ids.map((id, k) => [id, RUN_COLORS[k % RUN_COLORS.length]]));
  const state = { stopped: false };

  const phaseSelect = el('select', { id: 'compare-phase', 'aria-label': 'which bursts' },
    ...Object.entries(PHASES).map(([k, label]) => el('option', { value: k, selected: k === phase }, label)));
  phaseSelect.addEventListener('change', () => { location.hash = compareHash(ids, phaseSelect.value); });
  const legend = el('div', { class: 'compare-legend', id: 'compare-legend' });
  const errors = el('div');
  const table = el('div', { class: 'fit-slot', id: 'compare-table' });
  const curveFig = figure('curve', 'Constitutive curves σ(ε)');
  const densityFigs = QUANTITIES.map((q) => ({ q, ...figure(q.key, `p(${q.symbol}) — ${q.title.toLowerCase()}`) }));
  const scalingFig = figure('scaling', 'Collapse of p_N(Δ)');
  const picker = el('details', { class: 'compare-picker' }, el('summary', {}, 'Choose runs…'), el('p', { class: 'muted' }, 'Loading runs…'));

  view.replaceChildren(
    el('p', { class: 'crumbs' }, el('a', { href: '#/runs' }, '← all runs')),
    el('section', { class: 'panel' },
      el('div', { class: 'panel-head' }, el('h1', {}, 'Runs side by side'),
        el('label', {}, 'bursts: ', phaseSelect)),
      legend, picker, errors),
    el('section', { class: 'panel' }, curveFig.node),
    el('section', { class: 'panel' }, el('h2', {}, 'Burst statistics'),
      el('p', { class: 'muted' }, 'Log-binned densities (points) with each run’s maximum-likelihood fit (lines), in the run’s colour. Times in each run’s own unit.'),
      el('div', { class: 'grid2' }, ...densityFigs.map((f) => f.node))),
    el('section', { class: 'panel' }, el('h2', {}, 'Exponents'), table),
    el('section', { class: 'panel' }, el('h2', {}, 'Finite-size scaling'),
      el('p', { class: 'muted' }, 'Pre-peak size densities of the runs, grouped by N, collapsed as Δ^τ p_N(Δ) = F(Δ/N^D) (docs/model.md §8.6).'),
      scalingFig.node),
  );
  const plots = [curveFig.plot, ...densityFigs.map((f) => f.plot), scalingFig.plot];

  if (ids.length === 0) {
    for (const p of plots) emptyPlot(p, 'No runs chosen: tick runs in the list, or choose them above.');
  }

  api.runs().then((all) => {
    if (state.stopped) return;
    const boxes = all.map((r) => {
      const id = String(runFields.id(r));
      return el('label', { class: 'picker-item' }, el('input', { type: 'checkbox', value: id, checked: ids.includes(id) }),
        ` #${id} ${runFields.kind(r) ?? ''} (${int(runFields.particles(r))} particles, ${int(runFields.breaks(r))} breaks)`);
    });
    const apply = el('button', { type: 'button', onclick: () => {
      const chosen = boxes.map((b) => b.querySelector('input')).filter((i) => i.checked).map((i) => i.value);
      location.hash = compareHash(chosen, phase);
    } }, 'Compare these');
    picker.replaceChildren(picker.querySelector('summary'), el('div', { class: 'picker-list' }, ...boxes), apply);
    if (ids.length === 0) picker.open = true;
  }).catch((e) => picker.replaceChildren(picker.querySelector('summary'), errorBox(e, 'Runs')));

  if (ids.length === 0) return () => { state.stopped = true; };

  drawCollapse(scalingFig, ids, state);

  // Each run's summary, curve and stats, each on its own so one failing run shows its error.
  Promise.all(ids.map(async (id) => {
    const run = await api.run(id);
    const p = phaseFor(run, phase);
    const [curve, stats] = await Promise.allSettled([
      runFields.kind(run) === 'imported' ? Promise.resolve([]) : api.curve(id),
      api.stats(id, { phase: p }),
    ]);
    return { id, run, phase: p, curve, stats };
  }).map((p, k) => p.catch((error) => ({ id: ids[k], error })))).then((results) => {
    if (state.stopped) return;
    const failures = [];
    for (const r of results) {
      if (r.error) failures.push(errorBox(r.error, `Run ${r.id}`));
      if (r.curve?.status === 'rejected') failures.push(errorBox(r.curve.reason, `Run ${r.id} curve`));
      if (r.stats?.status === 'rejected') failures.push(errorBox(r.stats.reason, `Run ${r.id} stats`));
    }
    errors.replaceChildren(...failures);
    const ok = results.filter((r) => !r.error);
    legend.replaceChildren(...ok.map((r) => el('span', { class: 'compare-chip', dataset: { run: r.id } },
      el('span', { class: 'swatch', style: `background:${colourOf.get(r.id)}` }),
      el('a', { href: `#/runs/${encodeURIComponent(r.id)}` }, `#${r.id}`),
      ` ${runFields.kind(r.run) ?? ''}, N = ${int(runFields.particles(r.run))}, ${PHASES[r.phase]}`)));

    drawCurves(curveFig.plot, ok.filter((r) => r.curve.status === 'fulfilled').map((r) => ({
      label: `#${r.id}`, color: colourOf.get(r.id), ...curveColumns(r.curve.value),
    })));

    const rows = ok.map((r) => ({ r, stats: r.stats.status === 'fulfilled' ? r.stats.value : null }));
    for (const f of densityFigs) {
      const series = rows.filter((x) => x.stats).map(({ r, stats }) => {
        const quantity = statsQuantity(stats, r.phase, f.q);
        const b = bins(quantity);
        const fit = fitOf(quantity);
        return {
          label: `#${r.id} (${int(b.reduce((s, x) => s + (x.count ?? 0), 0))})`, color: colourOf.get(r.id), bins: b,
          fitPoints: fittedDensity(fit, b), fitColor: colourOf.get(r.id),
          fitLabel: fitLegend(fit, `fit #${r.id}`, f.q.exponent),
          fitText: '',
        };
      });
      if (!series.length) emptyPlot(f.plot, 'No statistics could be read.');
      else drawDensity(f.plot, { symbol: f.q.symbol, unit: f.q.key === 'size' ? 'broken beams' : f.q.key === 'energy' ? 'E_b R_min³' : '', series, time: f.q.time });
    }

    table.replaceChildren(el('table', { class: 'fit-table', id: 'compare-exponents' },
      el('thead', {}, el('tr', {}, el('th', {}, 'run'), el('th', {}, 'bursts'), el('th', { class: 'num' }, 'N'),
        el('th', { class: 'num' }, 'peak σ_c'), el('th', { class: 'num' }, 'ε_c'),
        ...QUANTITIES.map((q) => el('th', { class: 'num', dataset: { quantity: q.key } }, `${q.exponent} (${q.symbol})`)),
        ...SCALINGS.map((s) => el('th', { class: 'num' }, s.exponent)))),
      el('tbody', {}, ...rows.map(({ r, stats }) => el('tr', { dataset: { run: r.id } },
        el('th', { scope: 'row' }, el('span', { class: 'swatch', style: `background:${colourOf.get(r.id)}` }), `#${r.id}`),
        el('td', {}, PHASES[r.phase]),
        el('td', { class: 'num' }, int(runFields.particles(r.run))),
        el('td', { class: 'num' }, num(runFields.peakStress(r.run), 4)),
        el('td', { class: 'num' }, num(runFields.peakStrain(r.run), 4)),
        ...QUANTITIES.map((q) => {
          const cell = exponentCell(stats ? fitOf(statsQuantity(stats, r.phase, q)) : undefined);
          cell.dataset.quantity = q.key;
          return cell;
        }),
        ...SCALINGS.map((s) => {
          const sc = stats ? scalingOf(stats, r.phase, s) : undefined;
          return el('td', { class: 'num scaling', dataset: { quantity: s.key } }, sc && Number.isFinite(sc.exponent) ? withError(sc.exponent, sc.exponentErr) : '—');
        }))))));
    view.querySelector('#compare-table').dataset.state = 'drawn';
  });

  return () => {
    state.stopped = true;
    for (const p of plots) disposePlot(p);
  };
}

// The collapse of the chosen runs. Runs of a single N (or imported ones) cannot be collapsed:
// the service says so with a 422, shown as the plot's note rather than as a failure.
function drawCollapse(fig, ids, state) {
  api.scaling(ids, { bootstrap: 20 }).then((answer) => {
    if (state.stopped) return;
    const c = collapseOf(answer);
    const caption = fig.node.querySelector('figcaption strong');
    caption.textContent = `Collapse of p_N(Δ): τ = ${withError(c.tau, c.tauErr)}, D = ${withError(c.d, c.dErr)}`;
    const series = c.series.map((s, k) => ({
      label: `N = ${int(s.particles)} (${s.runs} run${s.runs === 1 ? '' : 's'})`, color: RUN_COLORS[k % RUN_COLORS.length], bins: s.bins,
    }));
    drawDensity(fig.plot, { symbol: 'Δ/N^D', series, yLabel: 'Δ^τ p_N(Δ)' });
  }).catch((e) => {
    if (state.stopped) return;
    if (e instanceof ApiError && e.status === 422) {
      const reason = e.fieldErrors.map((f) => f.message).join('; ') || e.message;
      emptyPlot(fig.plot, `No collapse for these runs: ${reason}`);
    } else {
      fig.plot.replaceChildren(errorBox(e, 'Finite-size scaling'));
      fig.plot.dataset.state = 'failed';
    }
  });
}
