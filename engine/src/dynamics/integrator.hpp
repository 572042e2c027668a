#pragma once
// Velocity Verlet with the exponential-map quaternion update (docs/model.md §5.3), over an
// active set: all particles, split into `lanes` threads with static chunks (the loading), or a
// list of ids on one thread (sample preparation, §2.2: the awake spheres). Only free particles
// are integrated; clamped ones follow the clamp kinematics (§6.1). Each particle is touched by
// one thread only, so the result does not depend on the thread count.
//
// Sample preparation runs without orientations: bonding resets them to identity (§2.3), so
// tracking q during the fall would cost an exponential map per sphere and step for nothing.
#include <cstdint>
#include <span>

#include "dynamics/particle_state.hpp"

namespace rockdem {

/// The particles a step integrates. all(): every particle, in blocks over `lanes` threads;
/// listed(): the given ids only (any order, no duplicates, the span must outlive the set), on
/// one thread. An empty list integrates nobody.
class ActiveSet {
public:
    static ActiveSet all(int lanes = 1) { return ActiveSet(true, lanes, {}); }
    static ActiveSet listed(std::span<const int32_t> ids) { return ActiveSet(false, 1, ids); }
    bool is_all() const { return all_; }
    int lanes() const { return lanes_; }
    std::span<const int32_t> ids() const { return ids_; }

private:
    ActiveSet(bool all, int lanes, std::span<const int32_t> ids) : all_(all), lanes_(lanes), ids_(ids) {}
    bool all_;
    int lanes_;
    std::span<const int32_t> ids_;
};

/// Whether the drift also turns the orientations (loading) or leaves q alone (deposition).
enum class Orientations { track, ignore };

/// Steps 1–2 of §5.3 for `set`: v += Δt/(2m) F, ω += Δt/(2I) T, x += Δt v, and with
/// Orientations::track q ← exp(ωΔt) ⊗ q (renormalised). With `clear_forces`, F and T are zeroed
/// once used, on the thread that kicked them: the force stage of the step adds into them
/// (ForceBuffers lane 0).
void half_kick_and_drift(ParticleState& s, double dt, const ActiveSet& set,
                         Orientations orientations = Orientations::track, bool clear_forces = false);

/// Step 5 of §5.3 for `set`: v += Δt/(2m) F, ω += Δt/(2I) T. Returns the first particle (the
/// smallest id of all(), the first in list order of listed()) whose position, velocity or
/// angular velocity is not finite afterwards, or which runs away (|v|Δt > `max_step` or
/// |ω|Δt > 1 rad: an unstable integration seconds before overflow), or −1.
int64_t second_half_kick(ParticleState& s, double dt, const ActiveSet& set, double max_step = 1e300);

/// second_half_kick on the particles [begin, end) of all() only (the loading's lanes), with the lane reduction (and clear) of
/// `buffers` fused in front (one pass over the particle arrays instead of two). Call from one
/// thread per range.
class ForceBuffers;
int64_t reduce_and_second_half_kick(ParticleState& s, ForceBuffers& buffers, double dt, std::size_t begin,
                                    std::size_t end, double max_step);

/// ½ Σ (m v² + I ω²) over all particles, summed in id order.
double kinetic_energy(const ParticleState& s);

}  // namespace rockdem
