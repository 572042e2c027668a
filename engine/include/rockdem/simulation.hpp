#pragma once
// The loading phase (docs/model.md §3–§6): strain-controlled uniaxial compression of a bonded
// sample between two clamped particle layers until it fails. Everything that happens leaves
// through the EventSink (breaks sorted by beam id per step, curve points, progress); the
// result summarises the run. Deterministic for a given sample, configuration and thread count.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"
#include "rockdem/time_scale.hpp"

namespace rockdem {

/// Wall time per stage of the time step, seconds. `integrate` = both half-kicks, the drift
/// and the clamp kinematics; `boundary` = force reduction and platen-force accumulation;
/// `events` = break removal, event assembly and sink calls. `serial` = the part of the step run
/// outside parallel regions (clamp kinematics, neighbour check, boundary, events): Amdahl's
/// serial fraction is serial / (sum of the stages).
struct StageTimes {
    double integrate = 0;  ///< first half (stage 1) and second half-kick (stage 5)
    double driving = 0;    ///< clamp kinematics and the platen's hold bookkeeping (stage 2)
    double neighbors = 0, beams = 0, contacts = 0, boundary = 0;
    double events = 0;       ///< removal of broken beams, sorting, curve point and progress (stage 7)
    double sink = 0;         ///< inside the EventSink's calls (stage 7, apart from events)
    double monitor = 0;      ///< the stop rule's stress monitor (run_loading's loop)
    double checkpoints = 0;  ///< checkpoint writes (run_loading's loop)
    double serial = 0;       ///< time outside the parallel regions (part of the figures above)
    /// Sum of the stages (serial is part of them).
    double total() const {
        return integrate + driving + neighbors + beams + contacts + boundary + events + sink + monitor + checkpoints;
    }
};

/// The pulse of the wave-speed measurement (docs/model.md §6.5).
struct WavePulse {
    /// Duration of the top clamp's half-sine velocity pulse, τ0. On a sample shorter than
    /// this many affine crossing times the pulse is shortened to one affine crossing, so the
    /// pulse has left the top before its front reaches the bottom.
    double duration = 200;
    /// The top clamp's final displacement over H_s ("strain-equivalent"): linear, no breaking.
    double amplitude = 1e-5;
};

/// Measures c_L by the pulse method of §6.5: breaking off, the top clamp moves by a half-sine
/// velocity pulse, the bottom clamp records its force until its first peak has passed.
/// Runs at the §5.4 stable Δt with config.threads lanes. Throws std::invalid_argument for a
/// bad pulse or a sample whose bottom never feels the pulse, Cancelled when *cancel is set.
WaveSpeed measure_wave_speed(const Sample& sample, const RunConfig& config, const WavePulse& pulse = {},
                             const CancelFlag* cancel = nullptr);

struct LoadingResult {
    int64_t steps = 0;              ///< loading steps taken
    TimeScale time_scale;           ///< how the run kept time, as its loop used it (on a resume: the checkpoint's)
    int64_t held_steps = 0;         ///< steps during which the platen stood still (adiabatic driving)
    double peak_stress = 0;         ///< σ_c: maximum of the moving-averaged σ (§6.3), E_b units
    double peak_strain = 0;         ///< ε_c
    int64_t peak_step = 0;
    double first_break_strain = 0;  ///< sample strain at the first break (0 if none)
    int64_t first_break_step = -1;
    int64_t breaks = 0;             ///< beams broken during the run
    int64_t beams = 0;              ///< beams of the sample
    std::string stop_reason;        ///< "stress_dropped", "three_peak_strain" or "max_strain"
    double wall_seconds = 0;
    StageTimes stages;
    int threads = 1;
    /// LoadingSimulation::state_hash() of the final state: equal means bit-identical results
    /// (a resumed run against the uninterrupted one).
    uint64_t state_hash = 0;
};

/// A non-finite position or velocity, or a runaway particle (moving more than H_s/10 per step
/// or rotating more than 1 rad per step): the run is unstable (Δt too large or bad input).
struct NonFiniteError : std::runtime_error {
    NonFiniteError(int64_t step_, int64_t particle_, const std::string& what)
        : std::runtime_error(what), step(step_), particle(particle_) {}
    int64_t step;      ///< the loading step at which it was detected
    int64_t particle;  ///< the smallest particle id with a non-finite state
};

/// Resolves the time scale, measuring c_L (measure_wave_speed) unless loading.wave_speed is
/// affine; throws std::invalid_argument naming the offending field, Cancelled when *cancel is set.
TimeScale resolve_time_scale(const Sample& sample, const RunConfig& config, const CancelFlag* cancel = nullptr);

/// Runs strain-controlled compression of `sample` to failure. Throws Cancelled, NonFiniteError,
/// std::invalid_argument. Threads: OpenMP, config.threads lanes (0 = all cores), two fork-joins
/// per step. On an oversubscribed machine run with OMP_WAIT_POLICY=PASSIVE: with libgomp's
/// default spinning a preempted lane stalls every barrier for a time slice (measured 30 ms/step
/// instead of 1.4 ms at N = 2000 with 2 threads under load 10).
LoadingResult run_loading(const Sample& sample, const RunConfig& config, EventSink& sink,
                          const CancelFlag* cancel = nullptr);
/// The same with the time scale already resolved (by resolve_time_scale on this sample and
/// configuration), so a caller that records it first does not measure c_L twice.
LoadingResult run_loading(const Sample& sample, const RunConfig& config, const TimeScale& time_scale,
                          EventSink& sink, const CancelFlag* cancel = nullptr);

struct BenchResult {
    int64_t particles = 0, beams = 0, steps = 0;
    int threads = 1;
    double seconds = 0, particle_steps_per_second = 0;
    StageTimes stages;
    double cpu_seconds = 0;  ///< process CPU time of the timed steps (all threads; shows a busy machine)
    /// FNV-1a hash of the state after the timed steps (positions, velocities, orientations,
    /// intact beams): equal across builds means bit-identical results.
    uint64_t state_hash = 0;
    /// CPU seconds of each OpenMP thread inside the step's force + second-kick region.
    std::vector<double> thread_cpu_seconds;
    std::string beam_kernel;  ///< "batched <arch> x<width>" (the default), "single <arch> x<width>" or "reference"
};

struct BenchOptions {
    bool reference_beam_kernel = false;  ///< time the scalar reference beam kernel instead
};

/// Times `steps` loading steps (breaking on, from the intact sample).
BenchResult bench_loading(const Sample& sample, const RunConfig& config, int64_t steps, BenchOptions options = {});

/// One strain band of a whole-experiment benchmark: what the steps between two strains cost.
struct ExperimentBand {
    double strain_begin = 0, strain_end = 0;  ///< the platen's strain at the band's first and last step
    int64_t steps = 0;
    int64_t held_steps = 0;        ///< of them, steps in which the platen stood still (adiabatic driving)
    int64_t breaks = 0;            ///< beams broken in the band
    int64_t contact_pairs = 0;     ///< the Verlet list's candidate pairs at the band's end
    int64_t neighbor_builds = 0;   ///< Verlet list rebuilds in the band
    double seconds = 0;            ///< wall time
    double cpu_seconds = 0;        ///< process CPU time (all threads)
    StageTimes stages;             ///< the stages' wall time in the band
};

struct ExperimentOptions {
    double band_strain = 1e-3;  ///< width of a strain band (> 0)
};

struct ExperimentResult {
    LoadingResult run;                 ///< as run_loading reports it (stages include monitor and checkpoints)
    double time_scale_seconds = 0;     ///< resolving the time scale (the c_L measurement), wall
    double cpu_seconds = 0;            ///< process CPU time of the loading
    int64_t neighbor_builds = 0;       ///< Verlet list rebuilds in the whole loading
    std::vector<ExperimentBand> bands;
};

/// The whole experiment as `rockdem run` drives it (time scale, stop rule or loading.max_strain,
/// adiabatic holds), timed in strain bands of options.band_strain: steps per second, the held
/// share and the stages per band. Events go to `sink`.
ExperimentResult bench_experiment(const Sample& sample, const RunConfig& config, EventSink& sink,
                                  ExperimentOptions options = {});

/// The automatic Δt of §5.4 for this sample: `factor` · min √(m/K) over the particles
/// (`loading.dt_factor`), for density ρ = 1 (it scales with √ρ).
double stable_time_step(const Sample& sample, const BeamParams& beams, const ContactParams& contacts, double factor);

/// Upper-bound (affine) estimate of the P-wave speed c_L of the bonded sample in R_min/τ0,
/// used for the platen ramp T_ramp = 2 H_s / c_L (§6.2) and the physical time mode (§6.5).
double estimated_wave_speed(const Sample& sample, const BeamParams& beams, double density);

}  // namespace rockdem
