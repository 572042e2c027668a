// One page, hash routes: #/runs (the list), #/runs/<id>[?tc=T] (one run), #/compare?runs=1,2
// (runs side by side), #/ensembles and #/ensembles/<id> (ensembles), #/new (the job form).
// Each view mounts into <main> and returns its cleanup (stopping its pollers) for the next route.
// Only the runs list is imported statically: the run's page (with the plot library) and the form
// are loaded when first shown, so a script that fails to load costs its own view, not the list.
import { api } from './api.js';
import { errorBox } from './format.js';
import { mountRunsList } from './runs_list.js';

const lazyViews = {
  run: { path: 'js/run_detail.js', load: () => import('./run_detail.js'), mount: (m, view, r) => m.mountRunDetail(view, r) },
  new: { path: 'js/job_form.js', load: () => import('./job_form.js'), mount: (m, view) => m.mountJobForm(view) },
  compare: { path: 'js/compare.js', load: () => import('./compare.js'), mount: (m, view, r) => m.mountCompare(view, r) },
  ensemble: { path: 'js/ensemble.js', load: () => import('./ensemble.js'), mount: (m, view, r) => m.mountEnsemble(view, r) },
  ensembles: { path: 'js/ensemble.js', load: () => import('./ensemble.js'), mount: (m, view) => m.mountEnsembleList(view) },
};

const view = document.getElementById('view');
const banner = document.getElementById('banner');
let cleanup = () => {};
let routeSerial = 0;

function showFailure(error, context) {
  banner.hidden = false;
  banner.replaceChildren(errorBox(error, context));
}

// A view whose script is loaded on demand; a failed load shows what failed where the view would be.
async function mountLazy(spec, r, serial) {
  let module;
  view.replaceChildren(document.createTextNode('Loading…'));
  try {
    module = await spec.load();
  } catch (e) {
    if (serial !== routeSerial) return;
    view.replaceChildren(errorBox(new Error(`the script ${spec.path} failed to load (${e?.message ?? e}); the runs list still works`), 'This page failed'));
    return;
  }
  if (serial !== routeSerial) return;  // the reader went elsewhere meanwhile
  try {
    cleanup = spec.mount(module, view, r);
  } catch (e) {
    view.replaceChildren(errorBox(e, 'This page failed'));
    console.error(e);
  }
}

export function parseRoute(hash) {
  const raw = hash.replace(/^#/, '') || '/runs';
  const [path, queryString = ''] = raw.split('?');
  const params = new URLSearchParams(queryString);
  const parts = path.split('/').filter(Boolean);
  if (parts[0] === 'runs' && parts.length === 2) return { name: 'run', id: decodeURIComponent(parts[1]), params };
  if (parts[0] === 'compare' && parts.length === 1) return { name: 'compare', params };
  if (parts[0] === 'ensembles' && parts.length === 2) return { name: 'ensemble', id: decodeURIComponent(parts[1]), params };
  if (parts[0] === 'ensembles' && parts.length === 1) return { name: 'ensembles', params };
  if (parts[0] === 'new' || (parts[0] === 'jobs' && parts[1] === 'new')) return { name: 'new', params };
  if (parts.length === 0 || (parts[0] === 'runs' && parts.length === 1)) return { name: 'runs', params };
  return { name: 'unknown', path, params };
}

function route() {
  cleanup();
  cleanup = () => {};
  const r = parseRoute(location.hash);
  for (const a of document.querySelectorAll('[data-nav]')) {
    a.classList.toggle('active', a.dataset.nav === (r.name === 'run' ? 'runs' : r.name === 'ensemble' ? 'ensembles' : r.name));
  }
  document.title = r.name === 'run' ? `rockdem — run #${r.id}` : r.name === 'new' ? 'rockdem — new run'
    : r.name === 'compare' ? 'rockdem — runs side by side' : r.name === 'ensemble' ? `rockdem — ensemble #${r.id}`
    : r.name === 'ensembles' ? 'rockdem — ensembles' : 'rockdem — runs';
  window.scrollTo(0, 0);
  const serial = ++routeSerial;
  try {
    if (r.name === 'runs') cleanup = mountRunsList(view);
    else if (lazyViews[r.name]) mountLazy(lazyViews[r.name], r, serial);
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
window.addEventListener('unhandledrejection', (ev) => showFailure(ev.reason, 'Unexpected error'));
window.addEventListener('error', (ev) => {
  // The browser's note that a resize observer (the plots follow their width) skipped a frame
  // is not a failure of the page.
  if (!ev.error && /ResizeObserver loop/.test(ev.message ?? '')) return;
  showFailure(ev.error ?? ev.message, 'Unexpected error');
});
// A library that failed to load (plots.js reports uPlot) stays visible on every view.
let loadFailure = null;
window.addEventListener('rockdem:load-failure', (ev) => { loadFailure = ev.detail; showFailure(loadFailure, 'Not loaded'); });

window.addEventListener('hashchange', () => {
  banner.hidden = true;
  if (loadFailure) showFailure(loadFailure, 'Not loaded');
  route();
});
window.rockdemStarted = true;  // index.html's fallback checks it
route();
// Load the other views' scripts now, so a script or library that cannot load is reported while
// the reader is still on the list, not only when a run is opened.
for (const spec of Object.values(lazyViews)) {
  spec.load().catch((e) => showFailure(new Error(`the script ${spec.path} failed to load (${e?.message ?? e})`), 'Not loaded'));
}
checkHealth();
setInterval(checkHealth, 15000);
