// bench_prepare: prepares one sample and prints its figures and the wall time.
//   bench_prepare [--particles N] [--seed S] [--friction MU] [--rolling MU_R] [--batch B]
//                 [--gap G] [--network contact|delaunay|regular] [--sigma S] [--threads T]
//                 [--out PREFIX]   (writes PREFIX.particles `id x y z r` and PREFIX.beams `i j`)
//   bench_prepare --grid-scaling 1   times the neighbour grid alone on random ratio-20 clouds.
// After the figures it re-bonds the same packing with other gap tolerances and networks
// (bonding is cheap) to show the ⟨n_c⟩ each would give. The deposition knobs (--dt, --skin,
// --sleep-depth, --batch-cap, --relax-cap, …) apply to the full preparation and to
// --deposition-only 1 (deposition alone, with where its steps and CPU went).
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "rockdem/enum_names.hpp"
#include "rockdem/prepare.hpp"
#include "neighbor/hierarchical_grid.hpp"
#include "sample/bonding.hpp"
#include "sample/deposition.hpp"
#include "sample/random.hpp"

#include <chrono>
#include <ctime>

using namespace rockdem;

namespace {

/// Build time of the hierarchical grid on random clouds of log-uniform radii in [1, 20] at
/// solid fraction 0.3: near-linear growth in N is the claim of neighbor/pair_search.hpp.
void grid_scaling() {
    std::printf("grid scaling (radii 1..20 log-uniform, solid fraction 0.3, skin 0.5):\n");
    for (std::size_t n : {2500u, 5000u, 10000u, 20000u, 40000u, 80000u}) {
        Random rng(n);
        std::vector<double> r(n);
        double volume = 0;
        for (auto& x : r) {
            x = std::exp(rng.uniform() * std::log(20.0));
            volume += 4.0 / 3.0 * M_PI * x * x * x;
        }
        const double side = std::cbrt(volume / 0.3);
        std::vector<Vec3> x(n);
        for (auto& p : x) p = {rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, side)};
        HierarchicalGrid grid;
        std::vector<CandidatePair> pairs;
        double best = 1e300;
        for (int rep = 0; rep < 3; ++rep) {
            // Process CPU time: the machine is shared, wall time measures the neighbours' load.
            const std::clock_t t0 = std::clock();
            grid.find(x, r, 0.5, {}, pairs);
            best = std::min(best, double(std::clock() - t0) / CLOCKS_PER_SEC);
        }
        std::printf("  N %6zu  pairs %7zu  %.2f ms CPU  %.0f ns/particle\n", n, pairs.size(), 1e3 * best, 1e9 * best / n);
    }
}

}  // namespace

int main(int argc, char** argv) {
    SampleParams sp;
    BeamParams bp;
    uint64_t seed = 1;
    std::string out_prefix;
    bool deposition_only = false;
    DepositionControls ctl;
    for (int a = 1; a + 1 < argc; a += 2) {
        const std::string k = argv[a];
        const char* v = argv[a + 1];
        if (k == "--particles") sp.particles = std::atoi(v);
        else if (k == "--seed") seed = std::strtoull(v, nullptr, 10);
        else if (k == "--friction") sp.deposition.friction = std::atof(v);
        else if (k == "--rolling") sp.deposition.rolling_friction = std::atof(v);
        else if (k == "--batch") sp.deposition.batch = std::atoi(v);
        else if (k == "--gap") bp.gap_tolerance = std::atof(v);
        else if (k == "--sigma") sp.radius_sigma = std::atof(v);
        else if (k == "--threads") omp_set_num_threads(std::atoi(v));
        else if (k == "--out") out_prefix = v;
        else if (k == "--rebond") {
            // Re-bond a saved packing (PREFIX.particles, PREFIX.beams) with larger gap tolerances.
            const std::string prefix = v;
            Sample t = load_sample(prefix + ".particles", prefix + ".beams", bp);
            for (double gap : {0.001, 0.16, 0.2, 0.23, 0.26, 0.3}) {
                BeamParams b = bp;
                b.gap_tolerance = gap;
                t.bonds = bond_particles(t.position, t.radius, b, sp.radius_mode).bonds;
                measure_sample(t, sp);
                const auto& h = t.figures.contact_histogram;
                std::printf("  contact  g_tol %.3f  beams %lld  <n_c> %.3f  tail rate %.3f  p(0..3) %.3f %.3f %.3f %.3f\n", gap,
                            (long long)t.figures.beams, t.figures.mean_contacts, t.figures.contact_tail_rate,
                            double(h[0]) / t.size(), double(h[1]) / t.size(), double(h[2]) / t.size(), double(h[3]) / t.size());
            }
            if (!out_prefix.empty()) {  // --out before --rebond: beams at the current --gap / default g_tol
                t.bonds = bond_particles(t.position, t.radius, bp, sp.radius_mode).bonds;
                FILE* fb = std::fopen((out_prefix + ".beams").c_str(), "w");
                if (!fb) return 1;
                for (const auto& b : t.bonds) std::fprintf(fb, "%d %d\n", b.i, b.j);
                std::fclose(fb);
                std::printf("wrote %zu beams (g_tol %.3f) to %s.beams\n", t.bonds.size(), bp.gap_tolerance, out_prefix.c_str());
            }
            return 0;
        }
        else if (k == "--deposition-only") deposition_only = std::atoi(v) != 0;
        else if (k == "--dt") ctl.dt = std::atof(v);
        else if (k == "--insertion") ctl.insertion = std::string(v) == "slab" ? DepositionControls::Insertion::slab : DepositionControls::Insertion::surface;
        else if (k == "--drop-max") ctl.drop_max = std::atof(v);
        else if (k == "--rest") ctl.batch_rest_speed = std::atof(v);
        else if (k == "--sleep-speed") ctl.sleep_speed = std::atof(v);
        else if (k == "--sleep-depth") ctl.sleep_depth_in_rmax = std::atof(v);
        else if (k == "--skin") ctl.skin = std::atof(v);
        else if (k == "--relax-cap") ctl.max_relax_steps = std::atoll(v);
        else if (k == "--wake") ctl.relax_wakes_sleepers = std::atoi(v) != 0;
        else if (k == "--batch-cap") ctl.max_batch_steps = std::atoll(v);
        else if (k == "--gravity") sp.deposition.gravity = std::atof(v);
        else if (k == "--grid-scaling") {
            grid_scaling();
            return 0;
        }
        else if (k == "--network") {
            const auto n = enum_from_name<BeamNetwork>(v);
            if (!n) {
                std::fprintf(stderr, "--network %s: not contact, delaunay or regular\n", v);
                return 2;
            }
            bp.network = *n;
        } else {
            std::fprintf(stderr, "unknown option %s\n", k.c_str());
            return 2;
        }
    }
    if (deposition_only) {
        Deposition d(sp, deposition_contact_params(sp), seed, ctl);
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        double shown = -1;
        Packing p = d.run(
            [&](int64_t step, double fraction) {
                if (fraction - shown >= 0.1) {
                    std::fprintf(stderr, "  step %lld  %.0f%%  %.1f s CPU\n", (long long)step, 100 * fraction,
                                 double(std::clock() - c0) / CLOCKS_PER_SEC);
                    shown = fraction;
                }
            },
            nullptr);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const DepositionStats& st = p.stats;
        std::printf("dt %.4f  inserted %lld  kept %zu  steps %lld (batches %lld: %lld steps %.1f s CPU; relax %lld steps %.1f s CPU, relaxed %d)\n",
                    d.dt(), (long long)p.inserted, p.radius.size(), (long long)p.steps, (long long)st.batches,
                    (long long)st.batch_steps, st.batch_cpu, (long long)st.relax_steps, st.relax_cpu, int(p.relaxed));
        double vol = 0;
        for (double r : p.radius) vol += 4.0 / 3.0 * M_PI * r * r * r;
        const double vcyl = M_PI * 0.25 * sp.diameter() * sp.diameter() * sp.height();
        std::printf("porosity %.4f  end E_kin %.3g  max contact speed %.3g\n", 1 - vol / vcyl, p.kinetic_energy, p.max_speed);
        std::printf("mean active %.0f  mean pairs %.0f  builds %lld  wall %.1f s  CPU %.1f s\n",
                    st.active_steps / double(p.steps), st.pair_steps / double(p.steps), (long long)d.neighbor_builds(),
                    wall, double(std::clock() - c0) / CLOCKS_PER_SEC);
        return 0;
    }
    double last = -1;
    const std::clock_t cpu_start = std::clock();
    const Sample s = prepare_sample(sp, bp, seed, ctl, [&](const Progress& p) {
        if (p.fraction - last >= 0.05 || p.phase == Phase::bonding) {
            std::fprintf(stderr, "  %s step %lld  %.0f%%\n", phase_name(p.phase), (long long)p.step, 100 * p.fraction);
            last = p.fraction;
        }
    });
    const SampleFigures& f = s.figures;
    std::printf("target N          %d (D = %.2f, H = %.2f)\n", sp.particles, s.diameter, s.height);
    std::printf("particles N       %lld (inserted %lld)\n", (long long)f.particles, (long long)f.inserted);
    std::printf("beams             %lld (triangulation edges %lld, added overlapping non-Delaunay %lld)\n",
                (long long)f.beams, (long long)f.triangulation_edges, (long long)f.added_contacts);
    std::printf("porosity Phi      %.4f\n", f.porosity);
    std::printf("<n_c>             %.3f\n", f.mean_contacts);
    std::printf("p(n_c) tail rate  %.3f  (ln p = a - rate*n_c, n_c > 3)\n", f.contact_tail_rate);
    std::printf("max overlap       %.4f min(R_i,R_j)\n", f.max_overlap);
    std::printf("final height      %.2f\n", f.final_height);
    std::printf("deposition steps  %lld (relaxed: %s)\n", (long long)f.deposition_steps, f.relaxed ? "yes" : "no");
    std::printf("wall time         %.1f s, CPU %.1f s (threads %d)\n", f.wall_seconds,
                double(std::clock() - cpu_start) / CLOCKS_PER_SEC, omp_get_max_threads());
    std::printf("p(n_c):");
    for (std::size_t k = 0; k < f.contact_histogram.size(); ++k)
        std::printf(" %zu:%.4f", k, double(f.contact_histogram[k]) / double(f.particles));
    std::printf("\np(R) bins [R_lo, R_hi) measured / target:\n");
    for (std::size_t k = 0; k < f.radius_density.size(); ++k)
        std::printf("  %6.2f %6.2f  %.5f  %.5f\n", f.radius_bin_edges[k], f.radius_bin_edges[k + 1], f.radius_density[k],
                    f.radius_target[k]);
    std::printf("re-bonding the same packing:\n");
    for (double gap : {0.001, 0.01, 0.03, 0.05, 0.1, 0.16}) {
        BeamParams b = bp;
        b.network = BeamNetwork::contact;
        b.gap_tolerance = gap;
        Sample t = s;
        t.bonds = bond_particles(t.position, t.radius, b, sp.radius_mode).bonds;
        measure_sample(t, sp);
        std::printf("  contact  g_tol %.3f  beams %lld  <n_c> %.3f  tail rate %.3f  p(0..3) %.3f %.3f %.3f %.3f\n", gap,
                    (long long)t.figures.beams, t.figures.mean_contacts, t.figures.contact_tail_rate,
                    double(t.figures.contact_histogram[0]) / t.size(),
                    t.figures.contact_histogram.size() > 1 ? double(t.figures.contact_histogram[1]) / t.size() : 0.0,
                    t.figures.contact_histogram.size() > 2 ? double(t.figures.contact_histogram[2]) / t.size() : 0.0,
                    t.figures.contact_histogram.size() > 3 ? double(t.figures.contact_histogram[3]) / t.size() : 0.0);
    }
    for (BeamNetwork net : {BeamNetwork::delaunay, BeamNetwork::regular}) {
        BeamParams b = bp;
        b.network = net;
        Sample t = s;
        t.bonds = bond_particles(t.position, t.radius, b, sp.radius_mode).bonds;
        measure_sample(t, sp);
        std::printf("  %-8s  beams %lld  <n_c> %.3f\n", c_name_of(net),
                    (long long)t.figures.beams, t.figures.mean_contacts);
    }
    if (!out_prefix.empty()) {
        FILE* fp = std::fopen((out_prefix + ".particles").c_str(), "w");
        FILE* fb = std::fopen((out_prefix + ".beams").c_str(), "w");
        if (!fp || !fb) {
            std::fprintf(stderr, "cannot write %s.*\n", out_prefix.c_str());
            return 1;
        }
        std::fprintf(fp, "# N %zu D %.17g H %.17g Rmin 1 (id x y z r)\n", s.size(), s.diameter, s.height);
        for (std::size_t i = 0; i < s.size(); ++i)
            std::fprintf(fp, "%zu %.17g %.17g %.17g %.17g\n", i, s.position[i].x, s.position[i].y, s.position[i].z,
                         s.radius[i]);
        for (const auto& b : s.bonds) std::fprintf(fb, "%d %d\n", b.i, b.j);
        std::fclose(fp);
        std::fclose(fb);
    }
    return 0;
}
