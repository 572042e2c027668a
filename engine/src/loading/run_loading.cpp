// run_loading and bench_loading: the loop around LoadingSimulation — cancellation and stop
// requests between steps, checkpoints, the stress monitor's stop rule (§6.4), the result summary.
#include <algorithm>
#include <chrono>
#include <ctime>

#include "checkpoint/checkpoint_file.hpp"
#include "loading/checkpointing.hpp"
#include "loading/experiment_bands.hpp"
#include "loading/loading_simulation.hpp"
#include "loading/stress_monitor.hpp"
#include "platform/stage_timer.hpp"
#include "rockdem/checkpoint.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

namespace {
using Clock = std::chrono::steady_clock;
constexpr int kStressWindow = static_cast<int>(kPeakWindowSteps);  ///< peak window and "consecutive steps" of §6.3/§6.4
constexpr double kExpectedEndStrain = 0.02;  ///< first guess of the end strain, for Progress::fraction only

}  // namespace

CheckpointInfo write_checkpoint(const CheckpointPolicy& policy, const LoadingSimulation& sim,
                                const StressMonitor& monitor) {
    const auto t0 = Clock::now();
    checkpoint::ByteWriter out;
    out.value("time_scale", sim.setup().time_scale);
    sim.save(out);
    monitor.save(out);
    CheckpointHeader h;
    h.product = policy.identity.product;
    h.sample_hash = policy.identity.sample_hash;
    h.config_hash = policy.identity.config_hash;
    h.lanes = sim.setup().lanes;
    h.step = sim.steps();
    h.breaks = sim.broken();
    CheckpointInfo info;
    info.step = h.step;
    info.breaks = h.breaks;
    const std::filesystem::path file = policy.path_for(h.step);
    info.path = file.string();
    info.bytes = checkpoint::write_checkpoint_file(file, h, out.bytes());
    info.checksum = fnv1a64(out.bytes().data(), out.bytes().size());
    info.write_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return info;
}

StressMonitor make_monitor(const RunConfig& config, const LoadingSetup& setup) {
    return StressMonitor(kStressWindow, setup.curve_interval, config.loading.stop_stress_fraction,
                         config.loading.max_strain, setup.time_scale.ramp_steps);
}

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The loop from the simulation's current step to the stop rule. `bands`, when given, is told
/// of every step (the whole-experiment benchmark).
LoadingResult drive(const Sample& sample, const RunConfig& config, LoadingSimulation& sim, StressMonitor& monitor, EventSink& sink, const CancelFlag* cancel,
                    const CheckpointPolicy* policy, Clock::time_point t0, ExperimentBands* bands = nullptr) {
    const LoadingSetup& setup = sim.setup();
    const bool checkpoints = policy && policy->path_for;
    auto last_checkpoint = Clock::now();
    double monitor_seconds = 0, checkpoint_seconds = 0;
    if (bands) bands->start(sim, ExperimentBands::loop_times(sim, monitor_seconds, checkpoint_seconds));
    std::string reason;
    while (reason.empty()) {
        if (checkpoints && policy->stop && policy->stop->load(std::memory_order_relaxed)) {
            const CheckpointInfo info = write_checkpoint(*policy, sim, monitor);
            sink.on_checkpoint(info);
            throw Interrupted(info);
        }
        if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
        sim.step(sink);
        {
            StageTimer timer(monitor_seconds);
            reason = monitor.push(sim.steps(), sim.strain(), sim.stress());
            // Progress needs the end strain before it is known. Under the calibrated defaults the
            // stop rule ends runs near 2 ε_c ≈ 0.02 (docs/calibration.md); the running peak
            // follows the current strain until the peak is passed, so it may only raise the guess.
            // (3 × the running peak made the bar jump to 50 % during the ramp and then stall.)
            sim.set_expected_end_strain(
                std::min(config.loading.max_strain, std::max(kExpectedEndStrain, 2 * monitor.peak_strain())));
        }
        if (checkpoints && reason.empty()) {
            StageTimer timer(checkpoint_seconds);
            const bool by_steps = policy->every_steps > 0 && sim.steps() % policy->every_steps == 0;
            const bool by_time =
                policy->every_seconds > 0 &&
                std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >= policy->every_seconds;
            if (by_steps || by_time) {
                sink.on_checkpoint(write_checkpoint(*policy, sim, monitor));
                last_checkpoint = Clock::now();
            }
        }
        if (bands) bands->after_step(sim, monitor_seconds, checkpoint_seconds);
    }
    const StageTimes times = ExperimentBands::loop_times(sim, monitor_seconds, checkpoint_seconds);
    if (bands) bands->finish(sim, times);
    Progress done;
    done.phase = Phase::loading;
    done.step = sim.steps();
    done.strain = sim.strain();
    done.fraction = 1;
    sink.on_progress(done);

    LoadingResult r;
    r.steps = sim.steps();
    r.time_scale = setup.time_scale;
    r.held_steps = sim.held_steps();
    r.peak_stress = monitor.peak_stress();
    r.peak_strain = monitor.peak_strain();
    r.peak_step = monitor.peak_step();
    r.first_break_strain = sim.first_break_strain();
    r.first_break_step = sim.first_break_step();
    r.breaks = sim.broken();
    r.beams = static_cast<int64_t>(sample.bonds.size());
    r.stop_reason = reason;
    r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    r.stages = times;
    r.threads = setup.lanes;
    r.state_hash = sim.state_hash();
    return r;
}
}  // namespace

struct ResumePoint::State {
    CheckpointHeader header;
    Sample sample;
    RunConfig config;
    std::unique_ptr<LoadingSimulation> sim;
    std::unique_ptr<StressMonitor> monitor;
};

ResumePoint::ResumePoint(std::unique_ptr<State> state) : state_(std::move(state)) {}
ResumePoint::ResumePoint(ResumePoint&&) noexcept = default;
ResumePoint& ResumePoint::operator=(ResumePoint&&) noexcept = default;
ResumePoint::~ResumePoint() = default;
const CheckpointHeader& ResumePoint::header() const { return state_->header; }
const TimeScale& ResumePoint::time_scale() const { return state_->sim->setup().time_scale; }

ResumePoint load_checkpoint(const Sample& sample, const RunConfig& config, const std::filesystem::path& file,
                            const CheckpointIdentity& expected) {
    checkpoint::CheckpointContents contents = checkpoint::read_checkpoint_file(file);
    auto st = std::make_unique<ResumePoint::State>();
    st->header = contents.header;
    st->sample = sample;
    st->config = config;
    checkpoint::ByteReader in(contents.payload);
    const LoadingSetup setup = resolve_setup(sample, config, in.value<TimeScale>("time_scale"));
    checkpoint::check_identity(st->header, expected, setup.lanes, file);
    st->sim = std::make_unique<LoadingSimulation>(st->sample, st->config, setup);
    st->sim->restore(in);
    st->monitor = std::make_unique<StressMonitor>(make_monitor(st->config, setup));
    st->monitor->restore(in);
    if (!in.at_end()) throw CheckpointError("checkpoint '" + file.string() + "' has unread sections at its end");
    if (st->sim->steps() != st->header.step || st->sim->broken() != st->header.breaks)
        throw CheckpointError("checkpoint '" + file.string() + "': its header (step " + std::to_string(st->header.step) +
                              ", " + std::to_string(st->header.breaks) + " breaks) disagrees with its state (step " +
                              std::to_string(st->sim->steps()) + ", " + std::to_string(st->sim->broken()) + " breaks)");
    return ResumePoint(std::move(st));
}

LoadingResult run_loading(ResumePoint&& from, EventSink& sink, const CancelFlag* cancel, const CheckpointPolicy* policy) {
    const auto t0 = Clock::now();
    std::unique_ptr<ResumePoint::State> st = std::move(from.state_);
    if (!st) throw std::invalid_argument("run_loading: the resume point was already used");
    return drive(st->sample, st->config, *st->sim, *st->monitor, sink, cancel, policy, t0);
}

LoadingResult run_loading(const Sample& sample, const RunConfig& config, EventSink& sink, const CancelFlag* cancel) {
    return run_loading(sample, config, resolve_time_scale(sample, config, cancel), sink, cancel);
}

LoadingResult run_loading(const Sample& sample, const RunConfig& config, const TimeScale& time_scale, EventSink& sink,
                          const CancelFlag* cancel) {
    return run_loading(sample, config, time_scale, sink, cancel, nullptr);
}

LoadingResult run_loading(const Sample& sample, const RunConfig& config, const TimeScale& time_scale, EventSink& sink,
                          const CancelFlag* cancel, const CheckpointPolicy* policy) {
    const auto t0 = Clock::now();
    const LoadingSetup setup = resolve_setup(sample, config, time_scale);
    LoadingSimulation sim(sample, config, setup);
    StressMonitor monitor = make_monitor(config, setup);
    return drive(sample, config, sim, monitor, sink, cancel, policy, t0);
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
    b.beam_kernel = beam_kernel_name(setup.beam_kernel);
    return b;
}

ExperimentResult bench_experiment(const Sample& sample, const RunConfig& config, EventSink& sink,
                                  ExperimentOptions options) {
    ExperimentBands bands(options.band_strain);
    ExperimentResult out;
    const auto s0 = Clock::now();
    const TimeScale time_scale = resolve_time_scale(sample, config);
    out.time_scale_seconds = seconds_since(s0);
    const LoadingSetup setup = resolve_setup(sample, config, time_scale);
    LoadingSimulation sim(sample, config, setup);
    StressMonitor monitor = make_monitor(config, setup);
    const int64_t builds0 = sim.neighbor_builds();
    const std::clock_t c0 = std::clock();
    out.run = drive(sample, config, sim, monitor, sink, nullptr, nullptr, Clock::now(), &bands);
    out.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    out.neighbor_builds = sim.neighbor_builds() - builds0;
    out.bands = bands.bands();
    return out;
}

}  // namespace rockdem
