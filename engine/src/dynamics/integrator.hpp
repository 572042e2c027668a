#pragma once
// Velocity Verlet with the exponential-map quaternion update (docs/model.md §5.3). Only free
// particles are integrated; clamped ones follow the clamp kinematics (§6.1). Loops are split
// over `lanes` threads with static chunks; each particle is touched by one thread only, so
// the result does not depend on the thread count.
//
// Sample preparation (docs/model.md §2.2) runs the same integrator over the awake spheres only
// (the `ids` overloads) and without orientations: bonding resets them to identity (§2.3), so
// tracking q during the fall would cost an exponential map per sphere and step for nothing.
#include <cstdint>
#include <span>

#include "dynamics/particle_state.hpp"

namespace rockdem {

/// Steps 1–2 of §5.3: v += Δt/(2m) F, ω += Δt/(2I) T, x += Δt v, q ← exp(ωΔt) ⊗ q (renormalised).
/// With `clear_forces`, F and T are zeroed once used, block by block on the thread that kicked
/// them: the force stage of the step adds into them (ForceBuffers lane 0).
void half_kick_and_drift(ParticleState& s, double dt, int lanes, bool clear_forces = false);

/// Whether the drift also turns the orientations (loading) or leaves q alone (deposition).
enum class Orientations { track, ignore };

/// Steps 1–2 for the particles `ids` only (any order, no duplicates), on one thread.
void half_kick_and_drift(ParticleState& s, double dt, std::span<const int32_t> ids, Orientations orientations);

/// Step 5 of §5.3: v += Δt/(2m) F, ω += Δt/(2I) T. Returns the smallest particle id whose
/// position, velocity or angular velocity is not finite afterwards, or which runs away
/// (|v|Δt > `max_step` or |ω|Δt > 1 rad: an unstable integration seconds before overflow), or −1.
int64_t second_half_kick(ParticleState& s, double dt, int lanes, double max_step = 1e300);

/// Step 5 for the particles `ids` only, with the same probe; returns the first bad id in `ids`
/// order, or −1.
int64_t second_half_kick(ParticleState& s, double dt, std::span<const int32_t> ids, double max_step = 1e300);

/// second_half_kick on particles [begin, end) only, with the lane reduction (and clear) of
/// `buffers` fused in front (one pass over the particle arrays instead of two). Call from one
/// thread per range.
class ForceBuffers;
int64_t reduce_and_second_half_kick(ParticleState& s, ForceBuffers& buffers, double dt, std::size_t begin,
                                    std::size_t end, double max_step);

/// ½ Σ (m v² + I ω²) over all particles, summed in id order.
double kinetic_energy(const ParticleState& s);

}  // namespace rockdem
