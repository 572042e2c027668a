#include "dynamics/particle_state.hpp"

#include <stdexcept>
#include <string>

namespace rockdem {

namespace {
constexpr double kPi = 3.14159265358979323846;

/// m = 4/3 π ρ R³ and I = 2/5 m R² of particle p (§1.3).
void set_mass(ParticleState& s, std::size_t p, double density) {
    const double r = s.radius[p];
    s.mass[p] = 4.0 / 3.0 * kPi * density * r * r * r;
    s.inertia[p] = 0.4 * s.mass[p] * r * r;
    s.inv_mass[p] = 1 / s.mass[p];
    s.inv_inertia[p] = 1 / s.inertia[p];
}
}  // namespace

int32_t append_particle(ParticleState& s, const Vec3& x, double radius, double density) {
    if (!(radius > 0) || !is_finite(x) || !(density > 0))
        throw std::invalid_argument("particle " + std::to_string(s.size()) + ": radius " + std::to_string(radius) +
                                    ", density " + std::to_string(density) + " or a non-finite position");
    s.x.push_back(x);
    s.v.push_back({});
    s.w.push_back({});
    s.f.push_back({});
    s.t.push_back({});
    s.q.push_back({});
    s.radius.push_back(radius);
    s.mass.push_back(0);
    s.inertia.push_back(0);
    s.inv_mass.push_back(0);
    s.inv_inertia.push_back(0);
    s.kind.push_back(ParticleKind::free);
    set_mass(s, s.size() - 1, density);
    return static_cast<int32_t>(s.size() - 1);
}

ParticleState make_particle_state(const Sample& sample, double density) {
    const std::size_t n = sample.size();
    if (sample.position.size() != n)
        throw std::invalid_argument("sample: " + std::to_string(sample.position.size()) +
                                    " positions for " + std::to_string(n) + " radii");
    if (!(density > 0)) throw std::invalid_argument("sample.density must be > 0, got " + std::to_string(density));
    ParticleState s;
    s.x = sample.position;
    s.v.assign(n, {});
    s.w.assign(n, {});
    s.f.assign(n, {});
    s.t.assign(n, {});
    s.q.assign(n, {});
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
        set_mass(s, p, density);
    }
    return s;
}

}  // namespace rockdem
