#pragma once
// One strain-controlled compression (docs/model.md §5.3, §6) as an object that advances one time
// step at a time. `step()` runs the world's stages (world/world.hpp) with the loading's parts:
//   1 half-kick + drift        (§5.3 steps 1–2)
//   2 clamp kinematics         (§6.1/§6.2: top layer displaced, bottom fixed)
//   3 neighbour update         (§4.5, only when the skin is used up)
//   4 forces, per lane:        clear the lane's buffer, beams (§3.8: forces, breaking test,
//                              breaks flagged), contacts (§4: unbonded and formerly bonded pairs)
//   5 lane reduction + second half-kick (§5.3 step 5) + finiteness check, per particle range
//     (stages 4 and 5 are one parallel region with one barrier between them)
//   6 boundary                 (F_top, F_bot on the clamp layers → σ, §6.3)
//   7 events                   (remove broken beams; breaks, curve point, progress → sink)
// Stage 1 is one parallel region, stages 4–5 another (a lane's clear/beams/contacts need no
// barrier: a lane writes only its own buffer; one barrier before the reduction), so a step has
// two fork-joins and one barrier; on a machine shared with other jobs every barrier costs a
// scheduler time slice when a thread is preempted.
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "beam/beam_set.hpp"
#include "beam/beam_stage.hpp"
#include "checkpoint/checkpoint_file.hpp"
#include "dynamics/particle_state.hpp"
#include "loading/clamp_layers.hpp"
#include "loading/platen_schedule.hpp"
#include "loading/spatial_order.hpp"
#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"
#include "rockdem/simulation.hpp"
#include "world/world.hpp"

namespace rockdem {

/// Everything the loading loop needs to know, resolved from a RunConfig once (the time scale,
/// thread count, intervals) so tests can also set them directly.
struct LoadingSetup {
    /// Δt, ε̇Δt, the ramp and the adiabatic hold drive the loop; the rest (c_L, t_c, Q_H, the
    /// measurement) is the run's record, carried so the result reports what the loop used.
    TimeScale time_scale;
    int lanes = 1;
    int curve_interval = 20;
    int progress_interval = 1000;
    double expected_end_strain = 0.05;  ///< for Progress::fraction
    bool breaking = true;
    bool contacts = true;
    /// The double batch; single precision (its error budget: tests/engine/beam/beam_batch_single_test.cpp)
    /// and the scalar reference for comparisons.
    BeamKernelPath beam_kernel = BeamKernelPath::batched;
};

/// Resolves Δt (fixed or §5.4 auto), the ramp (§6.2), ε̇Δt (literal or physical, §6.5), the
/// wave speed and t_c (resolve_time_scale), and the threads; throws std::invalid_argument
/// naming the offending field. Measures c_L unless loading.wave_speed is affine.
LoadingSetup resolve_setup(const Sample& sample, const RunConfig& config, const CancelFlag* cancel = nullptr);
/// The same from a time scale already resolved for this sample and configuration.
LoadingSetup resolve_setup(const Sample& sample, const RunConfig& config, const TimeScale& time_scale);

class LoadingSimulation {
public:
    LoadingSimulation(const Sample& sample, const RunConfig& config, const LoadingSetup& setup);

    /// Advances one time step and emits its events. Throws NonFiniteError.
    void step(EventSink& sink);

    int64_t steps() const { return step_; }
    /// The platen's strain: Σ of its moves, which stop while adiabatic driving holds it.
    double strain() const { return platen_.strain(drive_step_); }
    /// Steps in which the platen stood still (adiabatic driving; 0 under constant driving).
    int64_t held_steps() const { return step_ - drive_step_; }
    double stress() const { return 0.5 * (stress_top_ + stress_bottom_); }
    double stress_top() const { return stress_top_; }
    double stress_bottom() const { return stress_bottom_; }
    int64_t broken() const { return beams_.broken_count(); }
    int64_t first_break_step() const { return first_break_step_; }
    double first_break_strain() const { return first_break_strain_; }
    const StageTimes& stage_times() const { return world_.times; }
    /// Candidate pairs of the Verlet list (contacts are tested on these) and its rebuilds so far.
    int64_t contact_pairs() const { return static_cast<int64_t>(world_.contacts.candidate_pairs()); }
    int64_t neighbor_builds() const { return world_.contacts.builds(); }
    /// CPU seconds spent by OpenMP thread k inside the force + second-kick region (k < lanes).
    const std::vector<double>& thread_cpu_seconds() const { return lane_cpu_; }
    /// Particle state in storage order; sample_id(k) is the sample id of storage index k.
    const ParticleState& particles() const { return world_.particles; }
    int32_t sample_id(std::size_t k) const { return sample_id_[k]; }
    const BeamSet& beams() const { return beams_; }
    const ClampLayers& clamps() const { return clamps_; }
    const LoadingSetup& setup() const { return setup_; }
    /// Updates the strain at which the run is expected to end (for Progress::fraction, which
    /// never decreases).
    void set_expected_end_strain(double strain) { setup_.expected_end_strain = strain; }
    /// For the next step only, the top clamp layer sits at `displacement` (> 0 = down) and moves
    /// at `speed` (down) instead of following the platen schedule: the wave-speed pulse (§6.5).
    void prescribe_top_clamp(double displacement, double speed) {
        top_override_ = true;
        top_displacement_ = displacement;
        top_speed_ = speed;
    }
    /// Σ U of intact beams at the current configuration (recomputed, not cached).
    double beam_energy() const;
    /// FNV-1a hash of positions, velocities, orientations and the intact-beam set: equal hashes
    /// mean bit-identical states (determinism tests).
    uint64_t state_hash() const;

    /// Checkpoints (rockdem/checkpoint.hpp): everything the next steps depend on, through the
    /// owners' named accessors. restore() needs a simulation freshly constructed from the same
    /// sample, configuration and setup; it reads everything before changing anything, and
    /// throws CheckpointError when the saved state does not fit this sample.
    void save(checkpoint::ByteWriter& out) const;
    void restore(checkpoint::ByteReader& in);

private:
    struct Stages;  ///< the loading's parts in the world's stages
    void integrate_first_half();
    void apply_clamp_kinematics();
    void update_neighbors();
    void forces_and_second_half(bool want_energy);
    void beam_forces_lane(int lane);
    void contact_forces_lane(int lane);
    void measure_boundary();
    void emit_events(EventSink& sink, bool curve_step, StageTimer& timer);

    LoadingSetup setup_;
    std::vector<int32_t> sample_id_;  ///< storage index → sample id (spatial order)
    Sample sample_;                   ///< the sample in storage order
    ClampLayers clamps_;  // before beams_ and world_: filled while their particles are made
    BeamSet beams_;       // before world_: its contact stage excludes the bonded pairs
    World world_;
    PlatenSchedule platen_;
    BeamStageSettings beam_settings_;
    std::vector<BeamLaneOutput> lane_out_;
    std::vector<StageTimes> lane_times_;  ///< beams and contacts time of each lane; lane 0 is reported
    std::vector<double> lane_cpu_;        ///< CPU seconds of each OpenMP thread inside the force region
    std::vector<BreakEvent> step_breaks_;
    std::vector<int32_t> removed_slots_;
    double area_ = 1;  ///< A0 = π D0²/4
    int64_t step_ = 0;
    int64_t drive_step_ = 0;   ///< steps in which the platen moved (= step_ under constant driving)
    int64_t hold_until_ = 0;   ///< adiabatic driving: the platen stands still up to this step
    double stress_top_ = 0, stress_bottom_ = 0;
    int64_t first_break_step_ = -1;
    double first_break_strain_ = 0;
    double last_fraction_ = 0;
    bool top_override_ = false;  ///< prescribe_top_clamp() was called for the coming step
    double top_displacement_ = 0, top_speed_ = 0;
};

}  // namespace rockdem
