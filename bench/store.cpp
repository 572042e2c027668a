// bench_store: what the event store costs.
//  1. Sustained insert rate of break events through StoreWriter (queue + writer thread +
//     batched transactions), from the first on_breaks to close() returning (all durable).
//  2. The slowdown of a stepping loop that streams into StoreWriter instead of a NullSink.
//     The stepping loop is synthetic, independent of the engine: a fixed
//     amount of arithmetic per step over a particle-sized array, emitting breaks on a bursty
//     schedule, a curve point every 20 steps and progress every step, as the engine would.
// usage: bench_store [--events N] [--steps S] [--work W] [--dir DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <sqlite3.h>
#include <time.h>

#include "bench_clock.hpp"
#include "store/store.hpp"
#include "store/store_writer.hpp"

using namespace rockdem;
using namespace rockdem::store;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
    int64_t events = 1'000'000;
    int64_t steps = 4000;
    int work = 4000;    ///< particles of the synthetic step (its cost scales with it)
    std::filesystem::path dir = std::filesystem::temp_directory_path();
};

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k + 1 < argc; k += 2) {
        std::string a = argv[k];
        if (a == "--events") o.events = std::atoll(argv[k + 1]);
        else if (a == "--steps") o.steps = std::atoll(argv[k + 1]);
        else if (a == "--work") o.work = std::atoi(argv[k + 1]);
        else if (a == "--dir") o.dir = argv[k + 1];
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            std::exit(2);
        }
    }
    return o;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// CPU seconds of the calling thread: the stepping thread's own cost.
double thread_cpu() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

BreakEvent event(int64_t k, int64_t step) {
    BreakEvent e;
    e.step = step;
    e.beam_id = static_cast<int32_t>(k % 60000);
    e.i = static_cast<int32_t>(k % 20000);
    e.j = e.i + 1;
    e.midpoint = {std::fmod(k * 0.37, 400.0), std::fmod(k * 0.91, 400.0), std::fmod(k * 1.3, 1000.0)};
    e.energy_axial = 1e-7 * (1 + k % 17);
    e.energy_bend = 2e-8 * (1 + k % 5);
    e.energy_torsion = 1e-9;
    e.energy = e.energy_axial + e.energy_bend + e.energy_torsion;
    e.axial_strain = 3e-3;
    e.stretch_term = 1.01;
    e.bend_term = 0.4;
    e.strain = 1.8e-7 * static_cast<double>(step);
    return e;
}

/// A fresh store with one running run; returns its id.
int64_t fresh_run(const std::filesystem::path& path) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
    auto store = Store::open(path);
    Sample sample;
    sample.position = {{0, 0, 0}, {2, 0, 0}};
    sample.radius = {1, 1};
    sample.bonds = {{0, 1, 2, 0.5}};
    sample.figures.method = "geometric";
    auto sample_id = store.save_sample("bench", 1, "{}", sample);
    NewRun run;
    run.sample_id = sample_id;
    run.tc = 25;
    return store.begin_run(run);
}

void insert_rate(const Options& o) {
    auto path = o.dir / "bench_store_rate.sqlite";
    auto run_id = fresh_run(path);
    for (int per_call : {1, 16, 256}) {
        // Each measurement on a new run of the same store, so the table grows as in real use.
        int64_t rid = run_id;
        if (per_call != 1) {
            auto store = Store::open(path);
            NewRun run;
            run.sample_id = store.get_run(run_id)->sample_id;
            run.tc = 25;
            rid = store.begin_run(run);
        }
        std::vector<BreakEvent> batch;
        StoreWriter writer(path, rid);
        auto t0 = Clock::now();
        double c0 = bench::process_cpu_seconds();
        for (int64_t k = 0; k < o.events;) {
            batch.clear();
            for (int c = 0; c < per_call && k < o.events; ++c, ++k) batch.push_back(event(k, k / per_call));
            writer.on_breaks(batch);
        }
        writer.close();
        double s = seconds_since(t0), cpu = bench::process_cpu_seconds() - c0;
        double wcpu = writer.writer_cpu_seconds();
        std::printf("insert rate, %3d events per on_breaks call: %7.0f events/s wall; %7.0f per writer-thread "
                    "CPU-second; %7.0f per process CPU-second (%lld events, %.2f s wall, %.2f s writer CPU, %.2f s "
                    "process CPU, %lld transactions)\n",
                    per_call, static_cast<double>(o.events) / s, static_cast<double>(o.events) / wcpu,
                    static_cast<double>(o.events) / cpu, static_cast<long long>(o.events), s, wcpu, cpu,
                    static_cast<long long>(writer.batches_committed()));
    }
    std::printf("store file: %.1f MB for %lld events (%.0f bytes/event incl. WAL checkpointed)\n",
                static_cast<double>(std::filesystem::file_size(path)) / 1e6, static_cast<long long>(3 * o.events),
                static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(3 * o.events));
}

/// The synthetic step: a few flops per particle over contiguous arrays, like a force loop.
struct SyntheticStepper {
    std::vector<double> x, v;
    explicit SyntheticStepper(int n) : x(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(n)) {
        for (int k = 0; k < n; ++k) x[static_cast<std::size_t>(k)] = 1.0 + 1e-3 * k;
    }
    double step() {
        double sum = 0;
        for (int rep = 0; rep < 8; ++rep)
            for (std::size_t k = 0; k < x.size(); ++k) {
                double f = -x[k] + 1.0 / (1.0 + x[k] * x[k]);
                v[k] = 0.999 * v[k] + 1e-3 * f;
                x[k] += 1e-3 * v[k];
                sum += std::sqrt(x[k] * x[k] + 1e-12);
            }
        return sum;
    }
};

/// Breaks at step s: a deterministic bursty schedule with `mean` breaks per step on average
/// (quiet stretches, then avalanches whose size is heavy-tailed).
int breaks_at(int64_t s, double mean) {
    uint64_t h = static_cast<uint64_t>(s) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    double u = static_cast<double>(h % 1000000) / 1e6;  // uniform [0,1)
    if (u > 0.1) return 0;                               // 90 % of steps are quiet
    // Avalanche sizes: Pareto with exponent 2 and scale 5·mean, so mean·10 per burst on average.
    double size = 5.0 * mean * std::pow(1.0 - u / 0.1, -0.5);
    return static_cast<int>(std::min(size, 5000.0));
}

struct Timing {
    double wall = 0;          ///< the loop including close(): until every event is durable
    double close = 0;         ///< of which close(): last commit, checkpoint, fsync, join
    double writer_cpu = 0;    ///< CPU of the writer thread
    double stepping_cpu = 0;  ///< CPU of the stepping thread alone
};

Timing stepping_loop(EventSink& sink, const Options& o, double mean_breaks, int64_t* emitted) {
    SyntheticStepper stepper(o.work);
    std::vector<BreakEvent> batch;
    int64_t k = 0;
    volatile double keep = 0;
    auto t0 = Clock::now();
    double c0 = thread_cpu();
    for (int64_t s = 1; s <= o.steps; ++s) {
        keep = keep + stepper.step();
        batch.clear();
        for (int b = breaks_at(s, mean_breaks); b > 0; --b) batch.push_back(event(k++, s));
        sink.on_breaks(batch);
        if (s % 20 == 0) {
            CurvePoint p;
            p.step = s;
            p.strain = 1.8e-7 * static_cast<double>(s);
            p.stress = p.strain;
            p.broken = k;
            sink.on_curve(p);
        }
        sink.on_progress({Phase::loading, s, 1.8e-7 * static_cast<double>(s), static_cast<double>(s) / o.steps});
    }
    double loop = seconds_since(t0), writer_cpu = 0;
    if (auto* w = dynamic_cast<StoreWriter*>(&sink)) {
        w->close();  // the run is not done until every event is durable
        writer_cpu = w->writer_cpu_seconds();
    }
    *emitted = k;
    double wall = seconds_since(t0);
    return {wall, wall - loop, writer_cpu, thread_cpu() - c0};
}

void slowdown(const Options& o) {
    auto path = o.dir / "bench_store_slowdown.sqlite";
    for (double mean : {0.25, 4.0, 40.0}) {
        std::vector<double> null_wall, store_wall, null_cpu, store_cpu, store_close, writer_cpu;
        int64_t emitted = 0;
        for (int rep = 0; rep < 5; ++rep) {  // alternate, so drifts of a shared machine hit both
            NullSink null;
            auto a = stepping_loop(null, o, mean, &emitted);
            auto run_id = fresh_run(path);
            StoreWriter writer(path, run_id);
            auto b = stepping_loop(writer, o, mean, &emitted);
            null_wall.push_back(a.wall);
            null_cpu.push_back(a.stepping_cpu);
            store_wall.push_back(b.wall);
            store_cpu.push_back(b.stepping_cpu);
            store_close.push_back(b.close);
            writer_cpu.push_back(b.writer_cpu);
        }
        // The fastest of 5: the least disturbed by other jobs on the machine.
        auto best = [](std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
        double nw = best(null_wall), sw = best(store_wall), nc = best(null_cpu), sc = best(store_cpu);
        double cl = best(store_close), wc = best(writer_cpu);
        std::printf("slowdown at %5.2f breaks/step (%lld breaks, %lld steps of %.0f us): wall NullSink %.3f s, "
                    "StoreWriter %.3f s (%+.1f %%, of which close() %.3f s); stepping-thread CPU %.3f s vs %.3f s "
                    "(%+.1f %%); writer-thread CPU %.3f s\n",
                    mean, static_cast<long long>(emitted), static_cast<long long>(o.steps), 1e6 * nw / o.steps, nw,
                    sw, 100.0 * (sw - nw) / nw, cl, nc, sc, 100.0 * (sc - nc) / nc, wc);
    }
}

}  // namespace

int main(int argc, char** argv) {
    auto o = parse(argc, argv);
    std::printf("bench_store: SQLite %s, files in %s\n", sqlite3_libversion(), o.dir.c_str());
    insert_rate(o);
    slowdown(o);
    for (const char* name : {"bench_store_rate.sqlite", "bench_store_slowdown.sqlite"})
        for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove((o.dir / name).string() + suffix);
}
