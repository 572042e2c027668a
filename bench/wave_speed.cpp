// The P-wave speed of a bonded sample by the pulse method (docs/model.md §6.5) and the time scales
// of both time modes built on it.
//
//   bench_wave_speed [--particles N] [--seed S] [--threads T] [--pulse T0] [--amplitude A]
//       prepares an N-particle sample (default 2000) with the default parameters, or
//   --file F --beams-file B      loads one (sample.file, §13),
//   and prints the §5.4 Δt, measured and affine c_L, t_arrival, the crossing time of D0/2 in
//   steps, Q_H in literal and physical mode, and the measurement's steps and wall time.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "bench_clock.hpp"
#include "bench_config.hpp"
#include "loading/loading_simulation.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

struct Options {
    RunConfig config;
    std::string file, beams_file;
    WavePulse pulse;
};

Options parse(int argc, char** argv) {
    Options o;
    bench::BenchConfig config({{"--particles", "sample.particles"}, {"--seed", "seed"}, {"--threads", "threads"}});
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++k];
        };
        if (config.take(a, next)) continue;
        if (a == "--file") o.file = next();
        else if (a == "--beams-file") o.beams_file = next();
        else if (a == "--pulse") o.pulse.duration = std::stod(next());
        else if (a == "--amplitude") o.pulse.amplitude = std::stod(next());
        else throw std::invalid_argument("unknown option " + a + "; the configuration's:\n" + config.usage());
    }
    o.config = config.config();
    if (o.file.empty() != o.beams_file.empty()) throw std::invalid_argument("--file and --beams-file go together");
    return o;
}

}  // namespace

int main(int argc, char** argv) try {
    const Options o = parse(argc, argv);
    const RunConfig& config = o.config;
    const Sample sample = o.file.empty() ? prepare_sample(config.sample, config.beams, config.seed)
                                         : load_sample(o.file, o.beams_file, config.beams);
    const double dt = stable_time_step(sample, config.beams, config.contacts, config.loading.dt_factor);
    const double affine = estimated_wave_speed(sample, config.beams, config.sample.density);
    const double cpu0 = bench::process_cpu_seconds();
    const WaveSpeed w = measure_wave_speed(sample, config, o.pulse);
    const double cpu = bench::process_cpu_seconds() - cpu0;

    RunConfig physical = config;
    physical.loading.time_mode = TimeMode::physical;
    physical.loading.dt_auto = true;
    physical.analysis.tc_auto = true;
    physical.loading.wave_speed = WaveSpeedSource::affine;  // the measured c_L is applied below
    const LoadingSetup p = resolve_setup(sample, physical);
    const double half_d = 0.5 * (sample.diameter > 0 ? sample.diameter : 0);
    const double crossing_auto = half_d / w.c_l / dt;
    const double q_h_physical = physical.loading.strain_per_tc * w.height / (half_d);
    const double q_h_literal = config.loading.strain_rate_per_step / config.loading.dt * w.height / w.c_l;

    std::printf("sample: %zu particles, %zu beams, D0 %.2f, H_s %.2f, path between clamp interfaces %.2f R_min\n",
                sample.size(), sample.bonds.size(), 2 * half_d, w.height, w.path);
    std::printf("dt (5.4 bound, auto): %.4f tau0\n", dt);
    std::printf("c_L measured %.4f, affine bound %.4f (measured/affine %.3f) R_min/tau0\n", w.c_l, affine,
                w.c_l / affine);
    std::printf("pulse %.1f tau0, amplitude %.1e; 10 %% rise at the top %.2f, at the bottom %.2f tau0\n",
                w.pulse_duration, o.pulse.amplitude, w.top_time, w.bottom_time);
    std::printf("t_arrival %.2f tau0 = %.1f steps; peaks top %.3e bottom %.3e (ratio %.2f)\n", w.arrival_time,
                w.arrival_steps, w.top_peak, w.bottom_peak, w.bottom_peak / w.top_peak);
    std::printf("crossing of D0/2: %.1f tau0 = %.1f steps at auto dt, %.1f steps at dt 0.1\n", half_d / w.c_l,
                crossing_auto, half_d / w.c_l / 0.1);
    std::printf("Q_H: physical %.3e (strain per t_c %.1e), literal %.3e (eps_dot dt %.1e at dt 0.1)\n", q_h_physical,
                physical.loading.strain_per_tc, q_h_literal, config.loading.strain_rate_per_step);
    std::printf("physical mode with the affine c_L instead: t_c %.1f steps, eps_dot dt %.3e\n", p.time_scale.tc_steps,
                p.time_scale.strain_per_step);
    std::printf("measurement: %lld steps, %.2f s wall, %.2f s CPU, %d thread(s), load %.2f\n",
                static_cast<long long>(w.steps_run), w.wall_seconds, cpu, config.threads, bench::load_average());
    std::printf("RESULT c_l=%.5f affine=%.5f dt=%.5f arrival=%.3f arrival_steps=%.1f crossing_steps=%.1f q_h=%.3e "
                "wall=%.2f steps=%lld\n",
                w.c_l, affine, dt, w.arrival_time, w.arrival_steps, crossing_auto, q_h_physical, w.wall_seconds,
                static_cast<long long>(w.steps_run));
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_wave_speed: %s\n", e.what());
    return 2;
}
