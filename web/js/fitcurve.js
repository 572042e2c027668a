// Draws the server's fit of the paper’s form p(x) ∝ x^-a exp(-(x/x*)^c) on x ≥ xmin over the
// binned density. The parameters are the server's; only the normalisation for display is done
// here: the fit describes the n events above xmin, the density the N events of the phase, so
// the drawn curve is (n/N)·f(x)/Z with Z the integral (sum, for discrete sizes) of f on [xmin, ∞).

function shapeTerm(x, fit) {
  const a = fit.exponent;
  const damp = Number.isFinite(fit.cutoff) && fit.cutoff > 0
    ? Math.exp(-Math.pow(x / fit.cutoff, Number.isFinite(fit.shape) && fit.shape > 0 ? fit.shape : 1))
    : 1;
  return Math.pow(x, -a) * damp;
}

function hasCutoff(fit) {
  return Number.isFinite(fit.cutoff) && fit.cutoff > 0;
}

// ∫_xmin^∞ f(x) dx by Simpson's rule in u = ln x, out to where the cutoff has killed f.
export function continuousNorm(fit, xmin) {
  if (!hasCutoff(fit)) return fit.exponent > 1 ? Math.pow(xmin, 1 - fit.exponent) / (fit.exponent - 1) : NaN;
  const c = Number.isFinite(fit.shape) && fit.shape > 0 ? fit.shape : 1;
  const xEnd = Math.max(xmin * 10, fit.cutoff * Math.pow(60, 1 / c));
  const u0 = Math.log(xmin);
  const u1 = Math.log(xEnd);
  const n = 4000;
  const h = (u1 - u0) / n;
  let s = 0;
  for (let k = 0; k <= n; k++) {
    const x = Math.exp(u0 + k * h);
    const w = k === 0 || k === n ? 1 : k % 2 ? 4 : 2;
    s += w * shapeTerm(x, fit) * x;
  }
  return (s * h) / 3;
}

// Σ_{k ≥ xmin} f(k), summed term by term, with the tail beyond K taken as an integral.
export function discreteNorm(fit, xmin) {
  const k0 = Math.max(1, Math.ceil(xmin));
  const K = Math.max(k0 + 1000, 200000);
  let s = 0;
  for (let k = k0; k <= K; k++) {
    const t = shapeTerm(k, fit);
    s += t;
    if (hasCutoff(fit) && k > fit.cutoff && t < 1e-16 * s) return s;
  }
  return s + continuousNorm(fit, K + 0.5);
}

// Points [x, p] of the fitted density, log-spaced over [xmin, xmax]; empty when the fit cannot
// be normalised (a pure power law with exponent ≤ 1).
export function fittedDensity(fit, binsOfPhase, { points = 80 } = {}) {
  if (!fit || !binsOfPhase.length) return [];
  if (fit.curve) {
    return fit.curve.map((p) => [Number(p.x), Number(p.p)]).filter(([x, p]) => x > 0 && p > 0);
  }
  const xmin = Number.isFinite(fit.xmin) && fit.xmin > 0 ? fit.xmin : binsOfPhase[0].x;
  const xmax = Math.max(...binsOfPhase.map((b) => b.x)) * 1.3;
  if (!(xmax > xmin)) return [];
  const Z = fit.discrete ? discreteNorm(fit, xmin) : continuousNorm(fit, xmin);
  if (!(Z > 0) || !Number.isFinite(Z)) return [];
  const total = binsOfPhase.reduce((s, b) => s + (b.count ?? 0), 0);
  // Without counts the share above xmin is unknown; the fit then is drawn as if it held all.
  const share = total > 0 && Number.isFinite(fit.n) ? Math.min(1, fit.n / total) : 1;
  const out = [];
  const l0 = Math.log(xmin);
  const l1 = Math.log(xmax);
  for (let k = 0; k < points; k++) {
    const x = Math.exp(l0 + ((l1 - l0) * k) / (points - 1));
    const p = (share * shapeTerm(x, fit)) / Z;
    if (p > 0 && Number.isFinite(p)) out.push([x, p]);
  }
  return out;
}

// The scaling line ⟨Y⟩ = A·Δ^ν over the server's fit range. A is the server's prefactor when it
// gives one, else the least-squares intercept of log⟨Y⟩ − ν log Δ over the points in range.
export function scalingLine(s) {
  if (!s || !Number.isFinite(s.exponent) || !s.points.length) return [];
  const lo = s.xmin ?? Math.min(...s.points.map((p) => p.x));
  const hi = s.xmax ?? Math.max(...s.points.map((p) => p.x));
  let A = s.prefactor;
  if (!Number.isFinite(A)) {
    const inRange = s.points.filter((p) => p.x >= lo && p.x <= hi);
    if (!inRange.length) return [];
    const w = inRange.map((p) => p.count ?? 1);
    const sw = w.reduce((a, b) => a + b, 0);
    const mean = inRange.reduce((acc, p, i) => acc + w[i] * (Math.log(p.y) - s.exponent * Math.log(p.x)), 0) / sw;
    A = Math.exp(mean);
  }
  return [[lo, A * Math.pow(lo, s.exponent)], [hi, A * Math.pow(hi, s.exponent)]];
}
