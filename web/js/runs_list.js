// #/runs — every run with its sample figures, peak, counts and (for queued or running jobs) a
// live progress bar; columns sort on click; GET /jobs is polled while any job is active.
import { api } from './api.js';
import { compareHash } from './compare_route.js';
import { el, errorBox, int, num } from './format.js';
import { ACTIVE_STATES, jobFields, latestJobByRun, runFields } from './model.js';
import { poll } from './poller.js';
import { jobProgress, stateBadge } from './progress.js';

const COLUMNS = [
  { key: 'id', title: 'Run', get: (r) => Number(runFields.id(r.run)), show: (r) => runLink(r) },
  { key: 'kind', title: 'Kind', get: (r) => runFields.kind(r.run), show: (r) => runFields.kind(r.run) ?? '—' },
  { key: 'state', title: 'State', get: (r) => r.state, show: (r) => stateCell(r), wide: true },
  { key: 'particles', title: 'Particles N', get: (r) => runFields.particles(r.run) ?? runFields.targetParticles(r.run),
    show: (r) => particlesCell(r.run), numeric: true },
  { key: 'beams', title: 'Beams', get: (r) => runFields.beams(r.run), show: (r) => int(runFields.beams(r.run)), numeric: true },
  { key: 'porosity', title: 'Porosity', get: (r) => runFields.porosity(r.run), show: (r) => num(runFields.porosity(r.run), 3), numeric: true },
  { key: 'contacts', title: 'Mean contacts', get: (r) => runFields.meanContacts(r.run), show: (r) => num(runFields.meanContacts(r.run), 3), numeric: true },
  { key: 'peak_stress', title: 'Peak σ_c [E_b]', get: (r) => runFields.peakStress(r.run), show: (r) => num(runFields.peakStress(r.run), 4), numeric: true },
  { key: 'peak_strain', title: 'Peak ε_c', get: (r) => runFields.peakStrain(r.run), show: (r) => num(runFields.peakStrain(r.run), 4), numeric: true },
  { key: 'breaks', title: 'Breaks', get: (r) => runFields.breaks(r.run), show: (r) => int(runFields.breaks(r.run)), numeric: true },
  { key: 'bursts', title: 'Bursts', get: (r) => runFields.bursts(r.run), show: (r) => int(runFields.bursts(r.run)), numeric: true },
];

function runLink(row) {
  const id = runFields.id(row.run);
  return id === undefined ? '—' : el('a', { href: `#/runs/${encodeURIComponent(id)}`, class: 'run-link' }, `#${id}`);
}

function particlesCell(run) {
  const n = runFields.particles(run);
  if (n !== undefined) return int(n);
  const target = runFields.targetParticles(run);
  return target !== undefined ? el('span', { class: 'muted', title: 'configured target; the sample is not prepared yet' }, `(${int(target)})`) : '—';
}

function stateCell(row) {
  if (row.job && (ACTIVE_STATES.has(jobFields.state(row.job)) || jobFields.state(row.job) === 'failed')) {
    return jobProgress(row.job, { onCancel: row.onCancel });
  }
  const badge = stateBadge(row.state);
  const reason = runFields.reason(row.run);
  if (reason && row.state !== 'succeeded') badge.title = typeof reason === 'string' ? reason : JSON.stringify(reason);
  return badge;
}

function compare(a, b) {
  const na = a === undefined || a === null || Number.isNaN(a);
  const nb = b === undefined || b === null || Number.isNaN(b);
  if (na || nb) return na === nb ? 0 : na ? 1 : -1;  // missing values last, in either direction
  if (typeof a === 'number' && typeof b === 'number') return a - b;
  return String(a).localeCompare(String(b));
}

export function mountRunsList(view) {
  const sort = { key: 'id', dir: -1 };
  let runs = [];
  let jobs = [];
  let jobsError = null;
  let runsError = null;
  let cancelError = null;

  const selected = new Set();  // run ids ticked for the compare view, in ticking order
  const compareButton = el('a', { class: 'button', id: 'compare-selected', href: '#/compare', 'aria-disabled': 'true' }, 'Compare selected');
  const updateCompare = () => {
    compareButton.textContent = `Compare selected (${selected.size})`;
    compareButton.href = compareHash([...selected]);
    compareButton.setAttribute('aria-disabled', String(selected.size < 2));
    compareButton.classList.toggle('disabled', selected.size < 2);
    compareButton.title = selected.size < 2 ? 'tick two runs or more in the last column' : '';
  };
  compareButton.addEventListener('click', (ev) => { if (selected.size < 2) ev.preventDefault(); });
  updateCompare();
  const status = el('p', { class: 'muted list-status' }, 'Loading runs…');
  const table = el('table', { class: 'runs', id: 'runs-table' });
  const errors = el('div');
  view.replaceChildren(
    el('section', { class: 'panel' },
      el('div', { class: 'panel-head' },
        el('h1', {}, 'Runs'),
        el('a', { href: '#/new', class: 'button' }, 'New run…'), compareButton),
      errors, status, el('div', { class: 'table-scroll' }, table)));

  const onCancel = async (job) => {
    try {
      await api.cancelJob(jobFields.id(job));
      cancelError = null;
    } catch (e) {
      cancelError = e;
    }
    await refresh();
  };

  function rows() {
    const byRun = latestJobByRun(jobs);
    const out = runs.map((run) => {
      const job = byRun.get(String(runFields.id(run)));
      const jobState = job ? jobFields.state(job) : undefined;
      const state = ACTIVE_STATES.has(jobState) ? jobState : runFields.status(run) ?? jobState;
      return { run, job, state, onCancel };
    });
    // A job whose run the list does not hold yet still shows, so a submission never vanishes.
    const known = new Set(runs.map((r) => String(runFields.id(r))));
    for (const [runId, job] of byRun) {
      if (!known.has(runId) && ACTIVE_STATES.has(jobFields.state(job))) {
        out.push({ run: { id: runId }, job, state: jobFields.state(job), onCancel });
      }
    }
    const col = COLUMNS.find((c) => c.key === sort.key);
    return out.sort((a, b) => sort.dir * compare(col.get(a), col.get(b)));
  }

  function render() {
    errors.replaceChildren(
      ...[runsError && errorBox(runsError, 'Runs'), jobsError && errorBox(jobsError, 'Jobs'),
        cancelError && errorBox(cancelError, 'Cancel')].filter(Boolean));
    const head = el('tr', {}, ...COLUMNS.map((c) => {
      const active = c.key === sort.key;
      return el('th', { class: [c.numeric ? 'num' : '', active ? 'sorted' : ''].join(' ').trim(), scope: 'col',
        'aria-sort': active ? (sort.dir > 0 ? 'ascending' : 'descending') : 'none' },
      el('button', { type: 'button', class: 'sort', dataset: { sort: c.key }, onclick: () => {
        sort.dir = sort.key === c.key ? -sort.dir : c.numeric || c.key === 'id' ? -1 : 1;
        sort.key = c.key;
        render();
      } }, c.title, el('span', { class: 'sort-mark' }, active ? (sort.dir > 0 ? ' ▲' : ' ▼') : '')));
    }), el('th', { scope: 'col', class: 'pick' }, 'Compare'));
    const list = rows();
    const body = el('tbody', {}, ...list.map((r) => el('tr', { dataset: { run: runFields.id(r.run) } },
      ...COLUMNS.map((c) => el('td', { class: [c.numeric ? 'num' : '', c.wide ? 'wide' : ''].join(' ').trim() }, c.show(r))),
      el('td', { class: 'pick' }, pickBox(String(runFields.id(r.run)))))));
    table.replaceChildren(el('thead', {}, head), body);
    const active = jobs.filter((j) => ACTIVE_STATES.has(jobFields.state(j))).length;
    status.textContent = runsError ? '' : list.length === 0
      ? 'No runs yet. Submit one with “New run…”, or `rockdem run CONFIG.json` on the command line.'
      : `${list.length} run${list.length === 1 ? '' : 's'}${active ? ` · ${active} job${active === 1 ? '' : 's'} active, refreshing every 1.5 s` : ''}`;
  }

  function pickBox(id) {
    const box = el('input', { type: 'checkbox', class: 'pick-run', value: id, checked: selected.has(id), 'aria-label': `compare run ${id}` });
    box.addEventListener('change', () => {
      if (box.checked) selected.add(id);
      else selected.delete(id);
      updateCompare();
    });
    return box;
  }

  async function refresh() {
    const [r, j] = await Promise.allSettled([api.runs(), api.jobs()]);
    if (r.status === 'fulfilled') { runs = r.value; runsError = null; } else runsError = r.reason;
    if (j.status === 'fulfilled') { jobs = j.value; jobsError = null; } else jobsError = j.reason;
    render();
  }

  const anyActive = () => jobs.some((j) => ACTIVE_STATES.has(jobFields.state(j)));
  const poller = poll(refresh, { interval: 1500, wanted: anyActive });
  refresh().then(() => { if (anyActive()) poller.start(); });
  // New jobs can appear from elsewhere (the CLI, another tab): look again every 10 s anyway.
  const slow = setInterval(() => { if (!anyActive()) refresh().then(() => { if (anyActive()) poller.start(); }); }, 10000);
  return () => { poller.stop(); clearInterval(slow); };
}
