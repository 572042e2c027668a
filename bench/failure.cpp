// Run to failure with the defaults (docs/model.md §6, §11; docs/calibration.md): the calibration benchmark.
//
//   bench_failure [--config F] [--set PATH=VALUE]... [--particles N] [--seed S] [--threads T]
//       prepares an N-particle sample (default 2000) with the configuration's sample and beam
//       parameters (without --config: the literal preset), compresses it to failure and
//       prints first-break strain, peak strain and stress, breaks, bursts at t_c = 25 steps,
//       post-peak shares, break modes, steps, wall and CPU time and the load average.
//   --file F --beams-file B      load the sample instead of preparing it (sample.file, §13);
//   --peer N [--peer-dir DIR]    the peer sample N (2000 in tests/data; 5000, 20000 from DIR or
//                                $ROCKDEM_PEER_SAMPLES, bench/peer_samples.hpp);
//   --save PREFIX                write the prepared sample to PREFIX.particles / PREFIX.beams.
//   Sensitivity switches (§11 sweep): --network contact|delaunay, --lambda X, --gtol X,
//   (--network and --gtol bond a prepared sample: refused with --peer or --beams-file);
//   --tension-only, --compression, --beta X, --dt X, --friction X, --max-strain X,
//   --stop-fraction X, --ep X (Hertz E_p), --twist (Θ includes twist), --timoshenko,
//   --no-contacts (unbonded pairs never touch: how much load do the Hertz contacts carry?).
//   Every short flag is a --set of one configuration field, read and checked as `rockdem run`
//   reads a configuration (bench_config.hpp). Time: --physical (physical time mode, §6.5; Δt
//   and t_c "auto" unless given), --rate X
//   (ε̇Δt), --strain-per-tc X (the physical mode's strain per t_c), --dt-auto, --adiabatic
//   [--quiet-tc Q] (the platen holds from each break until Q t_c have passed quietly; t_c is the
//   run's own, not --tc's); --tc T overrides the t_c bursts are cut with; --events out.csv
//   writes every break (t, integration-free loading time, strain, beam) for catalogue comparisons.
//   --curve out.csv writes σ(ε) and the cumulative breaks; --label L tags the one-line summary
//   (`RESULT label key=value ...`) used for the README sweep table.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/power_law.hpp"
#include "bench_clock.hpp"
#include "bench_config.hpp"
#include "peer_samples.hpp"
#include "loading/loading_simulation.hpp"
#include "loading/stress_monitor.hpp"
#include "rockdem/enum_names.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

constexpr int kStressWindow = 1000;  ///< as run_loading: §6.3 smoothing window and §6.4 "consecutive steps"

/// One break as the diagnostic needs it: when, and which term of §3.7 broke it.
struct BreakRecord {
    int64_t step;
    int32_t beam;
    double strain;
    enum Kind : int8_t { compressive, tensile, bend } kind;
    bool clamped;
};

struct FailureSink final : EventSink {
    std::vector<BreakRecord> breaks;
    std::vector<CurvePoint> curve;
    void on_breaks(std::span<const BreakEvent> events) override {
        for (const auto& e : events) {
            const auto kind = e.mode == BreakMode::bend ? BreakRecord::bend
                              : e.axial_strain < 0       ? BreakRecord::compressive
                                                         : BreakRecord::tensile;
            breaks.push_back({e.step, e.beam_id, e.strain, kind, e.clamped});
        }
    }
    void on_curve(const CurvePoint& p) override { curve.push_back(p); }
    void on_progress(const Progress&) override {}
};

/// Bursts of §7.2 in one pass (consecutive breaks closer than t_c belong together, strict <),
/// split at the peak step (§7.4: a burst is post-peak when its first break is).
struct BurstCount {
    int64_t bursts = 0, post_bursts = 0, post_breaks = 0;
};

BurstCount count_bursts(const std::vector<BreakRecord>& breaks, double tc, int64_t peak_step) {
    BurstCount c;
    for (std::size_t k = 0; k < breaks.size(); ++k) {
        const bool starts = k == 0 || static_cast<double>(breaks[k].step - breaks[k - 1].step) >= tc;
        if (starts) {
            ++c.bursts;
            if (breaks[k].step > peak_step) ++c.post_bursts;
        }
        if (breaks[k].step > peak_step) ++c.post_breaks;
    }
    return c;
}

/// The catalogue figures the time-mode study compares: pre-peak bursts, their mean and largest
/// size, the coefficient of variation of the gaps between consecutive breaks, and the pure
/// power-law exponent of the pre-peak burst sizes above the KS-chosen xmin.
struct CatalogueFigures {
    int64_t pre_bursts = 0, largest = 0;
    double mean_size = 0, gap_cv = 0;
    std::string tau_text = "—";
    std::string z_text = "—";  ///< power law of the pre-peak waiting times (in t_c) from 1 t_c
};

CatalogueFigures catalogue_figures(const std::vector<BreakRecord>& breaks, double tc, int64_t peak_step) {
    CatalogueFigures f;
    std::vector<double> sizes, waits;
    int64_t size = 0, last_end = -1;
    bool pre = true;
    double gap_sum = 0, gap_sq = 0;
    for (std::size_t k = 0; k <= breaks.size(); ++k) {
        const bool starts = k == breaks.size() || k == 0 || static_cast<double>(breaks[k].step - breaks[k - 1].step) >= tc;
        if (k > 0 && k < breaks.size()) {
            const double g = static_cast<double>(breaks[k].step - breaks[k - 1].step);
            gap_sum += g;
            gap_sq += g * g;
        }
        if (starts && size > 0 && pre) sizes.push_back(static_cast<double>(size));
        if (k == breaks.size()) break;
        if (starts) {
            size = 0;
            pre = breaks[k].step <= peak_step;
            if (pre && last_end >= 0) waits.push_back(static_cast<double>(breaks[k].step - last_end) / tc);
        }
        last_end = breaks[k].step;
        ++size;
    }
    f.pre_bursts = static_cast<int64_t>(sizes.size());
    for (double s : sizes) {
        f.mean_size += s;
        f.largest = std::max<int64_t>(f.largest, static_cast<int64_t>(s));
    }
    if (!sizes.empty()) f.mean_size /= static_cast<double>(sizes.size());
    const double ng = static_cast<double>(breaks.size() > 1 ? breaks.size() - 1 : 1);
    const double mean_gap = gap_sum / ng;
    if (mean_gap > 0) f.gap_cv = std::sqrt(std::max(0.0, gap_sq / ng - mean_gap * mean_gap)) / mean_gap;
    try {
        const analysis::XminScan scan = analysis::scan_xmin(analysis::SortedSample(sizes, true), {20, 120});
        char text[128];
        std::snprintf(text, sizeof text, "%.2f ± %.2f (xmin %.0f, n %lld)", scan.best.alpha, scan.best.sigma,
                      scan.best.xmin, static_cast<long long>(scan.best.n));
        f.tau_text = text;
    } catch (const std::invalid_argument&) {
        // too few bursts for a tail: "—"
    }
    if (waits.size() >= 2) {
        // From t_c itself: the shortest waiting time there can be (§7.2), so no xmin to choose.
        const analysis::PowerLawFit z = analysis::fit_power_law(analysis::SortedSample(waits, false), 1.0);
        char text[128];
        std::snprintf(text, sizeof text, "%.2f ± %.2f (from 1 t_c, n %lld)", z.alpha, z.sigma,
                      static_cast<long long>(z.n));
        f.z_text = text;
    }
    return f;
}

/// Radial strain of the free particles: least-squares ρ = (1 + ε_r) ρ0 (lateral expansion).
double radial_strain(const LoadingSimulation& sim, const Sample& sample) {
    double num = 0, den = 0;
    const ParticleState& p = sim.particles();
    for (std::size_t k = 0; k < p.size(); ++k) {
        if (p.clamped(k)) continue;
        const Vec3& x0 = sample.position[static_cast<std::size_t>(sim.sample_id(k))];
        const double r0 = std::hypot(x0.x, x0.y), r = std::hypot(p.x[k].x, p.x[k].y);
        num += r * r0;
        den += r0 * r0;
    }
    return den > 0 ? num / den - 1 : 0;
}

void write_sample(const Sample& s, const std::string& prefix) {
    std::ofstream p(prefix + ".particles"), b(prefix + ".beams");
    if (!p || !b) throw std::runtime_error("cannot write " + prefix + ".particles/.beams");
    p.precision(17);
    p << "# N " << s.size() << " D " << s.diameter << " H " << s.height << "\n";
    for (std::size_t k = 0; k < s.size(); ++k)
        p << k << ' ' << s.position[k].x << ' ' << s.position[k].y << ' ' << s.position[k].z << ' ' << s.radius[k] << '\n';
    for (const Bond& bond : s.bonds) b << bond.i << ' ' << bond.j << '\n';
}

struct Options {
    RunConfig config;
    std::string file, beams_file, save, curve_file, events_file, label = "run";
    std::string peer, peer_dir;  ///< --peer N, resolved after all arguments are read
    double tc = 0;  ///< 0: the run's own t_c
    bool contacts = true;
};

/// The configuration's short flags; every other field through --set (bench_config.hpp).
bench::BenchConfig bench_config() {
    return bench::BenchConfig({{"--particles", "sample.particles"},
                        {"--seed", "seed"},
                        {"--threads", "threads"},
                        {"--network", "beams.network"},
                        {"--lambda", "beams.radius_factor"},
                        {"--gtol", "beams.gap_tolerance"},
                        {"--tension-only", "beams.tension_only", "true"},
                        {"--compression", "beams.tension_only", "false"},
                        {"--beta", "beams.damping"},
                        {"--dt", "loading.dt"},
                        {"--friction", "contacts.friction"},
                        {"--max-strain", "loading.max_strain"},
                        {"--stop-fraction", "loading.stop_stress_fraction"},
                        {"--ep", "contacts.youngs_modulus"},
                        {"--twist", "beams.theta_includes_twist", "true"},
                        {"--timoshenko", "beams.theory", "timoshenko"},
                        {"--physical", "loading.time_mode", "physical"},
                        {"--rate", "loading.strain_rate_per_step"},
                        {"--strain-per-tc", "loading.strain_per_tc"},
                        {"--dt-auto", "loading.dt", "auto"},
                        {"--adiabatic", "loading.driving", "adiabatic"},
                        {"--quiet-tc", "loading.quiet_tc"}});
}

Options parse(int argc, char** argv) {
    Options o;
    bench::BenchConfig config = bench_config();
    std::string bonding_option;  // --network or --gtol: how a prepared sample is bonded
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++k];
        };
        if (a == "--network" || a == "--gtol") bonding_option = a;
        if (config.take(a, next)) continue;
        if (a == "--file") o.file = next();
        else if (a == "--beams-file") o.beams_file = next();
        else if (a == "--peer") o.peer = next();
        else if (a == "--peer-dir") o.peer_dir = next();
        else if (a == "--save") o.save = next();
        else if (a == "--curve") o.curve_file = next();
        else if (a == "--label") o.label = next();
        else if (a == "--no-contacts") o.contacts = false;
        else if (a == "--tc") o.tc = std::stod(next());
        else if (a == "--events") o.events_file = next();
        else
            throw std::invalid_argument("unknown argument " + a + " (the options:\n" + config.usage() +
                                        "and those at the top of bench/failure.cpp)");
    }
    o.config = config.config();
    if (!o.peer.empty()) std::tie(o.file, o.beams_file) = bench::peer_sample_files(o.peer, o.peer_dir);
    if (!bonding_option.empty() && !o.beams_file.empty())
        throw std::invalid_argument(bonding_option + " bonds a prepared sample; a loaded sample's beams come from its bonds file " +
                                    o.beams_file);
    return o;
}

/// The smoothed σ(ε) at `count` strains, with breaks and lateral strain (printed while running).
struct CurveTable {
    std::vector<double> strain, stress, radial;
    std::vector<int64_t> broken;
};

}  // namespace

int main(int argc, char** argv) try {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // rows appear as the run goes, also into a file
    const Options o = parse(argc, argv);
    const RunConfig& config = o.config;
    const auto t_prep = std::chrono::steady_clock::now();
    const double cpu_prep = bench::process_cpu_seconds();
    const Sample sample = o.file.empty() ? prepare_sample(config.sample, config.beams, config.seed)
                                         : load_sample(o.file, o.beams_file, config.beams);
    const double prep_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_prep).count();
    const double prep_cpu = bench::process_cpu_seconds() - cpu_prep;
    if (!o.save.empty()) write_sample(sample, o.save);
    std::printf("sample: %s, %zu particles, %zu beams (%.2f per particle), D %.1f H %.1f; %.1f s wall, %.1f s CPU\n",
                o.file.empty() ? "prepared" : o.file.c_str(), sample.size(), sample.bonds.size(),
                2.0 * static_cast<double>(sample.bonds.size()) / static_cast<double>(sample.size()), sample.diameter,
                sample.height, prep_wall, prep_cpu);

    LoadingSetup setup = resolve_setup(sample, config);
    setup.contacts = o.contacts;
    const TimeScale& time_scale = setup.time_scale;
    LoadingSimulation sim(sample, config, setup);
    StressMonitor monitor(kStressWindow, setup.curve_interval, config.loading.stop_stress_fraction,
                          config.loading.max_strain, time_scale.ramp_steps);
    FailureSink sink;
    const double load0 = bench::load_average();
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = bench::process_cpu_seconds();
    std::string reason;
    CurveTable table;
    const double table_every = 0.0005;  // strain between table rows
    double next_row = table_every;
    while (reason.empty()) {
        sim.step(sink);
        reason = monitor.push(sim.steps(), sim.strain(), sim.stress());
        if (sim.strain() >= next_row) {
            next_row += table_every;
            table.strain.push_back(sim.strain());
            table.stress.push_back(monitor.smoothed());
            table.broken.push_back(sim.broken());
            table.radial.push_back(radial_strain(sim, sample));
        }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = bench::process_cpu_seconds() - cpu0;

    const int64_t peak_step = monitor.peak_step();
    const double tc = o.tc > 0 ? o.tc : static_cast<double>(time_scale.tc_steps);
    const BurstCount bursts = count_bursts(sink.breaks, tc, peak_step);
    const CatalogueFigures fig = catalogue_figures(sink.breaks, tc, peak_step);
    int64_t modes[2][3] = {{0, 0, 0}, {0, 0, 0}}, clamped = 0;
    for (const auto& b : sink.breaks) {
        ++modes[b.step > peak_step][b.kind];
        clamped += b.clamped;
    }
    const double last_stress = sink.curve.empty() ? 0 : sink.curve.back().stress;

    std::printf("config: network %s, lambda %.2f, tension_only %d, twist %d, beta %.3f, dt %.3f, stop fraction %.3f, "
                "E_p %.1f, mu %.2f, contacts %d, threads %d\n",
                name_of(config.beams.network).c_str(), config.beams.radius_factor,
                config.beams.tension_only ? 1 : 0, config.beams.theta_includes_twist ? 1 : 0, config.beams.damping,
                time_scale.dt, config.loading.stop_stress_fraction, config.contacts.youngs_modulus, config.contacts.friction,
                o.contacts ? 1 : 0, setup.lanes);
    std::printf("  strain     sigma_avg   broken  radial_strain\n");
    for (std::size_t k = 0; k < table.strain.size(); ++k)
        std::printf("  %.5f  %.4e  %7lld  %+.5f\n", table.strain[k], table.stress[k],
                    static_cast<long long>(table.broken[k]), table.radial[k]);
    std::printf("stop: %s at strain %.5f, sigma_end/sigma_c %.3f\n", reason.c_str(), sim.strain(),
                monitor.peak_stress() > 0 ? last_stress / monitor.peak_stress() : 0.0);
    std::printf("first break at strain %.5f; peak sigma_c %.4e at eps_c %.5f (step %lld)\n", sim.first_break_strain(),
                monitor.peak_stress(), monitor.peak_strain(), static_cast<long long>(peak_step));
    std::printf("breaks %lld of %zu beams (%lld next to a clamp); bursts (tc = %.0f) %lld\n",
                static_cast<long long>(sim.broken()), sample.bonds.size(), static_cast<long long>(clamped),
                tc, static_cast<long long>(bursts.bursts));
    std::printf("time: %s, dt %.4f tau0, strain per step %.3e, t_c %.0f steps, c_L %.4f (affine %.4f), D0/2 crossing "
                "%.1f steps, Q_H %.2e\n",
                name_of(time_scale.mode).c_str(), time_scale.dt, time_scale.strain_per_step, tc,
                time_scale.wave_speed, time_scale.wave_speed_affine, time_scale.crossing_steps, time_scale.q_h);
    std::printf("catalogue: pre-peak bursts %lld (mean size %.2f, largest %lld), gap CV %.2f, "
                "tau (pure power law above the KS xmin, pre-peak sizes) %s, z (pre-peak waiting times) %s\n",
                static_cast<long long>(fig.pre_bursts), fig.mean_size, static_cast<long long>(fig.largest), fig.gap_cv,
                fig.tau_text.c_str(), fig.z_text.c_str());
    const double post_burst_share = bursts.bursts ? 100.0 * bursts.post_bursts / bursts.bursts : 0.0;
    const double post_break_share = sim.broken() ? 100.0 * bursts.post_breaks / sim.broken() : 0.0;
    std::printf("after the peak: %.1f %% of bursts, %.1f %% of broken beams (the paper: 3 %%, 12 %%)\n", post_burst_share,
                post_break_share);
    std::printf("break modes pre-peak:  stretch-compressive %lld, stretch-tensile %lld, bend %lld\n",
                static_cast<long long>(modes[0][0]), static_cast<long long>(modes[0][1]),
                static_cast<long long>(modes[0][2]));
    std::printf("break modes post-peak: stretch-compressive %lld, stretch-tensile %lld, bend %lld\n",
                static_cast<long long>(modes[1][0]), static_cast<long long>(modes[1][1]),
                static_cast<long long>(modes[1][2]));
    if (time_scale.hold_steps > 0)
        std::printf("adiabatic driving: the platen waits %lld steps after each break; held in %lld of the steps "
                    "(%.1f %%)\n",
                    static_cast<long long>(time_scale.hold_steps), static_cast<long long>(sim.held_steps()),
                    100.0 * static_cast<double>(sim.held_steps()) / static_cast<double>(std::max<int64_t>(1, sim.steps())));
    std::printf("steps %lld (ramp %lld), wall %.1f s, CPU %.1f s, %.2f M particle-steps/s wall, load average %.2f -> %.2f\n",
                static_cast<long long>(sim.steps()), static_cast<long long>(time_scale.ramp_steps), wall, cpu,
                static_cast<double>(sample.size()) * static_cast<double>(sim.steps()) / wall / 1e6, load0,
                bench::load_average());
    std::printf("RESULT %s first_break=%.5f eps_c=%.5f sigma_c=%.4e breaks=%lld bursts=%lld post_bursts=%.1f "
                "post_breaks=%.1f stop=%s end_ratio=%.3f steps=%lld tc=%.0f pre_bursts=%lld mean_size=%.2f "
                "gap_cv=%.2f tau=\"%s\" wall=%.0f cpu=%.0f\n",
                o.label.c_str(), sim.first_break_strain(), monitor.peak_strain(), monitor.peak_stress(),
                static_cast<long long>(sim.broken()), static_cast<long long>(bursts.bursts), post_burst_share,
                post_break_share, reason.c_str(),
                monitor.peak_stress() > 0 ? last_stress / monitor.peak_stress() : 0.0,
                static_cast<long long>(sim.steps()), tc,
                static_cast<long long>(fig.pre_bursts), fig.mean_size, fig.gap_cv, fig.tau_text.c_str(), wall, cpu);
    if (!o.events_file.empty()) {
        std::ofstream out(o.events_file);
        out.precision(10);
        out << "# peak_step " << peak_step << " tc " << tc << " sigma_c " << monitor.peak_stress() << " eps_c "
            << monitor.peak_strain() << "\n";
        out << "t,beam,strain\n";
        for (const auto& b : sink.breaks) out << b.step << ',' << b.beam << ',' << b.strain << '\n';
    }
    if (!o.curve_file.empty()) {
        std::ofstream out(o.curve_file);
        out << "step,strain,stress,broken\n";
        for (const auto& p : sink.curve) out << p.step << ',' << p.strain << ',' << p.stress << ',' << p.broken << '\n';
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_failure: %s\n", e.what());
    return 1;
}
