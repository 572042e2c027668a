// run_loading and bench_loading: the loop around LoadingSimulation — cancellation between
// steps, the stress monitor's stop rule (§6.4), the result summary.
#include <algorithm>
#include <chrono>
#include <ctime>

#include "loading/loading_simulation.hpp"
#include "loading/stress_monitor.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

namespace {
constexpr int kStressWindow = static_cast<int>(kPeakWindowSteps);  ///< peak window and "consecutive steps" of §6.3/§6.4
constexpr double kExpectedEndStrain = 0.02;  ///< first guess of the end strain, for Progress::fraction only
}

LoadingResult run_loading(const Sample& sample, const RunConfig& config, EventSink& sink, const CancelFlag* cancel) {
    return run_loading(sample, config, resolve_time_scale(sample, config, cancel), sink, cancel);
}

LoadingResult run_loading(const Sample& sample, const RunConfig& config, const TimeScale& time_scale, EventSink& sink,
                          const CancelFlag* cancel) {
    const auto t0 = std::chrono::steady_clock::now();
    const LoadingSetup setup = resolve_setup(sample, config, time_scale);
    LoadingSimulation sim(sample, config, setup);
    StressMonitor monitor(kStressWindow, setup.curve_interval, config.loading.stop_stress_fraction,
                          config.loading.max_strain, setup.ramp_steps);
    std::string reason;
    while (reason.empty()) {
        if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
        sim.step(sink);
        reason = monitor.push(sim.steps(), sim.strain(), sim.stress());
        // Progress needs the end strain before it is known. Under the calibrated defaults the
        // stop rule ends runs near 2 ε_c ≈ 0.02 (README "Calibration"); the running peak
        // follows the current strain until the peak is passed, so it may only raise the guess.
        // (3 × the running peak made the bar jump to 50 % during the ramp and then stall.)
        sim.set_expected_end_strain(
            std::min(config.loading.max_strain, std::max(kExpectedEndStrain, 2 * monitor.peak_strain())));
    }
    Progress done;
    done.phase = Phase::loading;
    done.step = sim.steps();
    done.strain = sim.strain();
    done.fraction = 1;
    sink.on_progress(done);

    LoadingResult r;
    r.steps = sim.steps();
    r.dt = setup.dt;
    r.ramp_steps = setup.ramp_steps;
    r.strain_per_step = setup.strain_per_step;
    r.wave_speed = setup.wave_speed;
    r.wave_speed_affine = setup.wave_speed_affine;
    r.crossing_steps = setup.crossing_steps;
    r.tc_steps = setup.tc_steps;
    r.q_h = setup.q_h;
    r.wave = setup.wave;
    r.peak_stress = monitor.peak_stress();
    r.peak_strain = monitor.peak_strain();
    r.peak_step = monitor.peak_step();
    r.first_break_strain = sim.first_break_strain();
    r.first_break_step = sim.first_break_step();
    r.breaks = sim.broken();
    r.beams = static_cast<int64_t>(sample.bonds.size());
    r.stop_reason = reason;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.stages = sim.stage_times();
    r.threads = setup.lanes;
    return r;
}

BenchResult bench_loading(const Sample& sample, const RunConfig& config, int64_t steps, BenchOptions options) {
    if (steps < 1) throw std::invalid_argument("bench steps = " + std::to_string(steps) + " must be >= 1");
    // The timed steps do not depend on c_L; measuring it would cost more than the bench at N = 20000.
    RunConfig affine = config;
    affine.loading.wave_speed = WaveSpeedSource::affine;
    LoadingSetup setup = resolve_setup(sample, affine);
    if (options.reference_beam_kernel) setup.beam_kernel = BeamKernelPath::reference;
    LoadingSimulation sim(sample, config, setup);
    NullSink sink;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    for (int64_t k = 0; k < steps; ++k) sim.step(sink);
    BenchResult b;
    b.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    b.particles = static_cast<int64_t>(sample.size());
    b.beams = static_cast<int64_t>(sample.bonds.size());
    b.steps = steps;
    b.threads = setup.lanes;
    b.particle_steps_per_second = static_cast<double>(b.particles) * static_cast<double>(steps) / b.seconds;
    b.stages = sim.stage_times();
    b.state_hash = sim.state_hash();
    b.thread_cpu_seconds = sim.thread_cpu_seconds();
    b.beam_kernel = options.reference_beam_kernel ? std::string("reference")
                                                  : "batched " + std::string(beam_batch_arch()) + " x" +
                                                        std::to_string(beam_batch_width());
    return b;
}

}  // namespace rockdem
