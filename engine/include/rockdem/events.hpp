#pragma once
// What leaves the engine. Every beam break, curve point and progress report goes through one
// narrow EventSink; the SQLite writer, a JSON-lines file, a recording test sink and a null
// sink implement it outside the engine. Calls come from the stepping thread, once per step at
// most, after the step, in a fixed order (breaks of a step sorted by beam id).
#include <atomic>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "rockdem/vec3.hpp"

namespace rockdem {

enum class BreakMode : int8_t { stretch = 0, bend = 1 };  ///< which term of §3.7 dominated

/// One beam breaking (docs/model.md §7.1).
struct BreakEvent {
    int64_t step = 0;               ///< integration step (the event's time t)
    int32_t beam_id = 0;            ///< index into Sample::bonds
    int32_t i = 0, j = 0;           ///< the two particles
    Vec3 midpoint;                  ///< (x_i + x_j)/2 at the breaking configuration
    double energy = 0;              ///< U released (§3.5) = axial + bend + torsion
    double energy_axial = 0, energy_bend = 0, energy_torsion = 0;
    double axial_strain = 0;        ///< ε of the beam (signed)
    double theta_i = 0, theta_j = 0, psi = 0;  ///< bending angles and twist, radians
    double stretch_term = 0;        ///< (ε_eff/ε_th)²
    double bend_term = 0;           ///< max(Θ_i, Θ_j)/Θ_th
    BreakMode mode = BreakMode::stretch;
    bool clamped = false;           ///< one end in a clamped layer (§6.3a)
    double strain = 0;              ///< the sample's macroscopic strain at this step
};

/// One point of the constitutive curve (docs/model.md §6.3). Stress is compression-positive.
struct CurvePoint {
    int64_t step = 0;
    double strain = 0;
    double stress = 0;              ///< (σ_top + σ_bottom)/2
    double stress_top = 0, stress_bottom = 0;
    int64_t broken = 0;             ///< cumulative broken beams
    double kinetic_energy = 0;
    double beam_energy = 0;         ///< Σ U of intact beams
};

enum class Phase : int8_t { preparing, bonding, loading, done };
const char* phase_name(Phase p);

struct Progress {
    Phase phase = Phase::preparing;
    int64_t step = 0;
    double strain = 0;
    double fraction = 0;            ///< 0..1 of the current phase's expected work
};

/// A checkpoint was written (rockdem/checkpoint.hpp): the state after `step`, `breaks` beams
/// broken so far (the seq of the step's last break event), the file and its size.
struct CheckpointInfo {
    int64_t step = 0;
    int64_t breaks = 0;
    std::string path;
    uint64_t bytes = 0;
    uint64_t checksum = 0;
    double write_seconds = 0;   ///< serialising, writing and syncing it
};

class EventSink {
public:
    virtual ~EventSink() = default;
    /// Breaks of one step, sorted by beam id. The span is valid only during the call.
    virtual void on_breaks(std::span<const BreakEvent> events) = 0;
    virtual void on_curve(const CurvePoint& point) = 0;
    virtual void on_progress(const Progress& progress) = 0;
    /// After a checkpoint file is durable; every event and curve point up to its step was
    /// handed over before. Default: ignored.
    virtual void on_checkpoint(const CheckpointInfo&) {}
};

/// Discards everything: the baseline for benchmarks.
class NullSink final : public EventSink {
public:
    void on_breaks(std::span<const BreakEvent>) override {}
    void on_curve(const CurvePoint&) override {}
    void on_progress(const Progress&) override {}
};

/// Polled between steps; setting it ends the run cleanly at the next step boundary.
using CancelFlag = std::atomic<bool>;

/// Thrown by long engine work (preparation, loading) when its CancelFlag was set.
struct Cancelled : std::runtime_error {
    Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace rockdem
