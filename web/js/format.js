// Number formatting and small DOM helpers shared by the views.

const DASH = '—';

// Significant digits, switching to scientific notation outside [1e-3, 1e6).
export function num(x, digits = 3) {
  if (x === null || x === undefined || x === '' || !Number.isFinite(Number(x))) return DASH;
  const v = Number(x);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-3) {
    const [m, e] = v.toExponential(digits - 1).split('e');
    return `${m}×10${superscript(Number(e))}`;
  }
  return String(Number(v.toPrecision(digits)));
}

export function int(x) {
  if (x === null || x === undefined || !Number.isFinite(Number(x))) return DASH;
  return Math.round(Number(x)).toLocaleString('en-US').replace(/,/g, '\u2009');
}

export function pct(fraction, digits = 1) {
  if (!Number.isFinite(fraction)) return DASH;
  return `${(100 * fraction).toFixed(digits)} %`;
}

// "2.22 ± 0.05", with the uncertainty's precision deciding the digits shown.
export function withError(value, err) {
  if (!Number.isFinite(value)) return DASH;
  if (!Number.isFinite(err) || err <= 0) return num(value, 3);
  const decimals = Math.max(0, Math.min(6, 1 - Math.floor(Math.log10(err))));
  return `${value.toFixed(decimals)} ± ${err.toFixed(decimals)}`;
}

const SUP = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
export function superscript(n) {
  return String(n).split('').map((c) => SUP[c] ?? c).join('');
}

// Log-axis tick labels: 10ⁿ for powers of ten, plain values in between.
export function logTick(v) {
  if (v === null || !Number.isFinite(v) || v <= 0) return '';
  const e = Math.log10(v);
  if (Math.abs(e - Math.round(e)) < 1e-9) {
    const k = Math.round(e);
    if (k >= -2 && k <= 3) return String(Number(v.toPrecision(3)));
    return `10${superscript(k)}`;
  }
  return '';
}

export function date(s) {
  if (!s) return DASH;
  const d = new Date(typeof s === 'number' && s < 1e12 ? s * 1000 : s);
  return Number.isNaN(d.getTime()) ? String(s) : d.toISOString().replace('T', ' ').slice(0, 19) + ' UTC';
}

// el('div', {class: 'x', onclick: f}, child, 'text', ...)
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs ?? {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(node.dataset, v);
    else if (v === true) node.setAttribute(k, '');
    else node.setAttribute(k, v);
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return node;
}

export function errorBox(error, context) {
  const message = error instanceof Error ? error.message : String(error);
  return el('div', { class: 'error-box', role: 'alert' }, context ? el('strong', {}, `${context}: `) : null, message);
}
