#pragma once
// Per-particle state as separate contiguous arrays (docs/model.md §1.3, §5). Indices are the
// sample's dense ids 0..N−1. Clamped particles (§6.1) carry their kind so the integrator
// leaves them to the clamp kinematics.
#include <cstdint>
#include <vector>

#include "dynamics/quaternion.hpp"
#include "rockdem/sample.hpp"
#include "rockdem/vec3.hpp"

namespace rockdem {

enum class ParticleKind : uint8_t { free = 0, bottom_clamp = 1, top_clamp = 2 };

struct ParticleState {
    std::vector<Vec3> x, v, w;      ///< position [R_min], velocity, angular velocity (lab)
    std::vector<Vec3> f, t;         ///< force, torque of the current step
    std::vector<Quat> q;            ///< orientation, body → lab; the beam kernels build R(q) from it
                                    ///< (32 bytes a particle read instead of 72 for the matrix)
    std::vector<double> radius;     ///< R_i
    std::vector<double> mass, inertia;          ///< m = 4/3 π ρ R³, I = 2/5 m R²
    std::vector<double> inv_mass, inv_inertia;
    std::vector<ParticleKind> kind;

    std::size_t size() const { return x.size(); }
    bool clamped(std::size_t p) const { return kind[p] != ParticleKind::free; }
};

/// Particles of `sample` at rest, identity orientations (the bonding instant, §2.3).
ParticleState make_particle_state(const Sample& sample, double density);

/// Appends a free particle at rest with identity orientation (insertion during deposition, §2.2);
/// returns its id. Throws std::invalid_argument for a non-positive radius or a non-finite position.
int32_t append_particle(ParticleState& s, const Vec3& x, double radius, double density);

}  // namespace rockdem
