// Loading-phase throughput and full runs to failure (docs/model.md §6, §9).
//
//   bench_loading --particles N --threads T --steps S [--file F --beams-file B]
//       times S loading steps (breaking on, from the intact sample) and prints particle-steps
//       per second and the time per stage.
//   bench_loading ... --run [--curve out.csv]
//       runs to failure and prints first-break strain, breaks, peak, bursts (t_c = 25 steps).
//   --reference-beams times the scalar reference beam kernel instead of the batched one.
//   Physics switches for sensitivity runs: --dt X | --dt-auto, --rate X, --ramp S, --max-strain X,
//   --tension-only, --beta X, --friction X.
// Without --file the peer sample closest to N is used (bench/peer_samples.hpp: tests/data holds
// N = 2000; --peer-dir DIR or $ROCKDEM_PEER_SAMPLES names a directory with the larger ones).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_config.hpp"
#include "peer_samples.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

/// Peer-sample files (`# N .. D d H h Rmin r` header, `id x y z r` rows; `i j` bonds), lengths
/// rescaled so that the smallest radius is 1 (docs/model.md §13 `sample.file`).
Sample read_peer_sample(const std::string& file, const std::string& beams_file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot open " + file);
    Sample s;
    std::string line;
    double diameter = 0, height = 0;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        if (line[0] == '#') {
            std::istringstream h(line.substr(1));
            std::string key;
            double value;
            while (h >> key)
                if ((key == "D" || key == "H") && h >> value) (key == "D" ? diameter : height) = value;
            continue;
        }
        std::istringstream row(line);
        long id;
        Vec3 x;
        double r;
        if (!(row >> id >> x.x >> x.y >> x.z >> r)) throw std::runtime_error("bad particle row in " + file + ": " + line);
        if (id != static_cast<long>(s.size())) throw std::runtime_error("ids must be 0..N-1 in order in " + file);
        s.position.push_back(x);
        s.radius.push_back(r);
    }
    const double r_min = *std::min_element(s.radius.begin(), s.radius.end());
    for (auto& x : s.position) x = x / r_min;
    for (auto& r : s.radius) r /= r_min;
    s.diameter = diameter / r_min;
    s.height = height / r_min;
    std::ifstream bin(beams_file);
    if (!bin) throw std::runtime_error("cannot open " + beams_file);
    int32_t i, j;
    while (bin >> i >> j) s.bonds.push_back({std::min(i, j), std::max(i, j)});
    s.figures.method = "file";
    return s;
}

struct BurstCount {
    int64_t bursts = 0, post_peak_bursts = 0, post_peak_breaks = 0;
};

/// Bursts of §7.2: consecutive breaks closer than t_c steps belong together (strict <).
BurstCount count_bursts(const std::vector<int64_t>& steps, double tc, int64_t peak_step) {
    BurstCount c;
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const bool starts = k == 0 || static_cast<double>(steps[k] - steps[k - 1]) >= tc;
        if (starts) {
            ++c.bursts;
            if (steps[k] > peak_step) ++c.post_peak_bursts;
        }
        if (steps[k] > peak_step) ++c.post_peak_breaks;
    }
    return c;
}

struct RunSink final : EventSink {
    std::vector<int64_t> break_steps;
    std::vector<CurvePoint> curve;
    int64_t stretch_compressive = 0, stretch_tensile = 0, bend = 0, clamped = 0;
    double energy = 0;
    void on_breaks(std::span<const BreakEvent> events) override {
        for (const auto& e : events) {
            break_steps.push_back(e.step);
            if (e.mode == BreakMode::bend) ++bend;
            else if (e.axial_strain < 0) ++stretch_compressive;
            else ++stretch_tensile;
            clamped += e.clamped;
            energy += e.energy;
        }
    }
    void on_curve(const CurvePoint& p) override { curve.push_back(p); }
    void on_progress(const Progress& p) override {
        std::fprintf(stderr, "\rstep %lld strain %.5f", static_cast<long long>(p.step), p.strain);
    }
};

void print_stages(const StageTimes& t, double total) {
    auto row = [&](const char* name, double s) { std::printf("  %-10s %8.3f s  %5.1f %%\n", name, s, 100 * s / total); };
    row("integrate", t.integrate);
    row("driving", t.driving);
    row("neighbors", t.neighbors);
    row("beams", t.beams);
    row("contacts", t.contacts);
    row("boundary", t.boundary);
    row("events", t.events);
    row("sink", t.sink);
    row("monitor", t.monitor);
    row("(serial)", t.serial);
}

}  // namespace

int main(int argc, char** argv) try {
    int particles = 2000;
    long steps = 2000;
    bool run = false;
    BenchOptions options;
    std::string file, beams_file, curve_file, peer_dir;
    // The run's fields through the configuration reader (bench_config.hpp); --particles picks
    // the reference sample.
    bench::BenchConfig bench_config({{"--threads", "threads"},
                                     {"--dt", "loading.dt"},
                                     {"--rate", "loading.strain_rate_per_step"},
                                     {"--ramp", "loading.ramp_steps"},
                                     {"--max-strain", "loading.max_strain"},
                                     {"--tension-only", "beams.tension_only", "true"},
                                     {"--beta", "beams.damping"},
                                     {"--friction", "contacts.friction"},
                                     {"--dt-auto", "loading.dt", "auto"}});
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++k];
        };
        if (bench_config.take(a, next)) continue;
        if (a == "--particles") particles = std::stoi(next());
        else if (a == "--steps") steps = std::stol(next());
        else if (a == "--file") file = next();
        else if (a == "--beams-file") beams_file = next();
        else if (a == "--peer-dir") peer_dir = next();
        else if (a == "--run") run = true;
        else if (a == "--reference-beams") options.reference_beam_kernel = true;
        else if (a == "--curve") curve_file = next();
        else {
            std::fprintf(stderr, "unknown argument %s; the run's options:\n%s", a.c_str(), bench_config.usage().c_str());
            return 2;
        }
    }
    const RunConfig config = bench_config.config();
    if (file.empty()) {
        const int n = particles >= 12000 ? 20000 : particles >= 3500 ? 5000 : 2000;
        std::tie(file, beams_file) = bench::peer_sample_files(std::to_string(n), peer_dir);
    }
    const Sample sample = read_peer_sample(file, beams_file);
    std::printf("sample %s: %zu particles, %zu beams, D %.2f, H %.2f\n", file.c_str(), sample.size(),
                sample.bonds.size(), sample.diameter, sample.height);
    std::printf("automatic dt (factor %.2f): %.4f tau0; affine c_L estimate %.3f\n", config.loading.dt_factor,
                stable_time_step(sample, config.beams, config.contacts, config.loading.dt_factor),
                estimated_wave_speed(sample, config.beams, config.sample.density));
    if (!run) {
        const BenchResult b = bench_loading(sample, config, steps, options);
        std::printf("beam kernel: %s\n", b.beam_kernel.c_str());
        const double cpu = b.cpu_seconds;
        std::printf("threads %d, %lld steps: %.3f s, %.3f M particle-steps/s, %.1f us/step\n", b.threads,
                    static_cast<long long>(b.steps), b.seconds, b.particle_steps_per_second / 1e6,
                    1e6 * b.seconds / static_cast<double>(b.steps));
        // On a shared machine the wall time includes time the scheduler gave to others.
        std::printf("process CPU time %.3f s (%.2f cores busy on average); per CPU-second %.3f M particle-steps/s\n",
                    cpu, cpu / b.seconds, static_cast<double>(b.particles) * b.steps / cpu / 1e6);
        print_stages(b.stages, b.seconds);
        std::printf("CPU s per step in the force region, by thread:");
        for (const double c : b.thread_cpu_seconds) std::printf(" %.3f ms", 1e3 * c / static_cast<double>(b.steps));
        std::printf("\nstate hash %016llx\n", static_cast<unsigned long long>(b.state_hash));
        return 0;
    }
    RunSink sink;
    const LoadingResult r = run_loading(sample, config, sink);
    std::fprintf(stderr, "\n");
    const BurstCount bursts = count_bursts(sink.break_steps, config.analysis.tc, r.peak_step);
    std::printf("run: threads %d, dt %.3f, ramp %lld steps, %lld steps, %.1f s wall (%.3f M particle-steps/s)\n",
                r.threads, r.time_scale.dt, static_cast<long long>(r.time_scale.ramp_steps), static_cast<long long>(r.steps),
                r.wall_seconds, static_cast<double>(sample.size()) * r.steps / r.wall_seconds / 1e6);
    std::printf("stop: %s\n", r.stop_reason.c_str());
    std::printf("peak stress %.6g at strain %.5f (step %lld)\n", r.peak_stress, r.peak_strain,
                static_cast<long long>(r.peak_step));
    std::printf("first break at strain %.5f (step %lld)\n", r.first_break_strain,
                static_cast<long long>(r.first_break_step));
    std::printf("breaks %lld of %lld beams; bursts (tc = %.0f) %lld\n", static_cast<long long>(r.breaks),
                static_cast<long long>(r.beams), config.analysis.tc, static_cast<long long>(bursts.bursts));
    std::printf("after the peak: %.1f %% of bursts, %.1f %% of broken beams\n",
                bursts.bursts ? 100.0 * bursts.post_peak_bursts / bursts.bursts : 0.0,
                r.breaks ? 100.0 * bursts.post_peak_breaks / r.breaks : 0.0);
    std::printf("break modes: stretch-compressive %lld, stretch-tensile %lld, bend %lld; next to a clamp %lld; "
                "released energy %.4g\n",
                static_cast<long long>(sink.stretch_compressive), static_cast<long long>(sink.stretch_tensile),
                static_cast<long long>(sink.bend), static_cast<long long>(sink.clamped), sink.energy);
    print_stages(r.stages, r.wall_seconds);
    if (!curve_file.empty()) {
        std::ofstream out(curve_file);
        out << "step,strain,stress,stress_top,stress_bottom,broken,kinetic_energy,beam_energy\n";
        for (const auto& p : sink.curve)
            out << p.step << ',' << p.strain << ',' << p.stress << ',' << p.stress_top << ',' << p.stress_bottom << ','
                << p.broken << ',' << p.kinetic_energy << ',' << p.beam_energy << '\n';
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_loading: %s\n", e.what());
    return 2;
}
