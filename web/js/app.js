// One page, hash routes: #/runs (the list), #/runs/<id>[?tc=T] (one run), #/compare?runs=1,2
// (runs side by side), #/new (the job form).
// Each view mounts into <main> and returns its cleanup (stopping its pollers) for the next route.
import { api } from './api.js';
import { mountCompare } from './compare.js';
import { errorBox } from './format.js';
import { mountJobForm } from './job_form.js';
import { mountRunDetail } from './run_detail.js';
import { mountRunsList } from './runs_list.js';

const view = document.getElementById('view');
const banner = document.getElementById('banner');
let cleanup = () => {};

export function parseRoute(hash) {
  const raw = hash.replace(/^#/, '') || '/runs';
  const [path, queryString = ''] = raw.split('?');
  const params = new URLSearchParams(queryString);
  const parts = path.split('/').filter(Boolean);
  if (parts[0] === 'runs' && parts.length === 2) return { name: 'run', id: decodeURIComponent(parts[1]), params };
  if (parts[0] === 'compare' && parts.length === 1) return { name: 'compare', params };
  if (parts[0] === 'new' || (parts[0] === 'jobs' && parts[1] === 'new')) return { name: 'new', params };
  if (parts.length === 0 || (parts[0] === 'runs' && parts.length === 1)) return { name: 'runs', params };
  return { name: 'unknown', path, params };
}

function route() {
  cleanup();
  cleanup = () => {};
  const r = parseRoute(location.hash);
  for (const a of document.querySelectorAll('[data-nav]')) {
    a.classList.toggle('active', a.dataset.nav === (r.name === 'run' ? 'runs' : r.name));
  }
  document.title = r.name === 'run' ? `rockdem — run #${r.id}` : r.name === 'new' ? 'rockdem — new run'
    : r.name === 'compare' ? 'rockdem — runs side by side' : 'rockdem — runs';
  window.scrollTo(0, 0);
  try {
    if (r.name === 'runs') cleanup = mountRunsList(view);
    else if (r.name === 'run') cleanup = mountRunDetail(view, r);
    else if (r.name === 'compare') cleanup = mountCompare(view, r);
    else if (r.name === 'new') cleanup = mountJobForm(view);
    else view.replaceChildren(errorBox(new Error(`no page at #${r.path}; try #/runs`), 'Not found'));
  } catch (e) {
    view.replaceChildren(errorBox(e, 'This page failed'));
    console.error(e);
  }
}

async function checkHealth() {
  const node = document.getElementById('health');
  try {
    await api.health();
    node.textContent = 'service ok';
    node.className = 'health ok';
    node.title = 'GET /healthz: 200, the store is reachable';
  } catch (e) {
    node.textContent = 'service unreachable';
    node.className = 'health bad';
    node.title = e.message;
  }
}

// Errors nobody caught still reach the researcher's eyes, not just the console.
window.addEventListener('unhandledrejection', (ev) => {
  banner.hidden = false;
  banner.replaceChildren(errorBox(ev.reason, 'Unexpected error'));
});
window.addEventListener('error', (ev) => {
  banner.hidden = false;
  banner.replaceChildren(errorBox(ev.error ?? ev.message, 'Unexpected error'));
});

window.addEventListener('hashchange', () => {
  banner.hidden = true;
  route();
});
route();
checkHealth();
setInterval(checkHealth, 15000);
