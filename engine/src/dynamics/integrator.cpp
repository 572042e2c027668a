#include "dynamics/integrator.hpp"

#include "dynamics/force_buffers.hpp"

#include <algorithm>
#include <cmath>

namespace rockdem {

namespace {
/// §5.3 steps 1–2 for particle p without the rotation: the one kick-and-drift of both phases.
inline void kick_and_drift(ParticleState& s, std::size_t p, double h, double dt) {
    s.v[p] += s.f[p] * (h * s.inv_mass[p]);
    s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
    s.x[p] += s.v[p] * dt;
}

inline void turn(ParticleState& s, std::size_t p, double dt) {
    s.q[p] = normalized(exp_map(s.w[p] * dt) * s.q[p]);
    s.rot[p] = rotation_matrix(s.q[p]);
}
}  // namespace

void half_kick_and_drift(ParticleState& s, double dt, int lanes) {
    const int64_t n = static_cast<int64_t>(s.size());
    const double h = 0.5 * dt;
#pragma omp parallel for num_threads(lanes) schedule(static)
    for (int64_t p = 0; p < n; ++p) {
        if (s.kind[p] != ParticleKind::free) continue;
        kick_and_drift(s, p, h, dt);
        turn(s, p, dt);
    }
}

void half_kick_and_drift(ParticleState& s, double dt, std::span<const int32_t> ids, Orientations orientations) {
    const double h = 0.5 * dt;
    if (orientations == Orientations::track) {
        for (const int32_t p : ids)
            if (s.kind[p] == ParticleKind::free) {
                kick_and_drift(s, p, h, dt);
                turn(s, p, dt);
            }
    } else {
        for (const int32_t p : ids)
            if (s.kind[p] == ParticleKind::free) kick_and_drift(s, p, h, dt);
    }
}

namespace {
/// Kick of particle p plus the finiteness / runaway probe; true if p is bad.
inline bool kick_and_probe(ParticleState& s, std::size_t p, double h, double v_max2, double w_max2) {
    if (s.kind[p] == ParticleKind::free) {
        s.v[p] += s.f[p] * (h * s.inv_mass[p]);
        s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
    }
    // One sum of everything that can go bad: NaN/Inf anywhere makes it non-finite.
    const double probe = s.x[p].x + s.x[p].y + s.x[p].z + s.v[p].x + s.v[p].y + s.v[p].z + s.w[p].x + s.w[p].y + s.w[p].z;
    return !std::isfinite(probe) || norm2(s.v[p]) > v_max2 || norm2(s.w[p]) > w_max2;
}
}  // namespace

int64_t second_half_kick(ParticleState& s, double dt, int lanes, double max_step) {
    const int64_t n = static_cast<int64_t>(s.size());
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    int64_t bad = n;
#pragma omp parallel for num_threads(lanes) schedule(static) reduction(min : bad)
    for (int64_t p = 0; p < n; ++p)
        if (kick_and_probe(s, p, h, v_max2, w_max2)) bad = std::min(bad, p);
    return bad == n ? -1 : bad;
}

int64_t second_half_kick(ParticleState& s, double dt, std::span<const int32_t> ids, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    int64_t bad = -1;
    for (const int32_t p : ids)
        if (kick_and_probe(s, p, h, v_max2, w_max2) && bad < 0) bad = p;
    return bad;
}

int64_t reduce_and_second_half_kick(ParticleState& s, const ForceBuffers& buffers, double dt, std::size_t begin,
                                    std::size_t end, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    // Blocks of 256 particles: the lane sums of a block are still in L1 when it is kicked.
    int64_t bad = -1;
    for (std::size_t b = begin; b < end; b += 256) {
        const std::size_t e = std::min(end, b + 256);
        buffers.reduce(s, b, e);
        for (std::size_t p = b; p < e; ++p)
            if (kick_and_probe(s, p, h, v_max2, w_max2) && bad < 0) bad = static_cast<int64_t>(p);
    }
    return bad;
}

double kinetic_energy(const ParticleState& s) {
    double e = 0;
    for (std::size_t p = 0; p < s.size(); ++p) e += s.mass[p] * norm2(s.v[p]) + s.inertia[p] * norm2(s.w[p]);
    return 0.5 * e;
}

}  // namespace rockdem
