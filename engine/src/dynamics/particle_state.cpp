#include "dynamics/particle_state.hpp"

#include <stdexcept>
#include <string>

namespace rockdem {

ParticleState make_particle_state(const Sample& sample, double density) {
    const std::size_t n = sample.size();
    if (sample.position.size() != n)
        throw std::invalid_argument("sample: " + std::to_string(sample.position.size()) +
                                    " positions for " + std::to_string(n) + " radii");
    if (!(density > 0)) throw std::invalid_argument("sample.density must be > 0, got " + std::to_string(density));
    constexpr double pi = 3.14159265358979323846;
    ParticleState s;
    s.x = sample.position;
    s.v.assign(n, {});
    s.w.assign(n, {});
    s.f.assign(n, {});
    s.t.assign(n, {});
    s.q.assign(n, {});
    s.rot.assign(n, {});
    s.radius = sample.radius;
    s.mass.resize(n);
    s.inertia.resize(n);
    s.inv_mass.resize(n);
    s.inv_inertia.resize(n);
    s.kind.assign(n, ParticleKind::free);
    for (std::size_t p = 0; p < n; ++p) {
        const double r = sample.radius[p];
        if (!(r > 0) || !is_finite(sample.position[p]))
            throw std::invalid_argument("sample: particle " + std::to_string(p) + " has radius " +
                                        std::to_string(r) + " or a non-finite position");
        s.mass[p] = 4.0 / 3.0 * pi * density * r * r * r;
        s.inertia[p] = 0.4 * s.mass[p] * r * r;
        s.inv_mass[p] = 1 / s.mass[p];
        s.inv_inertia[p] = 1 / s.inertia[p];
    }
    return s;
}

}  // namespace rockdem
