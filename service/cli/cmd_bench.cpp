// `rockdem bench`: engine throughput in the loading phase. Prepares (or, with --db, reuses) a
// sample, or loads one from files, then times S loading steps with breaking on; with
// --experiment, the whole run as `rockdem run` drives it (preset kun2014 unless --config), in
// strain bands.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_store.hpp"
#include "command.hpp"
#include "config/run_config.hpp"
#include "config_file.hpp"
#include "jobs/run_pipeline.hpp"
#include "progress_bar.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/simulation.hpp"
#include "store/store.hpp"

namespace rockdem::cli {
namespace {

Sample bench_sample(const Args& args, const RunConfig& config, bool& reused, double& seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    Sample s;
    reused = false;
    if (config.sample.file.empty() != config.sample.beams_file.empty())
        throw UsageError("--file and --beams-file go together");
    if (!config.sample.file.empty()) {
        s = load_sample(config.sample.file, config.sample.beams_file, config.beams);
    } else {
        ProgressBar bar;
        auto progress = [&bar](const Progress& p) { bar.update(p); };
        if (args.has("db")) {
            store::Store store = store::Store::open(db_path(args));
            const std::string key = jobs::stored_sample_key(config);
            if (auto found = store.find_sample(key)) {
                s = store.load_sample(found->id);
                reused = true;
            } else {
                s = prepare_sample(config.sample, config.beams, config.seed, progress);
                store.save_sample(key, static_cast<int64_t>(config.seed), config::to_json(config)["sample"].dump(), s);
            }
        } else {
            s = prepare_sample(config.sample, config.beams, config.seed, progress);
        }
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
}

/// Forwards progress to the bar and drops the events (what the run's store writer costs is
/// measured apart: docs/performance.md, the store against a sink that drops the events).
struct ProgressSink final : EventSink {
    ProgressBar* bar;
    explicit ProgressSink(ProgressBar* b) : bar(b) {}
    void on_breaks(std::span<const BreakEvent>) override {}
    void on_curve(const CurvePoint&) override {}
    void on_progress(const Progress& p) override { bar->update(p); }
};

nlohmann::json stages_json(const StageTimes& st) {
    return {{"integrate", st.integrate}, {"driving", st.driving},   {"neighbors", st.neighbors},
            {"beams", st.beams},         {"contacts", st.contacts}, {"boundary", st.boundary},
            {"events", st.events},       {"sink", st.sink},         {"monitor", st.monitor},
            {"checkpoints", st.checkpoints}, {"serial", st.serial}};
}

void print_stage_rows(const StageTimes& st) {
    const double total = st.total();
    auto row = [&](const char* name, double s) {
        std::printf("  %-11s %9.3f s  %5.1f %%\n", name, s, total > 0 ? 100 * s / total : 0.0);
    };
    row("integrate", st.integrate);
    row("driving", st.driving);
    row("neighbors", st.neighbors);
    row("beams", st.beams);
    row("contacts", st.contacts);
    row("boundary", st.boundary);
    row("events", st.events);
    row("sink", st.sink);
    row("monitor", st.monitor);
    row("checkpoints", st.checkpoints);
    row("(serial)", st.serial);
}

/// The run configuration of --experiment: --config FILE or the default configuration, with the
/// command line's sample, threads and strain on top (a configuration's threads stay unless
/// --threads is given; without either, one thread).
RunConfig experiment_config(const Args& args) {
    RunConfig config = args.has("config") ? load_config_file(args.get_or("config", "")).config
                                          : config::parse_run_config(nlohmann::json::object());
    if (args.has("particles")) config.sample.particles = static_cast<int>(args.get_int("particles", 20000, 20, 2000000));
    if (args.has("threads") || !args.has("config") || config.threads <= 0) config.threads = static_cast<int>(args.get_int("threads", 1, 1, 256));
    if (args.has("seed")) config.seed = static_cast<uint64_t>(args.get_int("seed", 1, 0, int64_t{1} << 53));
    if (args.has("file")) config.sample.file = args.get_or("file", "");
    if (args.has("beams-file")) config.sample.beams_file = args.get_or("beams-file", "");
    if (args.has("max-strain")) config.loading.max_strain = args.get_double("max-strain", 0.02, 1e-9, 0.999);
    return config;
}

int experiment_command(const Args& args) {
    if (args.has("steps")) throw UsageError("--steps does not go with --experiment (it runs to the stop rule or --max-strain)");
    const RunConfig config = experiment_config(args);
    ExperimentOptions options;
    // Down to 1e-6: a band of fewer steps than that would print a row every few hundred steps.
    options.band_strain = args.get_double("band", 1e-3, 1e-6, 1.0);
    bool reused = false;
    double prepare_seconds = 0;
    const Sample sample = bench_sample(args, config, reused, prepare_seconds);
    ProgressBar bar;
    ProgressSink sink(&bar);
    const ExperimentResult x = bench_experiment(sample, config, sink, options);
    bar.finish();
    const LoadingResult& r = x.run;
    const double n = static_cast<double>(sample.size());
    auto held_share = [](int64_t held, int64_t steps) { return steps > 0 ? static_cast<double>(held) / steps : 0.0; };
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.state_hash));
    if (args.has("json")) {
        nlohmann::json bands = nlohmann::json::array();
        for (const ExperimentBand& b : x.bands)
            bands.push_back({{"strain_begin", b.strain_begin}, {"strain_end", b.strain_end}, {"steps", b.steps},
                             {"held_steps", b.held_steps}, {"breaks", b.breaks}, {"contact_pairs", b.contact_pairs},
                             {"neighbor_builds", b.neighbor_builds}, {"seconds", b.seconds},
                             {"cpu_seconds", b.cpu_seconds}, {"stages", stages_json(b.stages)}});
        nlohmann::json out = {
            {"particles", sample.size()}, {"beams", sample.bonds.size()}, {"threads", r.threads},
            {"prepare_seconds", prepare_seconds}, {"sample_reused", reused},
            {"time_scale_seconds", x.time_scale_seconds}, {"dt", r.time_scale.dt}, {"strain_per_step", r.time_scale.strain_per_step},
            {"hold_steps", r.time_scale.hold_steps}, {"steps", r.steps}, {"held_steps", r.held_steps}, {"breaks", r.breaks},
            {"stop_reason", r.stop_reason}, {"peak_stress", r.peak_stress}, {"peak_strain", r.peak_strain},
            {"seconds", r.wall_seconds}, {"cpu_seconds", x.cpu_seconds}, {"neighbor_builds", x.neighbor_builds},
            {"state_hash", hash}, {"stages", stages_json(r.stages)}, {"bands", bands}};
        std::cout << out.dump() << "\n";
        return kOk;
    }
    std::printf("particles %zu, beams %zu, threads %d\n", sample.size(), sample.bonds.size(), r.threads);
    std::printf("sample %s in %.2f s; time scale in %.2f s (dt %.4g, strain per step %.4g, hold %lld steps)\n",
                config.sample.file.empty() ? (reused ? "reused" : "prepared") : "loaded", prepare_seconds,
                x.time_scale_seconds, r.time_scale.dt, r.time_scale.strain_per_step, static_cast<long long>(r.time_scale.hold_steps));
    std::printf("loading: %lld steps (%.1f %% held), %lld breaks, stop %s at strain %.5f; peak %.5g at %.5f\n",
                static_cast<long long>(r.steps), 100 * held_share(r.held_steps, r.steps),
                static_cast<long long>(r.breaks), r.stop_reason.c_str(), x.bands.empty() ? 0.0 : x.bands.back().strain_end, r.peak_stress,
                r.peak_strain);
    std::printf("time: %.2f s wall, %.2f s CPU: %.0f steps/s (%.3g particle-steps/s), %.0f steps per CPU-second; "
                "%lld neighbour rebuilds; state hash %s\n",
                r.wall_seconds, x.cpu_seconds, r.steps / r.wall_seconds, n * r.steps / r.wall_seconds,
                x.cpu_seconds > 0 ? r.steps / x.cpu_seconds : 0.0, static_cast<long long>(x.neighbor_builds), hash);
    std::printf("%9s %9s %8s %6s %7s %8s %5s %9s %9s %6s %6s %6s %6s %6s\n", "strain", "to", "steps", "held",
                "breaks", "pairs", "nbr", "steps/s", "steps/cpu", "beams", "cont", "integ", "neigh", "other");
    for (const ExperimentBand& b : x.bands) {
        const double t = b.stages.total();
        auto pct = [t](double s) { return t > 0 ? 100 * s / t : 0.0; };
        const StageTimes& st = b.stages;
        std::printf("%9.5f %9.5f %8lld %5.1f%% %7lld %8lld %5lld %9.0f %9.0f %5.1f%% %5.1f%% %5.1f%% %5.1f%% %5.1f%%\n",
                    b.strain_begin, b.strain_end, static_cast<long long>(b.steps), 100 * held_share(b.held_steps, b.steps),
                    static_cast<long long>(b.breaks), static_cast<long long>(b.contact_pairs),
                    static_cast<long long>(b.neighbor_builds), b.seconds > 0 ? b.steps / b.seconds : 0.0,
                    b.cpu_seconds > 0 ? b.steps / b.cpu_seconds : 0.0, pct(st.beams), pct(st.contacts),
                    pct(st.integrate), pct(st.neighbors),
                    pct(st.driving + st.boundary + st.events + st.sink + st.monitor + st.checkpoints));
    }
    std::printf("stages, whole loading (wall):\n");
    print_stage_rows(r.stages);
    return kOk;
}

int bench_command(const Args& args) {
    if (args.has("experiment")) return experiment_command(args);
    for (const char* only : {"config", "max-strain", "band"})
        if (args.has(only)) throw UsageError(std::string("--") + only + " goes with --experiment");
    RunConfig config;
    config.sample.particles = static_cast<int>(args.get_int("particles", 20000, 20, 2000000));
    config.threads = static_cast<int>(args.get_int("threads", 1, 1, 256));
    config.seed = static_cast<uint64_t>(args.get_int("seed", 1, 0, int64_t{1} << 53));
    config.sample.file = args.get_or("file", "");
    config.sample.beams_file = args.get_or("beams-file", "");
    const int64_t steps = args.get_int("steps", 1000, 1, 100000000);

    bool reused = false;
    double prepare_seconds = 0;
    Sample sample = bench_sample(args, config, reused, prepare_seconds);
    BenchResult r = bench_loading(sample, config, steps);

    const auto& st = r.stages;
    // On a shared machine the wall time includes time the scheduler gave to others: the CPU
    // figures are the ones to compare between runs.
    const double per_cpu_second =
        r.cpu_seconds > 0 ? static_cast<double>(r.particles) * static_cast<double>(r.steps) / r.cpu_seconds : 0.0;
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.state_hash));
    if (args.has("json")) {
        nlohmann::json out = {
            {"particles", r.particles}, {"beams", r.beams}, {"threads", r.threads}, {"steps", r.steps},
            {"seconds", r.seconds}, {"particle_steps_per_second", r.particle_steps_per_second},
            {"prepare_seconds", prepare_seconds}, {"sample_reused", reused},
            {"cpu_seconds", r.cpu_seconds}, {"particle_steps_per_cpu_second", per_cpu_second},
            {"thread_cpu_seconds", r.thread_cpu_seconds}, {"state_hash", hash},
            {"beam_kernel", r.beam_kernel},
            {"stages", stages_json(st)}};
        std::cout << out.dump() << "\n";
        return kOk;
    }
    std::printf("particles %lld, beams %lld, threads %d, steps %lld\n", static_cast<long long>(r.particles),
                static_cast<long long>(r.beams), r.threads, static_cast<long long>(r.steps));
    std::printf("sample %s in %.2f s\n", config.sample.file.empty() ? (reused ? "reused" : "prepared") : "loaded",
                prepare_seconds);
    std::printf("loading: %.3f s, %.3g particle-steps/s (beam kernel %s)\n", r.seconds, r.particle_steps_per_second,
                r.beam_kernel.c_str());
    std::printf("CPU: %.3f s (%.2f cores busy), %.3g particle-steps per CPU-second; state hash %s\n", r.cpu_seconds,
                r.seconds > 0 ? r.cpu_seconds / r.seconds : 0.0, per_cpu_second, hash);
    print_stage_rows(st);
    return kOk;
}

ROCKDEM_COMMAND(Command{
    "bench",
    "time the loading phase: particle-steps per second and time per stage",
    "usage: rockdem bench [--particles N] [--threads T] [--steps S] [--json]\n"
    "                     [--db PATH] [--file PARTICLES --beams-file BEAMS] [--seed K]\n"
    "       rockdem bench --experiment [--config RUN.json] [--max-strain X] [--band X] [same options]\n\n"
    "Prepares a sample of N particles (default 20000; with --db the store's sample of the same\n"
    "seed and size is reused, or the prepared one saved), or loads one from files (e.g. the peer\n"
    "samples: tests/data/ holds N = 2000), then times S loading steps (default 1000) with breaking on.\n"
    "--experiment runs the whole loading as `rockdem run` does (the preset kun2014, or --config):\n"
    "the time scale, adiabatic holds, the stop rule, or --max-strain for a quick form; it prints\n"
    "steps/s, the held share and the stages per strain band of --band (default 0.001).",
    {{"particles", true, "target particle count (default 20000)"},
     {"threads", true, "engine threads (default 1)"},
     {"steps", true, "loading steps to time (default 1000)"},
     {"json", false, "print one JSON object"},
     {"db", true, "reuse/save the prepared sample in this store"},
     {"file", true, "particles file `id x y z r`"},
     {"beams-file", true, "beams file `i j`"},
     {"seed", true, "sample seed (default 1)"},
     {"experiment", false, "time the whole run to the stop rule (or --max-strain) in strain bands"},
     {"config", true, "with --experiment: the run configuration (default: preset kun2014)"},
     {"max-strain", true, "with --experiment: stop at this platen strain (quick form)"},
     {"band", true, "with --experiment: width of a strain band (default 0.001)"}},
    0,
    bench_command});

}  // namespace
}  // namespace rockdem::cli
