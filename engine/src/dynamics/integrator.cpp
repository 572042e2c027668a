#include "dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace rockdem {

void half_kick_and_drift(ParticleState& s, double dt, int lanes) {
    const int64_t n = static_cast<int64_t>(s.size());
    const double h = 0.5 * dt;
#pragma omp parallel for num_threads(lanes) schedule(static)
    for (int64_t p = 0; p < n; ++p) {
        if (s.kind[p] != ParticleKind::free) continue;
        s.v[p] += s.f[p] * (h * s.inv_mass[p]);
        s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
        s.x[p] += s.v[p] * dt;
        s.q[p] = normalized(exp_map(s.w[p] * dt) * s.q[p]);
        s.rot[p] = rotation_matrix(s.q[p]);
    }
}

int64_t second_half_kick(ParticleState& s, double dt, int lanes) {
    const int64_t n = static_cast<int64_t>(s.size());
    const double h = 0.5 * dt;
    int64_t bad = n;
#pragma omp parallel for num_threads(lanes) schedule(static) reduction(min : bad)
    for (int64_t p = 0; p < n; ++p) {
        if (s.kind[p] == ParticleKind::free) {
            s.v[p] += s.f[p] * (h * s.inv_mass[p]);
            s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
        }
        // One sum of everything that can go bad: NaN/Inf anywhere makes it non-finite.
        const double probe = s.x[p].x + s.x[p].y + s.x[p].z + s.v[p].x + s.v[p].y + s.v[p].z +
                             s.w[p].x + s.w[p].y + s.w[p].z;
        if (!std::isfinite(probe)) bad = std::min(bad, p);
    }
    return bad == n ? -1 : bad;
}

double kinetic_energy(const ParticleState& s) {
    double e = 0;
    for (std::size_t p = 0; p < s.size(); ++p) e += s.mass[p] * norm2(s.v[p]) + s.inertia[p] * norm2(s.w[p]);
    return 0.5 * e;
}

}  // namespace rockdem
