#pragma once
// Per-thread force and torque buffers for deterministic parallel accumulation. Work is split
// into `lanes` fixed contiguous chunks (one per thread); lane 0 writes straight into the
// particle arrays, lane k > 0 into its own scratch, and the reduction adds lanes 1..T−1 in
// that order. The result therefore depends on the thread count but never on scheduling. In the
// loading, lanes k > 0 are cleared by that reduction and lane 0 (the particle arrays) by the
// integrator's first half, each by the thread that last touched the range.
#include <cstddef>
#include <vector>

#include "dynamics/particle_state.hpp"
#include "rockdem/vec3.hpp"

namespace rockdem {

class ForceBuffers {
public:
    ForceBuffers(int lanes, std::size_t particles)
        : lanes_(lanes), f_(lanes > 1 ? lanes - 1 : 0), t_(lanes > 1 ? lanes - 1 : 0) {
        for (auto& b : f_) b.assign(particles, {});
        for (auto& b : t_) b.assign(particles, {});
    }
    int lanes() const { return lanes_; }
    Vec3* force(ParticleState& s, int lane) { return lane == 0 ? s.f.data() : f_[lane - 1].data(); }
    Vec3* torque(ParticleState& s, int lane) { return lane == 0 ? s.t.data() : t_[lane - 1].data(); }

    /// Zeroes lane `lane` (the particle arrays for lane 0).
    void clear(ParticleState& s, int lane) {
        const std::size_t n = s.size();
        Vec3* f = force(s, lane);
        Vec3* t = torque(s, lane);
        for (std::size_t p = 0; p < n; ++p) f[p] = t[p] = Vec3{};
    }

    /// s.f[p] += Σ_{k=1..T−1} lane_k[p] for p in [begin, end), lanes in fixed order, and
    /// lane_k[p] = 0 for those p: the thread that reduces a range also clears it there, while it
    /// holds its cache lines, so lanes k > 0 need no clear of their own before the next step.
    void reduce_and_clear(ParticleState& s, std::size_t begin, std::size_t end) {
        for (std::size_t k = 0; k < f_.size(); ++k) {
            Vec3* f = f_[k].data();
            Vec3* t = t_[k].data();
            for (std::size_t p = begin; p < end; ++p) {
                s.f[p] += f[p];
                s.t[p] += t[p];
                f[p] = t[p] = Vec3{};
            }
        }
    }

private:
    int lanes_;
    std::vector<std::vector<Vec3>> f_, t_;
};

/// [begin, end) of lane `lane` when `count` items are split into `lanes` equal chunks.
struct LaneRange {
    std::size_t begin, end;
};
inline LaneRange lane_range(std::size_t count, int lanes, int lane) {
    return {count * lane / lanes, count * (lane + 1) / lanes};
}

}  // namespace rockdem
