#pragma once
// The clamped top and bottom particle layers that act as loading platens (docs/model.md §6.1):
// bottom = particles with z − R < z_bot + h_cl, top = particles with z + R > z_top − h_cl.
// Clamped particles move as rigid layers: no lateral motion, no rotation.
#include <cstdint>
#include <vector>

#include "dynamics/particle_state.hpp"

namespace rockdem {

struct ClampLayers {
    std::vector<int32_t> bottom, top;  ///< particle ids, ascending
    std::vector<Vec3> top_origin;      ///< positions of the top layer at zero strain
    double z_bottom = 0, z_top = 0;    ///< min(z − R), max(z + R) at bonding
    double height() const { return z_top - z_bottom; }  ///< H_s (§6.2)
};

/// Selects both layers, marks their particles' kind. Throws std::invalid_argument when a
/// layer is empty or a particle would belong to both (sample too thin for h_cl).
ClampLayers select_clamp_layers(ParticleState& particles, double thickness);

/// Prescribes the clamp kinematics: top layer displaced by `displacement` (> 0 = downwards)
/// moving at `speed` downwards; bottom fixed; no rotation.
void impose_clamps(ParticleState& particles, const ClampLayers& clamps, double displacement, double speed);

}  // namespace rockdem
