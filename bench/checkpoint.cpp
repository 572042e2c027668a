// Checkpoint cost (docs/model.md §6.6): size and write time of a loading checkpoint, the time to
// read, verify and load it, and the loading slowdown at the default interval.
//
//   bench_checkpoint [--particles 20000] [--threads 2] [--steps 300] [--writes 5] [--dir D]
//                    [--interval 300] [--peer-dir DIR]
//
// The sample is the peer sample of N (bench/peer_samples.hpp: tests/data holds N = 2000;
// --peer-dir DIR or $ROCKDEM_PEER_SAMPLES names the directory with sample_20000.txt). The
// checkpoints go to --dir (default a fresh directory under /tmp, removed afterwards): put it on
// the disk the store would use. The slowdown is measured in place too: `--steps` steps with a
// checkpoint every steps/writes steps against the same steps without, alternated twice.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench_clock.hpp"
#include "loading/checkpointing.hpp"
#include "peer_samples.hpp"
#include "rockdem/checkpoint.hpp"
#include "rockdem/prepare.hpp"

using namespace rockdem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

struct Segment {
    double wall = 0, cpu = 0;
    int checkpoints = 0;
};

/// `steps` steps of `sim`, a checkpoint every `every` steps (0 = none).
Segment run_segment(LoadingSimulation& sim, StressMonitor& monitor, const CheckpointPolicy& policy, int64_t steps,
                    int64_t every) {
    NullSink sink;
    Segment s;
    const auto t0 = Clock::now();
    const double c0 = bench::process_cpu_seconds();
    for (int64_t k = 1; k <= steps; ++k) {
        sim.step(sink);
        monitor.push(sim.steps(), sim.strain(), sim.stress());
        if (every > 0 && k % every == 0) {
            write_checkpoint(policy, sim, monitor);
            ++s.checkpoints;
        }
    }
    s.wall = seconds(t0);
    s.cpu = bench::process_cpu_seconds() - c0;
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    std::string particles = "20000", peer_dir, dir_arg;
    int threads = 2, writes = 5;
    int64_t steps = 300;
    double interval = 300;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++k];
        };
        if (a == "--particles") particles = next();
        else if (a == "--threads") threads = std::stoi(next());
        else if (a == "--steps") steps = std::stoll(next());
        else if (a == "--writes") writes = std::stoi(next());
        else if (a == "--dir") dir_arg = next();
        else if (a == "--interval") interval = std::stod(next());
        else if (a == "--peer-dir") peer_dir = next();
        else {
            std::fprintf(stderr, "unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    if (writes < 1 || steps < writes) {
        std::fprintf(stderr, "need --writes >= 1 and --steps >= --writes\n");
        return 2;
    }
    const auto [pfile, bfile] = bench::peer_sample_files(particles, peer_dir);
    RunConfig config;
    config.threads = threads;
    config.loading.wave_speed = WaveSpeedSource::affine;  // the measured c_L does not change the cost
    const Sample sample = load_sample(pfile, bfile, config.beams);

    std::filesystem::path dir;
    bool own_dir = dir_arg.empty();
    if (own_dir) {
        char templ[] = "/tmp/rockdem-bench-ckpt-XXXXXX";
        dir = mkdtemp(templ);
    } else {
        dir = dir_arg;
        std::filesystem::create_directories(dir);
    }
    const LoadingSetup setup = resolve_setup(sample, config);
    LoadingSimulation sim(sample, config, setup);
    StressMonitor monitor = make_monitor(config, setup);
    CheckpointPolicy policy;
    policy.identity = {sample_fingerprint(sample), 1, product_fingerprint()};
    policy.path_for = [dir](int64_t step) { return dir / ("bench-step-" + std::to_string(step) + ".ckpt"); };

    // A loaded state: past the ramp's first steps, neighbour list with springs.
    run_segment(sim, monitor, policy, 50, 0);

    std::vector<double> write_wall, write_cpu, load_wall;
    uint64_t bytes = 0;
    std::string last;
    for (int w = 0; w < writes; ++w) {
        const double c0 = bench::process_cpu_seconds();
        const CheckpointInfo info = write_checkpoint(policy, sim, monitor);
        write_cpu.push_back(bench::process_cpu_seconds() - c0);
        write_wall.push_back(info.write_seconds);
        bytes = info.bytes;
        last = info.path;
        const auto t0 = Clock::now();
        ResumePoint p = load_checkpoint(sample, config, info.path, policy.identity);
        load_wall.push_back(seconds(t0));
    }

    // In place: alternate plain and checkpointed segments (the machine is shared and noisy).
    const int64_t every = steps / writes;
    Segment plain, with;
    for (int rep = 0; rep < 2; ++rep) {
        Segment a = run_segment(sim, monitor, policy, steps, 0);
        Segment b = run_segment(sim, monitor, policy, steps, every);
        plain.wall += a.wall, plain.cpu += a.cpu;
        with.wall += b.wall, with.cpu += b.cpu, with.checkpoints += b.checkpoints;
    }
    const double step_wall = plain.wall / (2.0 * static_cast<double>(steps));
    const double per_ckpt_wall = (with.wall - plain.wall) / with.checkpoints;
    const double per_ckpt_cpu = (with.cpu - plain.cpu) / with.checkpoints;
    const double write = median(write_wall);

    std::printf("sample: %zu particles, %zu beams, %d threads; checkpoints in %s\n", sample.size(), sample.bonds.size(),
                setup.lanes, dir.c_str());
    std::printf("checkpoint size: %llu bytes (%.1f MB, %.0f bytes per particle)\n",
                static_cast<unsigned long long>(bytes), static_cast<double>(bytes) / 1e6,
                static_cast<double>(bytes) / static_cast<double>(sample.size()));
    std::printf("write (serialise + checksum + write + fsync + rename + fsync dir): median %.1f ms wall, %.1f ms CPU "
                "(of %d)\n",
                1e3 * write, 1e3 * median(write_cpu), writes);
    std::printf("read + verify + load: median %.1f ms wall\n", 1e3 * median(load_wall));
    std::printf("loading step: %.2f ms wall (plain, %lld steps x 2)\n", 1e3 * step_wall, static_cast<long long>(steps));
    std::printf("in place, a checkpoint every %lld steps: +%.1f ms wall, +%.1f ms CPU per checkpoint (%d checkpoints)\n",
                static_cast<long long>(every), 1e3 * per_ckpt_wall, 1e3 * per_ckpt_cpu, with.checkpoints);
    std::printf("slowdown at one checkpoint per %.0f s: %.3f %% (from the write time), %.3f %% (in place)\n", interval,
                100 * write / interval, 100 * std::max(0.0, per_ckpt_wall) / interval);
    std::printf("load average %.2f\n", bench::load_average());
    if (own_dir) std::filesystem::remove_all(dir);
    return 0;
}
