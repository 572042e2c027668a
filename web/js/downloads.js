// The run's downloads: what the service answers as files (the burst catalogue as CSV, the
// statistics as JSON, the ParaView files as a tar) are plain links; the break events as CSV are
// assembled here from GET /runs/<id>/events, page by page, so a run of any size downloads whole.
import { api, query } from './api.js';
import { EVENT_COLUMNS, eventsCsvRows, streamEvents } from './cascade_data.js';
import { el, errorBox, int } from './format.js';
import { runFields } from './model.js';

// The largest page GET /runs/<id>/events gives.
const CSV_PAGE = 100000;

function link(href, filename, text, note) {
  return el('li', {}, el('a', { href, download: filename, class: 'download' }, text), note ? el('span', { class: 'muted' }, ` — ${note}`) : '');
}

// Fetches every event and hands the browser one CSV file; `status` shows how far it got.
export async function downloadEventsCsv(id, status) {
  const chunks = [`${EVENT_COLUMNS.join(',')}\n`];
  await streamEvents((after, limit) => api.eventsPage(id, { after, limit }), (events, { loaded, total }) => {
    if (events.length) chunks.push(`${eventsCsvRows(events)}\n`);
    status.textContent = ` ${int(loaded)}${total !== undefined ? ` / ${int(total)}` : ''} events read…`;
  }, { pageSize: CSV_PAGE });
  const url = URL.createObjectURL(new Blob(chunks, { type: 'text/csv' }));
  const a = el('a', { href: url, download: `run-${id}-events.csv` });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
  status.textContent = ` ${chunks.length > 1 ? 'saved' : 'no events; saved the header'}`;
}

export function downloadsPanel(id, run, { tc } = {}) {
  const base = `runs/${encodeURIComponent(id)}`;
  const imported = runFields.kind(run) === 'imported';
  const tcq = tc === undefined ? {} : { tc };
  const tcName = tc === undefined ? '' : `-tc${tc}`;
  const status = el('span', { class: 'muted', id: 'download-events-status' });
  const eventsButton = el('button', { type: 'button', id: 'download-events-csv', class: 'link-like' }, 'break events (CSV)');
  eventsButton.addEventListener('click', async () => {
    eventsButton.disabled = true;
    try {
      await downloadEventsCsv(id, status);
    } catch (e) {
      status.replaceChildren(errorBox(e, 'Events CSV'));
    } finally {
      eventsButton.disabled = false;
    }
  });
  const phases = imported ? ['all'] : ['pre', 'post', 'all'];
  const items = [
    link(`${base}/bursts${query({ ...tcq, format: 'csv' })}`, `run-${id}-bursts${tcName}.csv`, 'burst catalogue (CSV)',
      'index, first_t, last_t, size, energy, duration, wait_before, wait_after, x, y, z, strain, phase — as `rockdem bursts --format csv`'),
    el('li', {}, eventsButton, el('span', { class: 'muted' }, ` — one row per beam break: ${EVENT_COLUMNS.join(', ')}`), status),
    el('li', {}, 'statistics (JSON): ', ...phases.flatMap((p, i) => [i ? ' · ' : '',
      el('a', { href: `${base}/stats${query({ ...tcq, phase: p })}`, download: `run-${id}-stats-${p}${tcName}.json`, class: 'download' }, p)]),
    el('span', { class: 'muted' }, ' — densities, fits, scaling relations (the answer of GET /runs/<id>/stats)')),
  ];
  if (!imported && run?.sample) {
    items.push(link(`${base}/paraview`, `run-${id}-paraview.tar`, 'ParaView files (tar)',
      'sample.vtu, beams.vtu, 20 cumulative break frames and breaks.pvd; `rockdem export --run ID --vtk DIR --frames K` for other frame counts'));
  }
  return [el('h2', {}, 'Downloads'), el('ul', { class: 'downloads' }, ...items)];
}
