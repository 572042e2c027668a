// `rockdem bench`: engine throughput in the loading phase. Prepares (or, with --db, reuses) a
// sample, or loads one from files, then times S loading steps with breaking on.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_store.hpp"
#include "command.hpp"
#include "config/run_config.hpp"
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

int bench_command(const Args& args) {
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
            {"stages", {{"integrate", st.integrate}, {"neighbors", st.neighbors}, {"beams", st.beams},
                        {"contacts", st.contacts}, {"boundary", st.boundary}, {"events", st.events},
                        {"serial", st.serial}}}};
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
    const double total = st.integrate + st.neighbors + st.beams + st.contacts + st.boundary + st.events;
    auto row = [&](const char* name, double s) {
        std::printf("  %-10s %8.3f s  %5.1f %%\n", name, s, total > 0 ? 100 * s / total : 0.0);
    };
    row("integrate", st.integrate);
    row("neighbors", st.neighbors);
    row("beams", st.beams);
    row("contacts", st.contacts);
    row("boundary", st.boundary);
    row("events", st.events);
    row("(serial)", st.serial);
    return kOk;
}

ROCKDEM_COMMAND(Command{
    "bench",
    "time the loading phase: particle-steps per second and time per stage",
    "usage: rockdem bench [--particles N] [--threads T] [--steps S] [--json]\n"
    "                     [--db PATH] [--file PARTICLES --beams-file BEAMS] [--seed K]\n\n"
    "Prepares a sample of N particles (default 20000; with --db the store's sample of the same\n"
    "seed and size is reused, or the prepared one saved), or loads one from files (e.g. the peer\n"
    "samples: tests/data/ holds N = 2000), then times S loading steps (default 1000) with breaking on.",
    {{"particles", true, "target particle count (default 20000)"},
     {"threads", true, "engine threads (default 1)"},
     {"steps", true, "loading steps to time (default 1000)"},
     {"json", false, "print one JSON object"},
     {"db", true, "reuse/save the prepared sample in this store"},
     {"file", true, "particles file `id x y z r`"},
     {"beams-file", true, "beams file `i j`"},
     {"seed", true, "sample seed (default 1)"}},
    0,
    bench_command});

}  // namespace
}  // namespace rockdem::cli
