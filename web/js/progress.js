// A job's state as a badge, and for queued and running jobs a progress bar with phase, step,
// strain and fraction (GET /jobs progress).
import { el, int, num, pct } from './format.js';
import { ACTIVE_STATES, jobFields } from './model.js';

export function stateBadge(state) {
  const s = state ?? 'unknown';
  return el('span', { class: `badge state-${String(s).replace(/[^a-z]/gi, '')}` }, s);
}

export function jobProgress(job, { onCancel, badge = true } = {}) {
  const state = jobFields.state(job);
  const fraction = jobFields.fraction(job);
  const wrap = el('div', { class: 'progress-wrap', dataset: { job: jobFields.id(job), state } });
  if (badge) wrap.append(stateBadge(state));
  if (state === 'queued') {
    wrap.append(el('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 100, 'aria-valuenow': 0 }),
      el('span', { class: 'progress-text' }, 'waiting for a worker'));
  } else if (ACTIVE_STATES.has(state)) {
    const f = Number.isFinite(fraction) ? Math.max(0, Math.min(1, fraction)) : null;
    const bar = el('div', { class: `progress${f === null ? ' indeterminate' : ''}`, role: 'progressbar',
      'aria-valuemin': 0, 'aria-valuemax': 100, 'aria-valuenow': f === null ? null : Math.round(100 * f) },
    el('div', { class: 'progress-fill', style: f === null ? null : `width: ${(100 * f).toFixed(1)}%` }));
    const parts = [jobFields.phase(job), Number.isFinite(jobFields.step(job)) ? `step ${int(jobFields.step(job))}` : null,
      Number.isFinite(jobFields.strain(job)) ? `ε = ${num(jobFields.strain(job), 3)}` : null,
      f === null ? null : pct(f)].filter(Boolean);
    wrap.append(bar, el('span', { class: 'progress-text' }, parts.join(' · ') || 'started'));
  }
  if (onCancel && ACTIVE_STATES.has(state)) {
    wrap.append(el('button', { type: 'button', class: 'link-button', title: `POST /jobs/${jobFields.id(job)}/cancel`,
      onclick: (ev) => { ev.preventDefault(); ev.stopPropagation(); onCancel(job); } }, 'cancel'));
  }
  const error = jobFields.error(job);
  if (error) wrap.append(el('div', { class: 'job-error' }, typeof error === 'string' ? error : JSON.stringify(error)));
  return wrap;
}
