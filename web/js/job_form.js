// #/new — the job form. It sends only the fields the user filled in (every field is optional;
// the defaults are the paper's experiment as reproduced, preset kun2014), leaves all validation to the service, and shows the service's 422
// errors ({field, message}) beside the inputs they name.
import { ApiError, api } from './api.js';
import { el, errorBox } from './format.js';
import { jobFields } from './model.js';

// name: the JSON path in the run configuration (docs/model.md §13).
const FIELDS = [
  { group: 'Run and sample', name: 'preset', label: 'preset', hint: 'kun2014: the paper’s experiment as reproduced (the default); literal: its numerics read literally', type: 'choice', choices: ['kun2014', 'literal'] },
  { group: 'Run and sample', name: 'seed', label: 'seed', hint: 'RNG seed of radii and insertion', placeholder: '1', type: 'int' },
  { group: 'Run and sample', name: 'sample.particles', label: 'particles N', hint: 'target count; geometry ∝ (N/20000)^⅓', placeholder: '20000', type: 'int' },
  { group: 'Run and sample', name: 'analysis.tc', label: 't_c [steps]', hint: 'burst correlation time: number or "auto" (one wave crossing time)', placeholder: 'auto', type: 'number-or-word' },
  { group: 'Beams', name: 'beams.network', label: 'beam network', type: 'choice', choices: ['contact', 'delaunay'] },
  { group: 'Beams', name: 'beams.eps_th', label: 'ε_th', hint: 'stretching threshold', placeholder: '0.003', type: 'number' },
  { group: 'Beams', name: 'beams.theta_th_deg', label: 'Θ_th [deg]', hint: 'bending threshold', placeholder: '2.0', type: 'number' },
  { group: 'Loading', name: 'loading.time_mode', label: 'time mode', hint: 'physical: t_c from the measured wave speed', type: 'choice', choices: ['physical', 'literal'] },
  { group: 'Loading', name: 'loading.driving', label: 'driving', hint: 'adiabatic: the platen stands still while a burst runs', type: 'choice', choices: ['adiabatic', 'constant'] },
  { group: 'Loading', name: 'loading.strain_per_tc', label: 'strain per t_c', hint: 'physical time', placeholder: '4.5e-6', type: 'number' },
  { group: 'Loading', name: 'loading.strain_rate_per_step', label: 'ε̇Δt', hint: 'strain per step (literal time)', placeholder: '1.8e-7', type: 'number' },
  { group: 'Loading', name: 'loading.dt', label: 'Δt [τ₀]', hint: 'number or "auto"', placeholder: 'auto', type: 'number-or-word' },
  { group: 'Loading', name: 'loading.dt_factor', label: 'Δt factor', hint: '"auto" Δt as a fraction of min √(m/K)', placeholder: '0.6', type: 'number' },
  { group: 'Loading', name: 'loading.max_strain', label: 'max strain', hint: 'safety cap', placeholder: '0.02', type: 'number' },
  { group: 'Loading', name: 'loading.stop_stress_fraction', label: 'stop at σ/σ_c', hint: 'after the peak', placeholder: '0.3', type: 'number' },
];

function setPath(obj, path, value) {
  const keys = path.split('.');
  let cur = obj;
  for (const k of keys.slice(0, -1)) {
    if (typeof cur[k] !== 'object' || cur[k] === null || Array.isArray(cur[k])) cur[k] = {};
    cur = cur[k];
  }
  cur[keys[keys.length - 1]] = value;
}

function deepMerge(target, source) {
  for (const [k, v] of Object.entries(source)) {
    if (v && typeof v === 'object' && !Array.isArray(v) && target[k] && typeof target[k] === 'object') deepMerge(target[k], v);
    else target[k] = v;
  }
  return target;
}

// A typed value when the text reads as one; otherwise the text itself, so the service (not the
// page) decides that it is wrong and says why.
function valueOf(field, text) {
  const t = text.trim();
  if (field.type === 'choice') return t;
  if (field.type === 'number-or-word' && !/^[-+.\d]/.test(t)) return t;
  const n = Number(t);
  return t !== '' && Number.isFinite(n) ? n : t;
}

// "sample.particles", "/sample/particles", "$.sample.particles", "sample/particles" → "sample.particles"
export function normaliseField(field) {
  return String(field ?? '').replace(/^\$\.?/, '').replace(/^\//, '').replace(/\//g, '.').replace(/\[(\d+)\]/g, '.$1');
}

export function mountJobForm(view) {
  const inputs = new Map();
  const errorSlots = new Map();
  const groups = new Map();
  for (const f of FIELDS) {
    const id = `f-${f.name.replace(/\./g, '-')}`;
    const input = f.type === 'choice'
      ? el('select', { id, name: f.name }, el('option', { value: '' }, 'default'), ...f.choices.map((c) => el('option', { value: c }, c)))
      : el('input', { id, name: f.name, type: 'text', inputmode: f.type === 'int' ? 'numeric' : 'decimal', placeholder: f.placeholder,
        autocomplete: 'off', spellcheck: 'false' });
    const slot = el('div', { class: 'field-error', id: `${id}-error`, 'aria-live': 'polite' });
    input.setAttribute('aria-describedby', `${id}-error`);
    inputs.set(f.name, input);
    errorSlots.set(f.name, slot);
    const row = el('div', { class: 'field', dataset: { field: f.name } },
      el('label', { for: id }, f.label, el('code', { class: 'path' }, f.name)),
      input, f.hint ? el('div', { class: 'hint' }, f.hint) : null, slot);
    if (!groups.has(f.group)) groups.set(f.group, el('fieldset', {}, el('legend', {}, f.group)));
    groups.get(f.group).append(row);
  }
  const extra = el('textarea', { id: 'f-extra', name: 'extra', rows: 4, spellcheck: 'false',
    placeholder: '{"contacts": {"friction": 0.5}}' });
  const extraError = el('div', { class: 'field-error', id: 'f-extra-error' });
  const preview = el('pre', { class: 'preview', id: 'job-preview' });
  const general = el('div', { class: 'form-errors', id: 'form-errors', role: 'alert' });
  const submit = el('button', { type: 'submit', class: 'button primary', id: 'job-submit' }, 'Submit job');
  const result = el('div', { class: 'form-result', id: 'form-result' });

  const form = el('form', { id: 'job-form', novalidate: true, onsubmit: (ev) => { ev.preventDefault(); send(); }, oninput: showPreview },
    el('div', { class: 'field-grid' }, ...groups.values()),
    el('fieldset', {}, el('legend', {}, 'Other configuration fields (JSON object, merged over the fields above)'),
      el('div', { class: 'field wide', dataset: { field: 'extra' } }, extra, extraError)),
    general,
    el('div', { class: 'form-actions' }, submit, el('span', { class: 'muted' }, 'Empty fields take the defaults: the paper’s experiment as reproduced (preset kun2014).')),
    result);

  view.replaceChildren(
    el('p', { class: 'crumbs' }, el('a', { href: '#/runs' }, '← all runs')),
    el('section', { class: 'panel' }, el('div', { class: 'panel-head' }, el('h1', {}, 'New run')),
      el('p', { class: 'muted' }, 'Submits a run configuration to POST /jobs; the service prepares the sample (or reuses a stored one) and loads it until failure.'),
      form),
    el('section', { class: 'panel' }, el('h2', {}, 'Request body'), preview));

  // Returns the configuration, or throws with the message for the JSON box.
  function build() {
    const config = {};
    for (const f of FIELDS) {
      const text = inputs.get(f.name).value;
      if (text.trim() !== '') setPath(config, f.name, valueOf(f, text));
    }
    const raw = extra.value.trim();
    if (raw) {
      let parsed;
      try {
        parsed = JSON.parse(raw);
      } catch (e) {
        throw new Error(`not JSON: ${e.message}`);
      }
      if (!parsed || typeof parsed !== 'object' || Array.isArray(parsed)) throw new Error('must be a JSON object');
      deepMerge(config, parsed);
    }
    return config;
  }

  function showPreview() {
    try {
      preview.textContent = JSON.stringify(build(), null, 2);
      extraError.textContent = '';
    } catch (e) {
      preview.textContent = '(the JSON box does not parse)';
      extraError.textContent = e.message;
    }
  }

  function clearErrors() {
    for (const [name, slot] of errorSlots) {
      slot.textContent = '';
      inputs.get(name).removeAttribute('aria-invalid');
    }
    extra.removeAttribute('aria-invalid');
    extraError.textContent = '';
    general.replaceChildren();
    result.replaceChildren();
  }

  function showFieldErrors(e) {
    const unplaced = [];
    for (const { field, message } of e.fieldErrors) {
      const name = normaliseField(field);
      const slot = errorSlots.get(name);
      if (slot) {
        slot.textContent = slot.textContent ? `${slot.textContent}; ${message}` : message;
        inputs.get(name).setAttribute('aria-invalid', 'true');
      } else {
        unplaced.push({ field: name, message });
      }
    }
    if (unplaced.length) {
      extra.setAttribute('aria-invalid', 'true');
      extraError.textContent = unplaced.map((u) => `${u.field || '(body)'}: ${u.message}`).join('; ');
    }
    general.replaceChildren(errorBox(e, `Rejected (${e.status})`));
    const firstBad = [...inputs.values()].find((i) => i.getAttribute('aria-invalid') === 'true');
    (firstBad ?? (unplaced.length ? extra : null))?.focus();
  }

  async function send() {
    clearErrors();
    let config;
    try {
      config = build();
    } catch (e) {
      extra.setAttribute('aria-invalid', 'true');
      extraError.textContent = e.message;
      return;
    }
    submit.disabled = true;
    submit.textContent = 'Submitting…';
    try {
      const answer = await api.submitJob(config);
      const job = answer.body ?? {};
      const runId = jobFields.runId(job);
      result.replaceChildren(el('div', { class: 'ok-box' }, `Accepted (${answer.status}): job ${jobFields.id(job)} for run ${runId}, ${jobFields.state(job) ?? 'queued'}.`));
      if (runId !== undefined) location.hash = `#/runs/${encodeURIComponent(runId)}`;
    } catch (e) {
      if (e instanceof ApiError && e.fieldErrors.length) showFieldErrors(e);
      else general.replaceChildren(errorBox(e, 'Submission failed'));
    } finally {
      submit.disabled = false;
      submit.textContent = 'Submit job';
    }
  }

  showPreview();
  return () => {};
}
