#pragma once
// The per-step beam kernel of docs/model.md §3.8 over the dense beam array: every intact beam is
// tested on the same configuration; a failing one is flagged (with its BreakEvent filled in)
// and exerts no force this step; the others add elastic + damping loads into their lane's
// force buffer. Removal happens afterwards (BeamSet::remove), never inside the loop.
#include <cstdint>
#include <vector>

#include "beam/beam_kernel.hpp"
#include "beam/beam_set.hpp"
#include "dynamics/force_buffers.hpp"
#include "rockdem/events.hpp"

namespace rockdem {

struct PendingBreak {
    int32_t slot = 0;  ///< index into BeamSet::active() at detection time
    BreakEvent event;  ///< step and sample strain are filled in by the caller
};

/// What one lane produced in one step. `breaks` keeps its capacity across steps.
struct BeamLaneOutput {
    std::vector<PendingBreak> breaks;
    double energy = 0;  ///< Σ U of the lane's intact beams (only when asked for)
};

struct BeamStageSettings {
    BreakRule rule;
    double beta = 0;             ///< Rayleigh-β damping in τ0 (§3.6)
    bool breaking = true;        ///< false: beams never break (verification runs)
    bool want_energy = false;    ///< sum U of intact beams into BeamLaneOutput::energy
};

/// Lane `lane` of the beam kernel: beams lane_range(active, lanes, lane). Writes only into
/// buffers lane `lane` (which the caller cleared) and `out`.
void beam_forces_lane(const BeamSet& beams, ParticleState& particles, ForceBuffers& buffers, int lane,
                      const BeamStageSettings& settings, BeamLaneOutput& out);

/// All lanes, in parallel with one thread per lane; out.size() == buffers.lanes().
void beam_forces(const BeamSet& beams, ParticleState& particles, ForceBuffers& buffers,
                 const BeamStageSettings& settings, std::vector<BeamLaneOutput>& out);

/// The break event of beam `r` at deformation `d` (everything but step and sample strain).
BreakEvent make_break_event(const BeamRecord& r, const BeamDeformation& d, const BreakTerms& terms,
                            const ParticleState& particles);

}  // namespace rockdem
