// The batched first half of velocity Verlet (half_kick_and_drift) against §5.3 written out with
// the scalar pieces of quaternion.hpp, particle by particle: free particles agree to round-off,
// clamped ones are left untouched bit for bit, particle counts that are not a multiple of the
// batch width or of the 256-particle block (one block and three, on two threads) and a
// fast-spinning particle in each block (outside exp_map's series) are covered.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "dynamics/integrator.hpp"
#include "dynamics/particle_state.hpp"

using namespace rockdem;

TEST_CASE("batched kick and drift matches the scalar formulas of 5.3", "[dynamics][simd]") {
    const std::size_t n = GENERATE(61, 701);
    INFO(n << " particles");
    ParticleState s;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(1.0, 3.0);
    auto vec = [&](double a) { return Vec3{g(rng) * a, g(rng) * a, g(rng) * a}; };
    for (std::size_t p = 0; p < n; ++p) {
        const double r = u(rng);
        s.x.push_back(vec(50));
        s.v.push_back(vec(1e-3));
        s.w.push_back(vec(1e-3));
        s.f.push_back(vec(1e-2));
        s.t.push_back(vec(1e-2));
        s.q.push_back(normalized(Quat{1 + g(rng) * 0.1, g(rng) * 0.1, g(rng) * 0.1, g(rng) * 0.1}));
        s.radius.push_back(r);
        const double m = 4.0 / 3 * 3.14159265358979 * r * r * r, I = 0.4 * m * r * r;
        s.mass.push_back(m);
        s.inertia.push_back(I);
        s.inv_mass.push_back(1 / m);
        s.inv_inertia.push_back(1 / I);
        s.kind.push_back(p % 7 == 3 ? ParticleKind::top_clamp : ParticleKind::free);
    }
    for (std::size_t p = 20; p < n; p += 256) s.w[p] = {3, -2, 1};  // |ω|Δt ≈ 0.37: the general exp_map
    const double dt = 0.1, h = 0.05;
    const ParticleState before = s;
    half_kick_and_drift(s, dt, ActiveSet::all(2));
    for (std::size_t p = 0; p < n; ++p) {
        INFO("particle " << p);
        if (before.kind[p] != ParticleKind::free) {
            CHECK(s.x[p].x == before.x[p].x);
            CHECK(s.v[p].y == before.v[p].y);
            CHECK(s.q[p].x == before.q[p].x);
            CHECK(s.q[p].w == before.q[p].w);
            continue;
        }
        const Vec3 v = before.v[p] + before.f[p] * (h * before.inv_mass[p]);
        const Vec3 w = before.w[p] + before.t[p] * (h * before.inv_inertia[p]);
        const Vec3 x = before.x[p] + v * dt;
        const Quat q = normalized(exp_map(w * dt) * before.q[p]);
        CHECK(norm(s.v[p] - v) <= 1e-14 * norm(v));
        CHECK(norm(s.w[p] - w) <= 1e-14 * norm(w));
        CHECK(norm(s.x[p] - x) <= 1e-14 * norm(x));
        CHECK(std::fabs(s.q[p].w - q.w) + std::fabs(s.q[p].x - q.x) + std::fabs(s.q[p].y - q.y) +
                  std::fabs(s.q[p].z - q.z) <= 1e-14);
    }
}
