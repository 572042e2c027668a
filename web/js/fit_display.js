// How a fit shows wherever the page lists or draws one (a run, runs side by side, an
// ensemble): a fit the service marks unreliable (docs/model.md §8.5) keeps its numbers out of
// tables and legends and says so, with its reasons and raw value in the cell's title.
import { el, num, withError } from './format.js';

export function isUnreliable(fit) {
  return Boolean(fit && !fit.reliable);
}

// The exponent's table cell: "exponent ± err", "unreliable", or "—" without a fit.
export function exponentCell(fit, extraClass = '') {
  const cls = `num exponent${extraClass ? ` ${extraClass}` : ''}`;
  if (!fit) return el('td', { class: cls }, '—');
  if (isUnreliable(fit)) {
    return el('td', { class: `${cls} unreliable`, title: `${fit.unreliable.join('; ')} (fitted ${num(fit.exponent, 3)})` }, 'unreliable');
  }
  return el('td', { class: cls }, withError(fit.exponent, fit.exponentErr));
}

// The fitted line's legend entry, e.g. "fit pre-peak: τ = 1.9 ± 0.1" or "fit pre-peak (unreliable)".
export function fitLegend(fit, name, exponent) {
  if (!fit) return '';
  return isUnreliable(fit) ? `${name} (unreliable)` : `${name}: ${exponent} = ${withError(fit.exponent, fit.exponentErr)}`;
}

// The label written on the plot beside the line; none for an unreliable fit.
export function fitAnnotation(fit, exponent) {
  return fit && !isUnreliable(fit) ? `${exponent} = ${num(fit.exponent, 3)}` : '';
}
