// The run's figures, drawn with uPlot (served by rockdem at /vendor/uplot, see web/README.md):
// σ(ε) with burst sizes as bars at their strain (the paper’s Fig. 2), log-log densities with the fits
// (Fig. 3), and ⟨E⟩, ⟨T⟩ against Δ (Fig. 4a). Each builder fills one container, records how many
// data points it drew in data-points (the browser test reads it), and follows the container's width.
import { COLORS } from './colors.js';
import { logTick, num } from './format.js';

// uPlot is loaded here, not imported statically: if it fails to load, this module (and the run's
// page with its figures and tables) still works, and every plot says why it is missing.
const UPLOT_PATH = '../vendor/uplot/uPlot.esm.js';
export let plotLibraryError = null;
const uPlot = await import(UPLOT_PATH).then((m) => m.default, (e) => {
  plotLibraryError = new Error(`the plot library (vendor/uplot/uPlot.esm.js) failed to load: ${e?.message ?? e}`);
  window.dispatchEvent(new CustomEvent('rockdem:load-failure', { detail: plotLibraryError }));
  return null;
});

// A plot that cannot be drawn without uPlot: says so, and marks the container for the tests.
function plotUnavailable(container) {
  disposePlot(container);
  container.dataset.points = '0';
  container.dataset.state = 'failed';
  container.replaceChildren();
  const note = document.createElement('div');
  note.className = 'plot-empty error-box';
  note.setAttribute('role', 'alert');
  note.textContent = `Plot not drawn: ${plotLibraryError.message}. The figures and tables beside it are unaffected.`;
  container.append(note);
}

export { COLORS };


const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
const LABEL_FONT = '13px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';

function axis(extra) {
  return {
    stroke: '#333',
    font: FONT,
    labelFont: LABEL_FONT,
    grid: { stroke: '#ececec', width: 1 },
    ticks: { stroke: '#c8c8c8', width: 1, size: 5 },
    ...extra,
  };
}

// Label powers of ten only (every k-th when the axis is short for them all), unless the axis
// spans less than two of them.
function logValues(u, splits, axisIdx) {
  const powers = splits.filter((v) => logTick(v) !== '');
  if (powers.length < 2) return splits.map((v) => num(v, 2));
  const vertical = u.axes[axisIdx].side % 2 === 1;
  const px = (vertical ? u.bbox.height : u.bbox.width) / devicePixelRatio;
  const room = Math.max(2, Math.floor(px / (vertical ? 22 : 45)));
  const stride = Math.max(1, Math.ceil(powers.length / room));
  return splits.map((v) => {
    const label = logTick(v);
    return label && Math.round(Math.log10(v)) % stride === 0 ? label : '';
  });
}

function linValues(digits) {
  return (u, splits) => splits.map((v) => (v === null ? '' : num(v, digits)));
}

// Vertical bars from the bottom of the scale up to each value: burst sizes at their strain.
function sticks(u, seriesIdx, idx0, idx1) {
  const s = u.series[seriesIdx];
  const xs = u.data[0];
  const ys = u.data[seriesIdx];
  const scale = u.scales[s.scale];
  const base = u.valToPos(scale.min, s.scale, true);
  const stroke = new Path2D();
  for (let i = idx0; i <= idx1; i++) {
    const v = ys[i];
    if (v === null || v === undefined) continue;
    const x = Math.round(u.valToPos(xs[i], 'x', true)) + 0.5;
    stroke.moveTo(x, base);
    stroke.lineTo(x, u.valToPos(v, s.scale, true));
  }
  return { stroke, fill: null, clip: null, band: null, gaps: null, flags: 0 };
}

const noPath = () => null;

// Simulated runs count time in integration steps; imported catalogues name their own unit.
function timeLabel(unit) {
  return unit === 'step' ? 'steps Δt' : unit;
}

function pointsSeries(label, color, size = 6) {
  return { label, stroke: color, fill: color, width: 0, paths: noPath, points: { show: true, size, fill: color, stroke: color, width: 1 } };
}

function lineSeries(label, color, { dash, width = 2 } = {}) {
  return { label, stroke: color, width, dash, spanGaps: true, points: { show: false } };
}

// Keeps a plot as wide as its container, and drops the old instance on redraw.
function mount(container, opts, data, pointCount) {
  disposePlot(container);
  container.replaceChildren();
  const width = Math.max(320, container.clientWidth || 640);
  const u = new uPlot({ ...opts, width }, data, container);
  container.__uplot = u;
  container.dataset.points = String(pointCount);
  container.dataset.state = 'drawn';
  const ro = new ResizeObserver(() => {
    const w = Math.max(320, container.clientWidth);
    if (Math.abs(w - u.width) > 4) u.setSize({ width: w, height: u.height });
  });
  ro.observe(container);
  container.__resize = ro;
  return u;
}

// Releases a plot's uPlot instance (its window listeners) and its resize observer.
export function disposePlot(container) {
  container.__uplot?.destroy();
  container.__resize?.disconnect();
  container.__uplot = null;
  container.__resize = null;
}

export function emptyPlot(container, message) {
  disposePlot(container);
  container.dataset.points = '0';
  container.dataset.state = 'empty';
  container.replaceChildren();
  const note = document.createElement('div');
  note.className = 'plot-empty';
  note.textContent = message;
  container.append(note);
}

// Centred moving average of the burst sizes over `window` consecutive bursts (the paper’s blue
// line, 50 bursts of ≈2000); null where the window does not fit.
function movingAverage(values, window) {
  const out = new Array(values.length).fill(null);
  const half = Math.floor(window / 2);
  let sum = 0;
  for (let i = 0; i < values.length; i++) {
    sum += values[i];
    if (i >= window) sum -= values[i - window];
    if (i >= window - 1) out[i - window + 1 + half] = sum / window;
  }
  return out;
}

// The paper’s window, shortened for small runs so the line still shows their trend.
function averageWindowFor(n, paperWindow) {
  return Math.max(1, Math.min(paperWindow, Math.max(5, Math.floor(n / 5)), n));
}

// The paper’s Fig. 2. curve: {strain, stress, broken}; bursts: [{strain, size}]; peakStrain marks ε_c.
export function drawCurveWithBursts(container, curve, bursts, { peakStrain, logSizes = false, averageWindow = 50 } = {}) {
  if (!uPlot) return plotUnavailable(container);
  const burstRows = bursts
    .map((b) => [Number(b.strain), Number(b.size)])
    .filter(([e, s]) => Number.isFinite(e) && s > 0)
    .sort((a, b) => a[0] - b[0]);
  if (!curve.strain.length && !burstRows.length) {
    emptyPlot(container, 'No curve points and no bursts stored for this run yet.');
    return;
  }
  const sizes = burstRows.map((r) => r[1]);
  const avgWindow = averageWindowFor(sizes.length, averageWindow);
  const avg = movingAverage(sizes, avgWindow);
  const joined = uPlot.join([
    [curve.strain, curve.stress],
    [burstRows.map((r) => r[0]), sizes, avg],
  ]);
  const maxSize = sizes.length ? Math.max(...sizes) : 1;
  const opts = {
    height: 380,
    title: '',
    cursor: { drag: { x: true, y: false }, points: { size: 6 } },
    scales: {
      x: { time: false },
      stress: { auto: true, range: (u, min, max) => [Math.min(0, min), max > 0 ? max * 1.05 : 1] },
      size: logSizes
        ? { distr: 3, log: 10, range: () => [0.8, Math.max(10, maxSize * 1.5)] }
        : { range: () => [0, Math.max(1, maxSize) * 1.05] },
    },
    axes: [
      axis({ label: 'axial strain ε', values: linValues(3) }),
      axis({ scale: 'stress', label: 'axial stress σ [E_b]', values: linValues(3), size: 60 }),
      axis({ scale: 'size', side: 1, label: 'burst size Δ [broken beams]', grid: { show: false },
        values: logSizes ? logValues : linValues(3), size: 55 }),
    ],
    series: [
      { label: 'ε', value: (u, v) => (v === null ? '—' : num(v, 4)) },
      { ...lineSeries('σ', COLORS.stress, { width: 1.75 }), scale: 'stress', value: (u, v) => (v === null ? '—' : num(v, 4)) },
      { label: 'Δ (burst)', scale: 'size', stroke: COLORS.burst, width: 2, paths: sticks, points: { show: false },
        value: (u, v) => (v === null ? '—' : String(v)) },
      { ...lineSeries(`⟨Δ⟩ over ${avgWindow} bursts`, COLORS.average, { width: 1.5 }), scale: 'size',
        value: (u, v) => (v === null ? '—' : num(v, 3)) },
    ],
    hooks: {
      draw: [
        (u) => {
          if (!Number.isFinite(peakStrain)) return;
          const x = u.valToPos(peakStrain, 'x', true);
          if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) return;
          const ctx = u.ctx;
          ctx.save();
          ctx.strokeStyle = COLORS.peak;
          ctx.setLineDash([5, 4]);
          ctx.lineWidth = 1;
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.fillStyle = COLORS.peak;
          ctx.font = FONT.replace('12px', `${Math.round(12 * devicePixelRatio)}px`);
          ctx.fillText(' ε_c', x, u.bbox.top + 14 * devicePixelRatio);
          ctx.restore();
        },
        (u) => drawStrainCursor(u, container.__strainCursor),
      ],
    },
  };
  mount(container, opts, joined, curve.strain.length + burstRows.length);
}

// The 3D view's strain as a vertical line on σ(ε), with the stress there.
function drawStrainCursor(u, strain) {
  if (!Number.isFinite(strain)) return;
  const x = u.valToPos(strain, 'x', true);
  if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
  const ctx = u.ctx;
  ctx.save();
  ctx.strokeStyle = COLORS.cursor;
  ctx.lineWidth = 2 * devicePixelRatio;
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.fillStyle = COLORS.cursor;
  ctx.font = FONT.replace('12px', `${Math.round(12 * devicePixelRatio)}px`);
  ctx.fillText(` ε = ${num(strain, 3)}`, x, u.bbox.top + u.bbox.height - 6 * devicePixelRatio);
  ctx.restore();
}

// Moves the cursor of a σ(ε) plot drawn by drawCurveWithBursts (NaN or Infinity hides it).
export function setStrainCursor(container, strain) {
  container.__strainCursor = strain;
  container.dataset.cursor = Number.isFinite(strain) ? String(strain) : '';
  container.__uplot?.redraw(false, false);
}

// Several runs' σ(ε) on one plot: curves [{label, color, strain: [], stress: []}].
export function drawCurves(container, curves) {
  const shown = curves.filter((c) => c.strain.length);
  if (!shown.length) {
    emptyPlot(container, 'None of these runs has a constitutive curve (imported catalogues have none).');
    return;
  }
  const data = uPlot.join(shown.map((c) => [c.strain, c.stress]));
  const opts = {
    height: 360,
    cursor: { drag: { x: true, y: false }, points: { size: 6 } },
    scales: { x: { time: false }, y: { auto: true, range: (u, min, max) => [Math.min(0, min), max > 0 ? max * 1.05 : 1] } },
    axes: [axis({ label: 'axial strain ε', values: linValues(3) }), axis({ label: 'axial stress σ [E_b]', values: linValues(3), size: 60 })],
    series: [{ label: 'ε', value: (u, v) => (v === null ? '—' : num(v, 4)) },
      ...shown.map((c) => ({ ...lineSeries(c.label, c.color, { width: 2 }), value: (u, v) => (v === null ? '—' : num(v, 4)) }))],
  };
  mount(container, opts, data, shown.reduce((n, c) => n + c.strain.length, 0));
}

// Writes each label beside its point (data coordinates) in its colour: the exponents beside
// the fitted curves, as the paper’s figures carry them.
function annotate(labels) {
  return (u) => {
    const ctx = u.ctx;
    ctx.save();
    ctx.font = `600 ${Math.round(12 * devicePixelRatio)}px system-ui, sans-serif`;
    ctx.textBaseline = 'bottom';
    for (const { x, y, text, color, scale = 'y' } of labels) {
      const px = u.valToPos(x, 'x', true);
      const py = u.valToPos(y, scale, true);
      if (!Number.isFinite(px) || !Number.isFinite(py)) continue;
      const w = ctx.measureText(text).width;
      const left = Math.min(Math.max(px + 6 * devicePixelRatio, u.bbox.left + 2), u.bbox.left + u.bbox.width - w - 2);
      const top = Math.min(Math.max(py - 4 * devicePixelRatio, u.bbox.top + 14 * devicePixelRatio), u.bbox.top + u.bbox.height - 2);
      ctx.fillStyle = 'rgba(255,255,255,0.6)';
      ctx.fillRect(left - 2, top - 14 * devicePixelRatio, w + 4, 15 * devicePixelRatio);
      ctx.fillStyle = color;
      ctx.fillText(text, left, top);
    }
    ctx.restore();
  };
}

// The paper’s Fig. 3, one panel. series: [{label, color, bins: [{x, p}], fitPoints: [[x, p]], fitLabel, faint}],
// drawn in order (the first one lowest).
// time: durations and waiting times, labelled in steps below and in t_c above.
// yLabel replaces p(symbol) on the left axis (the scaling collapse plots Δ^τ p_N(Δ)).
export function drawDensity(container, { symbol, unit, series, time = false, tc, timeUnit = 'step', yLabel }) {
  if (!uPlot) return plotUnavailable(container);
  const shown = series.filter((s) => s.bins.length);
  if (!shown.length) {
    emptyPlot(container, `No ${symbol} values to bin for this run.`);
    return;
  }
  const tables = [];
  const uSeries = [{ label: symbol, value: (u, v) => (v === null ? '—' : num(v, 3)) }];
  for (const s of shown) {
    tables.push([s.bins.map((b) => b.x), s.bins.map((b) => b.p)]);
    // A faint series (an ensemble member behind the pooled points) is a thin line through its bins.
    uSeries.push({ ...(s.faint ? lineSeries(s.label, s.color, { width: 2 }) : pointsSeries(s.label, s.color)), value: (u, v) => (v === null ? '—' : num(v, 3)) });
    if (s.fitPoints?.length) {
      tables.push([s.fitPoints.map((p) => p[0]), s.fitPoints.map((p) => p[1])]);
      uSeries.push({ ...lineSeries(s.fitLabel, s.fitColor ?? s.color, { dash: s.dash }), value: (u, v) => (v === null ? '—' : num(v, 3)) });
    }
  }
  const data = uPlot.join(tables);
  const xLabel = time ? `${symbol} [${timeLabel(timeUnit)}]` : unit ? `${symbol} [${unit}]` : symbol;
  const axes = [
    axis({ label: xLabel, values: logValues, space: 40 }),
    axis({ label: yLabel ?? `p(${symbol})`, values: logValues, size: 60, space: 30 }),
  ];
  if (time && Number.isFinite(tc) && tc > 0) {
    axes.push(axis({ scale: 'x', side: 0, label: `${symbol} / t_c   (t_c = ${num(tc, 3)} ${timeUnit === 'step' ? 'Δt' : timeUnit})`, grid: { show: false },
      values: (u, splits) => splits.map((v) => (logTick(v) === '' ? '' : num(v / tc, 2))), space: 40 }));
  }
  const labels = shown.filter((s) => s.fitPoints?.length && s.fitText).map((s, k) => {
    const at = s.fitPoints[Math.floor(s.fitPoints.length * (0.3 + 0.25 * k))] ?? s.fitPoints[0];
    return { x: at[0], y: at[1], text: s.fitText, color: s.fitColor ?? s.color };
  });
  const opts = {
    height: 300,
    legend: { live: false },
    hooks: { draw: [annotate(labels)] },
    cursor: { drag: { x: true, y: true, uni: 20 }, points: { size: 7 } },
    scales: { x: { time: false, distr: 3, log: 10 }, y: { distr: 3, log: 10 } },
    axes,
    series: uSeries,
  };
  mount(container, opts, data, shown.reduce((n, s) => n + s.bins.length, 0));
}

// The paper’s Fig. 4a: ⟨E⟩(Δ) on the left axis, ⟨T⟩(Δ) on the right, log-log, with the fitted lines.
// series: [{label, color, axis: 'E'|'T', points: [{x, y}], line: [[x, y]], lineLabel, dash}]
export function drawScaling(container, { series, tc, timeUnit = 'step' }) {
  if (!uPlot) return plotUnavailable(container);
  const shown = series.filter((s) => s.points.length);
  if (!shown.length) {
    emptyPlot(container, 'No conditional averages ⟨E⟩(Δ), ⟨T⟩(Δ) for this run.');
    return;
  }
  const tables = [];
  const uSeries = [{ label: 'Δ', value: (u, v) => (v === null ? '—' : num(v, 3)) }];
  for (const s of shown) {
    tables.push([s.points.map((p) => p.x), s.points.map((p) => p.y)]);
    uSeries.push({ ...pointsSeries(s.label, s.color, s.axis === 'T' ? 7 : 6), scale: s.axis,
      points: { show: true, size: 7, fill: s.axis === 'T' ? '#fff' : s.color, stroke: s.color, width: 1.5 },
      value: (u, v) => (v === null ? '—' : num(v, 3)) });
    if (s.line.length) {
      tables.push([s.line.map((p) => p[0]), s.line.map((p) => p[1])]);
      uSeries.push({ ...lineSeries(s.lineLabel, s.color, { dash: s.dash, width: 1.5 }), scale: s.axis,
        value: (u, v) => (v === null ? '—' : num(v, 3)) });
    }
  }
  const data = uPlot.join(tables);
  const tcNote = Number.isFinite(tc) ? ` (t_c = ${num(tc, 3)} ${timeUnit === 'step' ? 'Δt' : timeUnit})` : '';
  const labels = shown.filter((s) => s.line.length && s.lineText).map((s) => ({
    x: s.line[1][0], y: s.line[1][1], text: s.lineText, color: s.color, scale: s.axis,
  }));
  const opts = {
    height: 320,
    legend: { live: false },
    hooks: { draw: [annotate(labels)] },
    cursor: { points: { size: 7 } },
    scales: { x: { time: false, distr: 3, log: 10 }, E: { distr: 3, log: 10 }, T: { distr: 3, log: 10 } },
    axes: [
      axis({ label: 'burst size Δ [broken beams]', values: logValues, space: 40 }),
      axis({ scale: 'E', label: '⟨E⟩ [E_b R_min³]  ●', values: logValues, size: 60, space: 30 }),
      axis({ scale: 'T', side: 1, label: `⟨T⟩ [${timeLabel(timeUnit)}]${tcNote}  ○`, values: logValues, size: 60, space: 30,
        grid: { show: false } }),
    ],
    series: uSeries,
  };
  mount(container, opts, data, shown.reduce((n, s) => n + s.points.length, 0));
}

// b-values in windows of consecutive bursts against strain (or time) with the ±1σ band, and
// σ(ε) on the right axis. windows: [{x, b, err}]; curve: {strain, stress} or null.
export function drawBValues(container, { windows, curve, xLabel }) {
  if (!uPlot) return plotUnavailable(container);
  const rows = windows.filter((w) => Number.isFinite(w.x) && Number.isFinite(w.b));
  if (!rows.length) {
    emptyPlot(container, 'Too few bursts above the completeness magnitude for a b window.');
    return;
  }
  const tables = [[rows.map((w) => w.x), rows.map((w) => w.b - w.err), rows.map((w) => w.b + w.err), rows.map((w) => w.b)]];
  const band = '#1f77b433';
  const uSeries = [{ label: xLabel },
    { ...lineSeries('b − σ', band, { width: 1 }), scale: 'b' }, { ...lineSeries('b + σ', band, { width: 1 }), scale: 'b' },
    { ...lineSeries('b (Aki–Utsu, ±1σ Shi–Bolt band)', COLORS.pre, { width: 2 }), scale: 'b', points: { show: true, size: 5 },
      value: (u, v) => (v === null ? '—' : num(v, 3)) }];
  if (curve?.strain?.length) {
    tables.push([curve.strain, curve.stress]);
    uSeries.push({ ...lineSeries('σ(ε)', '#999', { width: 1 }), scale: 'sigma', value: (u, v) => (v === null ? '—' : num(v, 4)) });
  }
  const opts = {
    height: 260,
    legend: { live: false },
    cursor: { points: { size: 6 } },
    bands: [{ series: [2, 1], fill: band }],
    scales: { x: { time: false }, b: {}, sigma: {} },
    axes: [axis({ label: xLabel, values: linValues(3) }), axis({ scale: 'b', label: 'b', size: 50, values: linValues(2) }),
      axis({ scale: 'sigma', side: 1, label: 'σ [E_b]', size: 60, grid: { show: false }, values: linValues(4) })],
    series: uSeries,
  };
  mount(container, opts, uPlot.join(tables), rows.length);
}

// The stacked Omori–Utsu rates per main event against the delay τ, log-log, with the fitted
// K/(τ + c)^p. series: [{label, color, bins: [{tau, rate}], fit: {K, p, c} | null}]
export function drawOmori(container, { series, timeUnit = 'step' }) {
  if (!uPlot) return plotUnavailable(container);
  const shown = series.filter((s) => s.bins.some((b) => b.rate > 0));
  if (!shown.length) {
    emptyPlot(container, 'No sequences around large bursts to stack.');
    return;
  }
  const tables = [];
  const uSeries = [{ label: 'τ' }];
  for (const s of shown) {
    const bins = s.bins.filter((b) => b.rate > 0);
    tables.push([bins.map((b) => b.tau), bins.map((b) => b.rate)]);
    uSeries.push({ ...pointsSeries(s.label, s.color), value: (u, v) => (v === null ? '—' : num(v, 3)) });
    if (s.fit && Number.isFinite(s.fit.p)) {
      const xs = bins.map((b) => b.tau);
      tables.push([xs, xs.map((t) => s.fit.K / (t + s.fit.c) ** s.fit.p)]);
      uSeries.push({ ...lineSeries(`${s.label}: p = ${num(s.fit.p, 3)} ± ${num(s.fit.p_err, 2)}`, s.color, { dash: s.dash, width: 1.5 }),
        value: (u, v) => (v === null ? '—' : num(v, 3)) });
    }
  }
  const opts = {
    height: 300,
    legend: { live: false },
    cursor: { points: { size: 6 } },
    scales: { x: { time: false, distr: 3, log: 10 }, y: { distr: 3, log: 10 } },
    axes: [axis({ label: `τ [${timeLabel(timeUnit)}]`, values: logValues, space: 40 }),
      axis({ label: 'rate per main event', values: logValues, size: 60, space: 30 })],
    series: uSeries,
  };
  mount(container, opts, uPlot.join(tables), shown.reduce((n, s) => n + s.bins.length, 0));
}

// The failure forecast method: the inverse burst rate against x (left axis), and the failure
// point forecast at each moment x_now (right axis, same unit as x) beside the actual one.
// points: [{x, inverse_rate}]; forecasts: [{x_now, failure, naive}]; actual: number.
export function drawInverseRate(container, { points: all, forecasts, actual, xLabel }) {
  if (!uPlot) return plotUnavailable(container);
  const points = all.filter((p) => p.inverse_rate > 0);  // a log axis: events at one instant have none
  if (!points.length) {
    emptyPlot(container, 'Too few bursts for an inverse rate.');
    return;
  }
  const tables = [[points.map((p) => p.x), points.map((p) => p.inverse_rate)]];
  const uSeries = [{ label: xLabel }, { ...pointsSeries('inverse rate (per burst)', COLORS.pre, 5), scale: 'inv',
    value: (u, v) => (v === null ? '—' : num(v, 3)) }];
  const made = forecasts.filter((f) => Number.isFinite(f.failure));
  if (made.length) {
    tables.push([made.map((f) => f.x_now), made.map((f) => f.failure)]);
    uSeries.push({ ...pointsSeries('forecast failure point (FFM, α = 2)', COLORS.post, 4), scale: 'fc',
      value: (u, v) => (v === null ? '—' : num(v, 4)) });
  }
  const naive = forecasts.filter((f) => Number.isFinite(f.naive));
  if (naive.length) {
    tables.push([naive.map((f) => f.x_now), naive.map((f) => f.naive)]);
    uSeries.push({ ...pointsSeries('naive: vertex of a parabola through σ(ε)', '#2ca02c', 3), scale: 'fc',
      value: (u, v) => (v === null ? '—' : num(v, 4)) });
  }
  if (Number.isFinite(actual)) {
    const xs = points.map((p) => p.x);
    tables.push([[Math.min(...xs), Math.max(...xs)], [actual, actual]]);
    uSeries.push({ ...lineSeries('actual failure point', '#333', { dash: [6, 4], width: 1 }), scale: 'fc' });
  }
  const fcValues = [...made.map((f) => f.failure), ...naive.map((f) => f.naive)];
  const lo = Number.isFinite(actual) ? actual * 0.5 : Math.min(...fcValues);
  const hi = Number.isFinite(actual) ? actual * 1.5 : Math.max(...fcValues);
  const opts = {
    height: 300,
    legend: { live: false },
    cursor: { points: { size: 6 } },
    scales: { x: { time: false }, inv: { distr: 3, log: 10 }, fc: { range: [Math.min(lo, hi), Math.max(lo, hi)] } },
    axes: [axis({ label: xLabel, values: linValues(4) }), axis({ scale: 'inv', label: 'inverse rate', values: logValues, size: 60, space: 30 }),
      axis({ scale: 'fc', side: 1, label: 'forecast failure point', size: 70, grid: { show: false }, values: linValues(4) })],
    series: uSeries,
  };
  mount(container, opts, uPlot.join(tables), points.length + made.length);
}
