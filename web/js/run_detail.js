// #/runs/<id>[?tc=T] — one run: its summary, σ(ε) with the bursts (the paper’s Fig. 2), the four
// log-log densities with their fits (Fig. 3) and ⟨E⟩, ⟨T⟩ against Δ (Fig. 4a). Every section
// loads on its own, so one failing endpoint shows its error without hiding the others.
import { allBursts, api } from './api.js';
import { date, el, errorBox, int, num, pct, withError } from './format.js';
import { exponentCell, fitAnnotation, fitLegend } from './fit_display.js';
import { fittedDensity, scalingLine } from './fitcurve.js';
import {
  ACTIVE_STATES, QUANTITIES, SCALINGS, bins, curveColumns, fitOf, jobFields, latestJobByRun, peakStrainOf,
  powerLawOf, runFields, scalingOf, statsQuantity, timeKeeping,
} from './model.js';
import { mountCascade } from './cascade3d.js';
import { downloadsPanel } from './downloads.js';
import {
  COLORS, disposePlot, drawBValues, drawCurveWithBursts, drawDensity, drawInverseRate, drawOmori, drawScaling, emptyPlot, setStrainCursor,
} from './plots.js';
import { poll } from './poller.js';
import { jobProgress, stateBadge } from './progress.js';

const PHASES = [
  { key: 'pre', label: 'pre-peak', color: COLORS.pre, dash: undefined },
  { key: 'post', label: 'post-peak', color: COLORS.post, dash: [6, 4] },
];

function figure(id, title, caption, ...extra) {
  const plot = el('div', { class: 'plot', id: `plot-${id}`, dataset: { state: 'loading' } }, el('div', { class: 'plot-empty' }, 'Loading…'));
  const node = el('figure', { class: 'fig', id: `fig-${id}` }, el('figcaption', {}, el('strong', {}, title), caption ? ` — ${caption}` : ''),
    ...extra, plot);
  return { node, plot };
}

function summaryItem(label, value, title) {
  return el('div', { class: 'summary-item', title }, el('div', { class: 'summary-label' }, label), el('div', { class: 'summary-value' }, value));
}

function fitTable(q, perPhase) {
  const notes = perPhase.filter(({ fit }) => fit && !fit.reliable).map(({ phase, fit }) => el('tr', { class: 'unreliable-note' },
    el('td', { colspan: 7 }, `${phase.label}: unreliable fit, not shown — ${fit.unreliable.join('; ')}`)));
  const rows = perPhase.map(({ phase, fit, pl, nTotal }) => el('tr', {},
    el('th', { scope: 'row' }, el('span', { class: 'swatch', style: `background:${phase.color}` }), phase.label),
    exponentCell(fit),
    el('td', { class: 'num', title: fit?.cutoffAtBound ? `the fit's cutoff reached its bound (${num(fit.cutoff, 3)}): none within the data` : null },
      fit && fit.reliable ? (fit.cutoffAtBound ? 'not resolved' : withError(fit.cutoff, fit.cutoffErr)) : '—'),
    el('td', { class: 'num' }, fit && fit.reliable ? withError(fit.shape, fit.shapeErr) : '—'),
    el('td', { class: 'num' }, fit ? num(fit.xmin, 3) : '—'),
    el('td', { class: 'num' }, fit ? `${int(fit.n)}${nTotal ? ` / ${int(nTotal)}` : ''}` : nTotal ? `— / ${int(nTotal)}` : '—'),
    el('td', { class: 'num', title: pl ? `x_min = ${num(pl.xmin, 3)}, KS distance D = ${num(pl.D, 3)}` : null }, pl ? withError(pl.alpha, pl.sigma) : '—')));
  return el('table', { class: 'fit-table' },
    el('thead', {}, el('tr', {}, el('th', {}, 'phase'), el('th', { class: 'num' }, q.exponent), el('th', { class: 'num' }, q.cutoff),
      el('th', { class: 'num' }, q.shape), el('th', { class: 'num' }, 'x_min'), el('th', { class: 'num', title: 'fitted (x ≥ x_min) / all' }, 'n fitted'),
      el('th', { class: 'num', title: 'pure power law, as the Python powerlaw package: alpha ± sigma, KS distance D' }, 'pure PL α'))),
    el('tbody', {}, ...rows),
    notes.length ? el('tfoot', {}, ...notes) : '');
}

export function mountRunDetail(view, { id, params }) {
  const tcParam = params.get('tc');
  const state = { run: null, job: null, stopped: false };
  let lastCurveDraw = 0;
  const isActive = () => Boolean(state.job && ACTIVE_STATES.has(jobFields.state(state.job)));

  const header = el('div', { class: 'panel-head' }, el('h1', {}, `Run #${id}`));
  const headerErr = el('div');
  const progressSlot = el('div', { class: 'detail-progress' });
  const summary = el('div', { class: 'summary' });
  const configBox = el('details', { class: 'config' }, el('summary', {}, 'Configuration (as stored)'), el('pre', {}, '…'));
  const tcInput = el('input', { type: 'number', min: '0', step: 'any', id: 'tc-input', value: tcParam ?? '', placeholder: '', 'aria-label': 't_c in steps' });
  const tcForm = el('form', { class: 'tc-form', onsubmit: (ev) => {
    ev.preventDefault();
    const v = tcInput.value.trim();
    location.hash = `#/runs/${encodeURIComponent(id)}${v ? `?tc=${encodeURIComponent(v)}` : ''}`;
  } }, el('label', { for: 'tc-input' }, 'Correlation time t_c [steps] '), tcInput, el('button', { type: 'submit' }, 'Recompute bursts'),
  el('span', { class: 'muted' }, ' bursts and statistics are projections of the break events, recomputed for any t_c'));

  const logToggle = el('input', { type: 'checkbox', id: 'log-sizes' });
  const fig2 = figure('curve', 'Constitutive curve σ(ε) and burst sizes Δ', 'red bars: size of each burst at the strain of its first break; blue: centred moving average over 50 consecutive bursts (fewer for small runs); dashed: peak ε_c (cf. the paper’s Fig. 2)',
    el('label', { class: 'toggle' }, logToggle, ' logarithmic Δ axis'));
  const fig2note = el('div', { class: 'fig-note' });
  fig2.node.append(fig2note);
  const fig3 = QUANTITIES.map((q) => {
    const f = figure(q.key, `p(${q.symbol}) — ${q.title.toLowerCase()}`, null);
    const table = el('div', { class: 'fit-slot' });
    f.node.append(table);
    return { q, ...f, table };
  });
  const fig4 = figure('scaling', '⟨E⟩ and ⟨T⟩ against burst size Δ', 'binned means with the fitted power laws ⟨E⟩ ∝ Δ^ν_E, ⟨T⟩ ∝ Δ^ν_T (cf. the paper’s Fig. 4a)');
  const fig4table = el('div', { class: 'fit-slot' });
  const statsErrors = el('div');
  fig4.node.append(fig4table);
  const rawLinks = el('p', { class: 'raw-links muted' }, 'JSON: ',
    ...[['run', `runs/${id}`], ['curve', `runs/${id}/curve`], ['bursts', `runs/${id}/bursts${tcParam ? `?tc=${tcParam}` : ''}`],
      ['stats', `runs/${id}/stats${tcParam ? `?tc=${tcParam}` : ''}`]].flatMap(([t, href], i) => [i ? ' · ' : '', el('a', { href }, t)]));

  // Before the failure (docs/model.md §8.7): b(ε) under σ(ε), the stacked Omori rates, the inverse rate with the forecasts.
  const figB = figure('bvalue', 'Gutenberg–Richter b along the loading', 'Aki–Utsu b in windows of consecutive bursts above the completeness magnitude, ±1σ (Shi–Bolt); grey: σ(ε)');
  const figOmori = figure('omori', 'Stacked Omori–Utsu rates', 'bursts per unit delay and main event after (aftershocks) and before (foreshocks) the large bursts, after as many random bursts (the control: what a changing background rate alone gives), and before the stress peak; lines: maximum-likelihood K/(τ + c)^p');
  const figFfm = figure('ffm', 'Failure forecast method', 'inverse burst rate (left) and the failure point forecast from it at each moment (right, Voight’s α = 2: a line through the last inverse rates, extrapolated to zero)');
  const precursorSummary = el('div', { class: 'fit-slot', id: 'precursor-summary' });
  const precursorSection = el('section', { class: 'panel', id: 'precursors' }, el('h2', {}, 'Before the failure'),
    precursorSummary, figB.node, el('div', { class: 'grid2' }, figOmori.node, figFfm.node));

  const cascadeSlot = el('div', { class: 'cascade', id: 'cascade' });
  const downloadsSlot = el('section', { class: 'panel', id: 'downloads' });
  let cascade = null;

  view.replaceChildren(
    el('p', { class: 'crumbs' }, el('a', { href: '#/runs' }, '← all runs')),
    el('section', { class: 'panel' }, header, headerErr, progressSlot, summary, configBox, tcForm, rawLinks),
    el('section', { class: 'panel' }, fig2.node),
    el('section', { class: 'panel', id: 'fig-cascade' }, el('h2', {}, 'The cascade in 3D'),
      el('p', { class: 'muted' }, 'Every break event at its position in the sample (the midpoint of its beam), inside the outline of the cylinder and its clamped layers (shaded). Move the slider or press play to grow the cloud as the loading proceeds; the σ(ε) plot above follows with its cursor.'),
      cascadeSlot),
    el('section', { class: 'panel' }, el('h2', {}, 'Burst statistics'),
      el('p', { class: 'muted' }, 'Log-binned probability densities before and after the stress peak, with maximum-likelihood fits of p(x) ∝ x^−a exp[−(x/x*)^c] on x ≥ x_min (cf. the paper’s Fig. 3). Durations and waiting times in steps (bottom axis) and in units of t_c (top axis).'),
      statsErrors,
      el('div', { class: 'grid2' }, ...fig3.map((f) => f.node))),
    el('section', { class: 'panel' }, fig4.node),
    precursorSection,
    downloadsSlot,
  );

  let curve = null;
  let bursts = null;
  let burstsError = null;
  let curveError = null;

  function tcValue() {
    const fromParam = Number(tcParam);
    if (tcParam && Number.isFinite(fromParam)) return fromParam;
    return state.run ? runFields.tc(state.run) : undefined;
  }

  function renderSummary() {
    const r = state.run;
    if (!r) return;
    header.replaceChildren(el('h1', {}, `Run #${id}`), el('span', { class: 'kind' }, runFields.kind(r) ?? ''),
      stateBadge(state.job && ACTIVE_STATES.has(jobFields.state(state.job)) ? jobFields.state(state.job) : runFields.status(r)));
    const showJob = state.job && (ACTIVE_STATES.has(jobFields.state(state.job)) || jobFields.state(state.job) === 'failed');
    progressSlot.replaceChildren(showJob ? jobProgress(state.job, { onCancel: cancel, badge: false }) : '');
    const items = [
      summaryItem('particles N', int(runFields.particles(r))),
      summaryItem('beams', int(runFields.beams(r))),
      summaryItem('porosity', num(runFields.porosity(r), 3)),
      summaryItem('mean contacts', num(runFields.meanContacts(r), 3)),
      summaryItem('peak stress σ_c', num(runFields.peakStress(r), 4), 'in units of the beam Young modulus E_b'),
      summaryItem('peak strain ε_c', num(runFields.peakStrain(r), 4)),
      summaryItem('break events', int(runFields.breaks(r))),
      bursts && !burstsError
        ? summaryItem(tcParam ? `bursts at t_c = ${num(tcValue(), 3)}` : 'bursts', int(bursts.length), 'the catalogue drawn below')
        : summaryItem('bursts', int(runFields.bursts(r)), 'at the run’s stored t_c'),
      summaryItem(`t_c [${runFields.timeUnit(r) === 'step' ? 'steps' : runFields.timeUnit(r)}]`, num(tcValue(), 3)),
    ];
    const time = timeKeeping(r);
    if (time) {
      items.push(summaryItem('time keeping', time,
        'physical: t_c is the wave crossing time of D0/2; adiabatic: the platen stands still while a burst runs (docs/model.md §6.2, §6.5)'));
    }
    if (runFields.created(r)) items.push(summaryItem('created', date(runFields.created(r))));
    if (runFields.finished(r)) items.push(summaryItem('finished', date(runFields.finished(r))));
    if (runFields.sampleReused(r)) items.push(summaryItem('sample', 'reused from the store'));
    const reason = runFields.reason(r);
    if (reason && runFields.status(r) !== 'succeeded') {
      items.push(summaryItem('reason', typeof reason === 'string' ? reason : JSON.stringify(reason)));
    }
    if (bursts && bursts.length) {
      const post = bursts.filter((b) => b.phase === 'post');
      const broken = bursts.reduce((s, b) => s + (Number(b.size) || 0), 0);
      const brokenPost = post.reduce((s, b) => s + (Number(b.size) || 0), 0);
      if (bursts.some((b) => b.phase)) {
        items.push(summaryItem('post-peak share', `${pct(post.length / bursts.length)} of bursts, ${pct(broken ? brokenPost / broken : NaN)} of breaks`,
          'the paper: ≈3 % of bursts, ≈12 % of broken beams'));
      }
    }
    summary.replaceChildren(...items);
    const cfg = runFields.config(r);
    configBox.querySelector('pre').textContent = cfg === undefined ? '(not in the answer)' : JSON.stringify(cfg, null, 2);
    if (!tcInput.value && Number.isFinite(runFields.tc(r))) tcInput.placeholder = String(runFields.tc(r));
  }

  const isImported = () => runFields.kind(state.run ?? {}) === 'imported';

  function drawFig2() {
    if (isImported()) {
      emptyPlot(fig2.plot, 'An imported catalogue has no constitutive curve and no strain; its bursts are in the statistics below.');
    } else if (curveError && burstsError) {
      emptyPlot(fig2.plot, 'Neither the curve nor the bursts could be read.');
    } else if (curve || bursts) {
      drawCurveWithBursts(fig2.plot, curve ?? curveColumns([]), bursts ?? [], {
        peakStrain: runFields.peakStrain(state.run ?? {}), logSizes: logToggle.checked,
      });
    }
    fig2note.replaceChildren(...[curveError && errorBox(curveError, 'Curve'), burstsError && errorBox(burstsError, 'Bursts')].filter(Boolean),
      curve && bursts ? el('span', { class: 'muted' }, `${int(curve.strain.length)} curve points, ${int(bursts.length)} bursts`) : '');
  }
  logToggle.addEventListener('change', drawFig2);

  async function loadCurveAndBursts() {
    const tc = tcValue();
    const [c, b] = await Promise.allSettled([isImported() ? [] : api.curve(id), allBursts(id, { tc: tcParam ? tc : undefined })]);
    if (c.status === 'fulfilled') { curve = curveColumns(c.value); curveError = null; } else curveError = c.reason;
    if (b.status === 'fulfilled') { bursts = b.value; burstsError = null; } else burstsError = b.reason;
    if (bursts) cascade?.setBursts(bursts);
    lastCurveDraw = Date.now();
    drawFig2();
    renderSummary();
  }

  async function loadStats() {
    const phases = isImported() ? [{ key: 'all', label: 'all bursts', color: COLORS.pre }] : PHASES;
    const tc = tcParam ? tcValue() : undefined;
    const answers = await Promise.allSettled(phases.map((p) => api.stats(id, { tc, phase: p.key })));
    const failures = answers.filter((a) => a.status === 'rejected').map((a) => a.reason);
    const statsTc = tcValue();
    let peakFromStats;
    for (const f of fig3) {
      const perPhase = [];
      const series = [];
      phases.forEach((phase, i) => {
        if (answers[i].status !== 'fulfilled') return;
        const stats = answers[i].value;
        peakFromStats ??= peakStrainOf(stats);
        const quantity = statsQuantity(stats, phase.key, f.q);
        const b = bins(quantity);
        const fit = fitOf(quantity);
        const nTotal = b.reduce((s, x) => s + (x.count ?? 0), 0) || undefined;
        perPhase.push({ phase, fit, pl: powerLawOf(quantity), nTotal });
        series.push({
          label: `${phase.label} (${int(nTotal)})`, color: phase.color, bins: b,
          fitPoints: fittedDensity(fit, b), fitColor: phase.color, dash: phase.dash,
          fitLabel: fitLegend(fit, `fit ${phase.label}`, f.q.exponent),
          fitText: fitAnnotation(fit, f.q.exponent),
        });
      });
      if (!series.length) emptyPlot(f.plot, 'Statistics could not be read.');
      else drawDensity(f.plot, { symbol: f.q.symbol, unit: f.q.key === 'size' ? 'broken beams' : f.q.key === 'energy' ? 'E_b R_min³' : '',
        series, time: f.q.time, tc: statsTc, timeUnit: runFields.timeUnit(state.run ?? {}) });
      f.table.replaceChildren(perPhase.length ? fitTable(f.q, perPhase) : '');
    }
    // Fig. 4a
    const series = [];
    const rows = [];
    phases.forEach((phase, i) => {
      if (answers[i].status !== 'fulfilled') return;
      for (const s of SCALINGS) {
        const sc = scalingOf(answers[i].value, phase.key, s);
        if (!sc) continue;
        const isT = s.key === 'duration_vs_size';
        series.push({ label: `${s.symbol} ${phase.label}`, color: isT ? shade(phase.color) : phase.color, axis: isT ? 'T' : 'E',
          points: sc.points, line: scalingLine(sc), dash: phase.dash,
          lineLabel: `${s.exponent} = ${withError(sc.exponent, sc.exponentErr)} (${phase.label})`,
          lineText: Number.isFinite(sc.exponent) ? `${s.exponent} = ${num(sc.exponent, 3)}` : '' });
        rows.push(el('tr', {}, el('th', { scope: 'row' }, `${s.symbol}(Δ)`), el('td', {}, phase.label),
          el('td', { class: 'num exponent' }, `${s.exponent} = ${withError(sc.exponent, sc.exponentErr)}`),
          el('td', { class: 'num' }, Number.isFinite(sc.xmin) || Number.isFinite(sc.xmax) ? `${num(sc.xmin, 3)} … ${num(sc.xmax, 3)}` : '—')));
      }
    });
    drawScaling(fig4.plot, { series, tc: statsTc, timeUnit: runFields.timeUnit(state.run ?? {}) });
    statsErrors.replaceChildren(...failures.map((e) => errorBox(e, 'Stats')));
    fig4table.replaceChildren(rows.length
      ? el('table', { class: 'fit-table' }, el('thead', {}, el('tr', {}, el('th', {}, 'relation'), el('th', {}, 'phase'),
        el('th', { class: 'num' }, 'exponent'), el('th', { class: 'num' }, 'fit range Δ'))), el('tbody', {}, ...rows))
      : '');
    if (Number.isFinite(peakFromStats) && state.run && !Number.isFinite(runFields.peakStrain(state.run))) {
      state.run = { ...state.run, peak_strain: peakFromStats };
      drawFig2();
    }
  }

  async function loadPrecursors() {
    const plots = [figB.plot, figOmori.plot, figFfm.plot];
    let a;
    try {
      a = await api.precursors(id, { tc: tcParam ? tcValue() : undefined });
    } catch (e) {
      precursorSummary.replaceChildren(errorBox(e, 'Precursors'));
      for (const p of plots) emptyPlot(p, 'The precursor analysis could not be read.');
      return;
    }
    const axis = a.forecast?.axis ?? 'time';
    const unit = runFields.timeUnit(state.run ?? {});
    const xLabel = axis === 'strain' ? 'strain ε' : `time [${unit === 'step' ? 'steps Δt' : unit}]`;
    const run = a.b_windows?.runs?.[0];
    const windows = (run?.windows ?? []).map((w) => ({ x: run.trend_axis === 'strain' ? w.strain_mean : w.t_mean, b: w.b, err: w.b_err }));
    drawBValues(figB.plot, { windows, curve: run?.trend_axis === 'strain' ? curve : null, xLabel: run?.trend_axis === 'strain' ? 'strain ε' : xLabel });
    const om = a.omori ?? {};
    const kinds = [['aftershocks', 'after', COLORS.pre], ['aftershocks_control', 'after random bursts (control)', '#999999'],
      ['foreshocks', 'before', COLORS.post], ['before_peak', 'before the peak', '#2ca02c']];
    drawOmori(figOmori.plot, { timeUnit: unit, series: kinds.filter(([k]) => om[k]).map(([k, label, color]) => ({
      label, color, bins: om[k].rate ?? [], fit: om[k].fit })) });
    const fr = a.forecast?.runs?.[0];
    drawInverseRate(figFfm.plot, { points: fr?.points ?? [], forecasts: fr?.forecasts ?? [], actual: fr?.actual, xLabel });
    const c = a.completeness ?? {};
    const b = (ph) => (a.b?.[ph] ? withError(a.b[ph].b, a.b[ph].b_err) : '—');
    const p = (k) => (om[k]?.fit ? withError(om[k].fit.p, om[k].fit.p_err) : '—');
    const close = a.forecast?.by_lead?.find((x) => x.forecasts > 0);
    precursorSummary.replaceChildren(el('table', { class: 'fit-table' },
      el('thead', {}, el('tr', {}, ...['Mc', 'b all', 'b pre', 'b post', 'Omori p (after)', 'p (before)', 'main events',
        'FFM |error| (closest lead)'].map((h) => el('th', { class: 'num' }, h)))),
      el('tbody', {}, el('tr', {}, el('td', { class: 'num', title: `maximum curvature ${num(c.mc_maxc, 3)} + ${num(c.correction, 2)}; GFT R = ${num(c.gft_r, 3)} %` }, num(c.mc, 3)),
        el('td', { class: 'num' }, b('all')), el('td', { class: 'num' }, b('pre')), el('td', { class: 'num' }, b('post')),
        el('td', { class: 'num' }, p('aftershocks')), el('td', { class: 'num' }, p('foreshocks')), el('td', { class: 'num' }, int(om.main_events)),
        el('td', { class: 'num', title: close ? `lead ${close.lead_lo}–${close.lead_hi} of the failure point; naive ${pct(close.naive_abs_rel_error)}` : null },
          close ? pct(close.ffm_abs_rel_error) : '—')))));
  }

  async function cancel(job) {
    const wasActive = isActive();
    try {
      await api.cancelJob(jobFields.id(job));
    } catch (e) {
      headerErr.replaceChildren(errorBox(e, 'Cancel'));
    }
    await refreshJob();
    // A job that stopped at once leaves the poller nothing to notice: reload the run here.
    if (wasActive && !isActive()) await loadAll();
  }

  async function refreshJob() {
    try {
      const jobs = await api.jobs();
      state.job = latestJobByRun(jobs).get(String(id)) ?? null;
    } catch (e) {
      headerErr.replaceChildren(errorBox(e, 'Jobs'));
    }
    renderSummary();
  }

  async function loadAll() {
    try {
      state.run = await api.run(id);
      headerErr.replaceChildren();
    } catch (e) {
      headerErr.replaceChildren(errorBox(e, `Run ${id}`));
      for (const p of [fig2.plot, fig4.plot, figB.plot, figOmori.plot, figFfm.plot, ...fig3.map((f) => f.plot)]) emptyPlot(p, 'The run could not be read.');
      return;
    }
    await refreshJob();
    renderSummary();
    if (state.stopped) return;
    // Mounted anew whenever the whole run is (re)read: a finished job brings its sample and events.
    cascade?.dispose();
    cascade = mountCascade(cascadeSlot, { runId: id, run: state.run, pageSize: params.get('events_page'), onProgress: (v) => setStrainCursor(fig2.plot, v) });
    downloadsSlot.replaceChildren(...downloadsPanel(id, state.run, { tc: tcParam ? tcValue() : undefined }));
    await Promise.all([loadCurveAndBursts().then(loadPrecursors), loadStats()]);
  }

  // While the run's job is active: its progress every 1.5 s, the curve so far every 6 s, and
  // everything once more when it ends.
  const poller = poll(async () => {
    const wasActive = isActive();
    await refreshJob();
    if (state.stopped) return;
    if (wasActive && !isActive()) await loadAll();
    else if (Date.now() - lastCurveDraw > 6000) {
      try { state.run = await api.run(id); } catch { /* the header keeps the last good summary */ }
      await loadCurveAndBursts();
    }
  }, { interval: 1500, wanted: isActive });
  loadAll().then(() => { if (isActive()) poller.start(); });
  return () => {
    state.stopped = true;
    poller.stop();
    cascade?.dispose();
    for (const p of [fig2.plot, fig4.plot, figB.plot, figOmori.plot, figFfm.plot, ...fig3.map((f) => f.plot)]) disposePlot(p);
  };
}

// The ⟨T⟩ series use a darker tone of the phase colour, so the two relations stay apart.
function shade(hex) {
  const n = parseInt(hex.slice(1), 16);
  const f = (v) => Math.round(v * 0.6).toString(16).padStart(2, '0');
  return `#${f((n >> 16) & 255)}${f((n >> 8) & 255)}${f(n & 255)}`;
}
