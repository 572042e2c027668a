#pragma once
// The per-step beam kernel of docs/model.md §3.8 over the dense beam array: every intact beam is
// tested on the same configuration; a failing one is flagged (with its BreakEvent filled in)
// and exerts no force this step; the others add elastic + damping loads into their lane's
// force buffer. Removal happens afterwards (BeamSet::remove), never inside the loop.
#include <cstddef>
#include <cstdint>
#include <string>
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
    /// Beams of batches that the batched path handed to the scalar kernel because a beam left
    /// the small-angle series (angles above ≈ 5.7°: with breaking off, or a Θ_th above that).
    int64_t fallback_beams = 0;
    /// Beams of the single-precision path whose f_break came within 1e-3 of the threshold (or
    /// past it), evaluated again by the double reference kernel, which decides whether they break.
    int64_t rechecked_beams = 0;
    /// When set: f_break = (ε_eff/ε_th)² + max Θ/Θ_th of every beam the lane evaluates, by slot
    /// (diagnostics and the comparison of the two kernels; size ≥ BeamSet::size()).
    double* break_value = nullptr;
};

/// Which implementation of the per-step beam kernel runs. All compute §3.3–§3.8 with the same
/// formulas; `batched` evaluates W consecutive beams per instruction (W from the compile target)
/// and is the loading's default, `reference` is the scalar kernel of beam_kernel.hpp, one beam at
/// a time, and `single` evaluates 2W beams per instruction in single precision
/// (beam_batch_single.hpp), the beams near the breaking threshold in double.
enum class BeamKernelPath : uint8_t { batched, reference, single };

struct BeamStageSettings {
    BreakRule rule;
    double beta = 0;             ///< Rayleigh-β damping in τ0 (§3.6)
    bool breaking = true;        ///< false: beams never break (verification runs)
    bool want_energy = false;    ///< sum U of intact beams into BeamLaneOutput::energy
    BeamKernelPath path = BeamKernelPath::batched;
};

/// Doubles per batch of the batched kernel in this build (8 for AVX-512, 4 AVX2, 2 SSE2).
std::size_t beam_batch_width();
/// The instruction set the batched kernel was compiled for (e.g. "avx512bw").
const char* beam_batch_arch();
/// Floats per batch of the single-precision path (16 for AVX-512).
std::size_t beam_single_width();
/// "reference", "batched avx512bw x8" or "single avx512bw x16": the path and its batch.
std::string beam_kernel_name(BeamKernelPath path);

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
