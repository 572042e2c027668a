#include "loading/clamp_layers.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace rockdem {

ClampLayers select_clamp_layers(ParticleState& p, double thickness) {
    if (!(thickness > 0))
        throw std::invalid_argument("loading.clamp_thickness must be > 0, got " + std::to_string(thickness));
    if (p.size() == 0) throw std::invalid_argument("sample has no particles");
    ClampLayers c;
    c.z_bottom = std::numeric_limits<double>::infinity();
    c.z_top = -std::numeric_limits<double>::infinity();
    for (std::size_t q = 0; q < p.size(); ++q) {
        c.z_bottom = std::min(c.z_bottom, p.x[q].z - p.radius[q]);
        c.z_top = std::max(c.z_top, p.x[q].z + p.radius[q]);
    }
    for (std::size_t q = 0; q < p.size(); ++q) {
        const bool bottom = p.x[q].z - p.radius[q] < c.z_bottom + thickness;
        const bool top = p.x[q].z + p.radius[q] > c.z_top - thickness;
        if (bottom && top)
            throw std::invalid_argument("loading.clamp_thickness " + std::to_string(thickness) +
                                        " puts particle " + std::to_string(q) + " in both clamps (sample height " +
                                        std::to_string(c.height()) + ")");
        if (bottom) {
            p.kind[q] = ParticleKind::bottom_clamp;
            c.bottom.push_back(static_cast<int32_t>(q));
        } else if (top) {
            p.kind[q] = ParticleKind::top_clamp;
            c.top.push_back(static_cast<int32_t>(q));
            c.top_origin.push_back(p.x[q]);
        }
    }
    if (c.bottom.empty() || c.top.empty())
        throw std::invalid_argument("loading.clamp_thickness " + std::to_string(thickness) + " leaves a clamp layer empty");
    return c;
}

void impose_clamps(ParticleState& p, const ClampLayers& c, double displacement, double speed) {
    for (std::size_t k = 0; k < c.top.size(); ++k) {
        const int32_t q = c.top[k];
        p.x[q] = c.top_origin[k] - Vec3{0, 0, displacement};
        p.v[q] = {0, 0, -speed};
        p.w[q] = {};
    }
    for (const int32_t q : c.bottom) {
        p.v[q] = {};
        p.w[q] = {};
    }
}

}  // namespace rockdem
