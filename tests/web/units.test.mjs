// The page's own arithmetic, under node (no browser, no service): the normalisation that draws
// the server's fits over the binned densities, checked against closed-form integrals and sums;
// the scaling line; the reading of stats answers and 422 field names; the number formats.
//
//   node tests/web/units.test.mjs
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { continuousNorm, discreteNorm, fittedDensity, scalingLine } from '../../web/js/fitcurve.js';
import { withError } from '../../web/js/format.js';
import { normaliseField } from '../../web/js/job_form.js';
import { QUANTITIES, bins, collapseOf, fitOf, scalingOf, statsQuantity, timeKeeping } from '../../web/js/model.js';

const close = (actual, expected, rel, what) =>
  assert.ok(Math.abs(actual - expected) <= rel * Math.abs(expected), `${what}: ${actual} vs ${expected}`);

test('continuous normalisation: ∫ x^-a from xmin is xmin^(1-a)/(a-1) when the cutoff is far away', () => {
  close(continuousNorm({ exponent: 2.5, cutoff: 1e12, shape: 1 }, 3), Math.pow(3, -1.5) / 1.5, 1e-4, 'a = 2.5');
});

test('continuous normalisation: ∫ exp(-x/x*) from xmin is x* exp(-xmin/x*)', () => {
  close(continuousNorm({ exponent: 0, cutoff: 10, shape: 1 }, 2), 10 * Math.exp(-0.2), 1e-6, 'a = 0, c = 1');
});

test('continuous normalisation: ∫ exp(-(x/s)²) from ~0 is s√π/2', () => {
  close(continuousNorm({ exponent: 0, cutoff: 7, shape: 2 }, 1e-9), (7 * Math.sqrt(Math.PI)) / 2, 1e-6, 'a = 0, c = 2');
});

test('discrete normalisation: Σ k^-2 from 1 is π²/6', () => {
  close(discreteNorm({ exponent: 2 }, 1), (Math.PI * Math.PI) / 6, 1e-9, 'ζ(2)');
});

test('discrete normalisation: Σ exp(-k/x*) from 1 is a geometric series', () => {
  const q = Math.exp(-1 / 5);
  close(discreteNorm({ exponent: 0, cutoff: 5, shape: 1 }, 1), q / (1 - q), 1e-9, 'geometric');
});

test('the fitted density carries the fitted share n/N: p(xmin) = (n/N)(a-1)/xmin for a pure power law', () => {
  const b = [{ x: 2, p: 0.1, count: 60 }, { x: 20, p: 0.001, count: 40 }];
  const pts = fittedDensity({ exponent: 2.5, xmin: 2, n: 40 }, b);
  assert.equal(pts[0][0], 2);
  close(pts[0][1], (0.4 * 1.5) / 2, 1e-9, 'p(xmin)');
  // and falls as x^-a along the way
  const [x1, p1] = pts[pts.length - 1];
  close(p1, pts[0][1] * Math.pow(x1 / 2, -2.5), 1e-9, 'slope');
});

test('no fitted curve for a pure power law that cannot be normalised (a ≤ 1)', () => {
  assert.deepEqual(fittedDensity({ exponent: 0.9, xmin: 1, n: 5 }, [{ x: 1, p: 1, count: 5 }]), []);
});

test('the scaling line takes its intercept from the means when the service gives no prefactor', () => {
  const points = [1, 2, 4, 8, 16].map((x) => ({ x, y: 3 * Math.pow(x, 0.8), count: 10 }));
  const line = scalingLine({ points, exponent: 0.8 });
  close(line[0][1], 3, 1e-12, 'at Δ = 1');
  close(line[1][1], 3 * Math.pow(16, 0.8), 1e-12, 'at Δ = 16');
  const given = scalingLine({ points, exponent: 0.8, prefactor: 5, xmin: 2, xmax: 8 });
  assert.deepEqual(given.map((p) => p[0]), [2, 8]);
  close(given[0][1], 5 * Math.pow(2, 0.8), 1e-12, 'prefactor');
});

test('a quantity is found at the top of a stats answer, under the phase, or under distributions', () => {
  const size = QUANTITIES[0];
  const q = { bins: [{ x: 1, p: 0.5, count: 10 }, { x: 0, p: 1, count: 1 }], fit: { exponent: 2.2, exponent_sigma: 0.1, xmin: 1, n: 10 } };
  for (const answer of [{ size: q }, { pre: { size: q } }, { phases: { pre: { size: q } } }, { distributions: { size: q } }]) {
    assert.equal(statsQuantity(answer, 'pre', size), q, JSON.stringify(answer));
  }
  assert.equal(statsQuantity({ energy: q }, 'pre', size), undefined);
  assert.deepEqual(bins(q), [{ x: 1, p: 0.5, count: 10 }], 'x = 0 cannot sit on a log axis');
  assert.equal(fitOf(q).exponentErr, 0.1);
  const sc = scalingOf({ post: { energy_vs_size: { bins: [{ x: 2, mean: 3, count: 4 }], fit: { exponent: 1.1 } } } }, 'post', { aliases: ['energy_vs_size'] });
  assert.deepEqual(sc.points, [{ x: 2, y: 3, count: 4 }]);
  assert.equal(sc.exponent, 1.1);
});

test('422 field names in any common spelling name the same input', () => {
  for (const f of ['sample.particles', '/sample/particles', '$.sample.particles', 'sample/particles']) {
    assert.equal(normaliseField(f), 'sample.particles', f);
  }
});

test('an exponent is shown with two significant digits of its uncertainty', () => {
  assert.equal(withError(2.2234, 0.047), '2.223 ± 0.047');
  assert.equal(withError(2.2234, 0.47), '2.22 ± 0.47');
  assert.equal(withError(1200, 310), '1200 ± 310');
});

// ---- the 3D view's data (web/js/cascade_data.js) ------------------------------------------
const cascade = await import('../../web/js/cascade_data.js');

test('events stream in pages after the last seq until next_after is null, and the cloud holds them all', async () => {
  const all = Array.from({ length: 45 }, (_, k) => ({ seq: k + 1, t: 10 * k, x: k, y: -k, z: 2 * k, energy: k + 1, strain: k / 1000 }));
  const asked = [];
  const fetchPage = async (after, limit) => {
    asked.push(after);
    const events = all.filter((e) => e.seq > after).slice(0, limit);
    return { events, next_after: events.length === limit ? events.at(-1).seq : null, total: all.length };
  };
  const cloud = new cascade.EventCloud(4);
  const loaded = await cascade.streamEvents(fetchPage, (events) => cloud.append(events, 'strain'), { pageSize: 20 });
  assert.equal(loaded, 45);
  assert.deepEqual(asked, [0, 20, 40]);
  assert.equal(cloud.n, 45);
  assert.deepEqual([...cloud.position.subarray(3 * 44, 3 * 45)], [44, -44, 88]);
  assert.equal(cloud.countUpTo(0.0095), 10, 'strains 0 … 0.009 are ≤ 0.0095');
  assert.equal(cloud.countUpTo(Infinity), 45);
  assert.equal(cloud.countUpTo(-1), 0);
  const imported = new cascade.EventCloud();
  imported.append(all.slice(0, 5).map(({ strain, ...e }) => e), 't');
  assert.equal(imported.countUpTo(25), 3, 'imported catalogues grow along t');
});

test('each event takes the burst whose [first_t, last_t] holds its time', () => {
  const times = Float64Array.from([1, 2, 2, 30, 31, 80, 200]);
  const bursts = [{ index: 0, first_t: 1, last_t: 2 }, { index: 1, first_t: 30, last_t: 31 }, { index: 2, first_t: 80, last_t: 80 },
    { index: 3, first_t: 200, last_t: 200 }];
  assert.deepEqual([...cascade.burstOfEvents(times, times.length, bursts)], [0, 0, 0, 1, 1, 2, 3]);
  assert.deepEqual([...cascade.burstOfEvents(times, 3, [])], [-1, -1, -1]);
});

test('point colours: viridis from 0.15 for the first strain to its end for the last, the phase colours on either side of the peak', () => {
  const cloud = new cascade.EventCloud();
  cloud.append([0, 0.5, 1].map((s, k) => ({ x: 0, y: 0, z: 0, energy: 1, t: k, strain: s })), 'strain');
  assert.deepEqual(cascade.viridis(0).map((v) => +v.toFixed(3)), [0.267, 0.005, 0.329]);
  const byStrain = cascade.colourEvents(cloud, 'strain');
  // The first strain sits at 0.15 of viridis: 0.6 of the way from its first stop to its second.
  assert.deepEqual([...byStrain.subarray(0, 3)].map((v) => +v.toFixed(4)), [0.2454, 0.1952, 0.4586]);
  assert.deepEqual([...byStrain.subarray(6, 9)].map((v) => +v.toFixed(3)), [0.993, 0.906, 0.144]);
  const byPhase = cascade.colourEvents(cloud, 'phase', { peak: 0.5, pre: '#ff0000', post: '#0000ff' });
  assert.deepEqual([...byPhase], [1, 0, 0, 1, 0, 0, 0, 0, 1]);
});

test('point sizes grow with log energy from the smallest to the largest diameter', () => {
  const cloud = new cascade.EventCloud();
  cloud.append([1, 10, 100].map((e, k) => ({ x: 0, y: 0, z: 0, energy: e, t: k, strain: 0 })), 'strain');
  assert.deepEqual([...cascade.sizeEvents(cloud, { smallest: 2, largest: 8 })], [2, 5, 8]);
});

test('a dense cloud gets finer points: diameters shrink as 1/√n past 20 000 events, down to 1.5 px', () => {
  assert.deepEqual(cascade.sizeRangeFor(288), { smallest: 2.5, largest: 9 });
  assert.deepEqual(cascade.sizeRangeFor(80000), { smallest: 1.5, largest: 4.5 });
  assert.deepEqual(cascade.sizeRangeFor(2e7), { smallest: 1.5, largest: 3 });
});

test('events CSV rows follow the events answer’s columns, nulls empty, booleans 0/1', () => {
  const row = cascade.eventsCsvRows([{ seq: 3, t: 120, beam_id: 7, i: 1, j: 2, x: 0.5, y: -1, z: 3, energy: 0.25, axial_strain: null,
    stretch_term: 0.1, bend_term: 0.9, mode: 'bend', clamped: false, strain: 0.002 }]);
  assert.equal(row, '3,120,7,1,2,0.5,-1,3,0.25,,0.1,0.9,bend,0,0.002');
  assert.equal(cascade.EVENT_COLUMNS.length, row.split(',').length);
});

test('time keeping reads the run’s time record: mode, driving and the held share of the steps', () => {
  assert.equal(timeKeeping({ steps: 1324801, time: { mode: 'physical', driving: 'adiabatic', held_steps: 529420 } }),
    'physical time, adiabatic driving (held 40 % of 1\u2009324\u2009801 steps)');
  assert.equal(timeKeeping({ steps: 1000, time: { mode: 'literal', driving: 'constant', held_steps: 0 } }),
    'literal time, constant driving');
  // A record from before the store kept the driving: constant; no record at all: nothing to say.
  assert.equal(timeKeeping({ steps: 10, time: { mode: 'physical' } }), 'physical time, constant driving');
  assert.equal(timeKeeping({ steps: 10, time: null }), undefined);
});

test('the events_page parameter sets the 3D view’s page size within the API’s limit, else the default', () => {
  assert.equal(cascade.eventsPageSize('7'), 7);
  assert.equal(cascade.eventsPageSize(String(cascade.EVENTS_PAGE_MAX)), cascade.EVENTS_PAGE_MAX);
  for (const bad of [null, '', '0', '-3', '2.5', 'ten', String(cascade.EVENTS_PAGE_MAX + 1)]) {
    assert.equal(cascade.eventsPageSize(bad), cascade.EVENTS_PAGE, `events_page=${bad}`);
  }
});

test('a tint keeps the given share of the colour over white', async () => {
  const { tint } = await import('../../web/js/colors.js');
  assert.equal(tint('#000000', 0.5), '#808080');
  assert.equal(tint('#1f5fa8', 1), '#1f5fa8');
  assert.equal(tint('#1f5fa8', 0), '#ffffff');
});

test('the scaling answer becomes one collapse series per N: (Δ/N^D, Δ^τ p), empty or bad points dropped', () => {
  const answer = {
    tau: 1.8, tau_err: 0.02, D: 0.9, D_err: 0.1,
    groups: [
      { n: 2000, particles: 2010, runs: [1, 2], collapse: [{ size: 2, p: 0.2, count: 40, x: 2 / 2010 ** 0.9, y: 2 ** 1.8 * 0.2 }, { size: 3, p: 0, count: 0, x: 1, y: 0 }] },
      { n: 5000, particles: 5000, runs: [3], collapse: [] },
    ],
  };
  const c = collapseOf(answer);
  assert.equal(c.tau, 1.8);
  assert.equal(c.dErr, 0.1);
  assert.equal(c.series.length, 2);
  assert.equal(c.series[0].runs, 2);
  assert.deepEqual(c.series[0].bins, [{ x: 2 / 2010 ** 0.9, p: 2 ** 1.8 * 0.2, count: 40 }]);
  assert.deepEqual(c.series[1].bins, []);
  assert.deepEqual(collapseOf(null).series, []);
});
