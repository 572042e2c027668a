// The deposition path runs on the loading engine's parts (sample/deposition.hpp): one particle
// state, the velocity-Verlet integrator and the Hertz–Mindlin contact stage of the loading phase.
// A head-on collision of two spheres stepped by Deposition::step (gravity off, no drag) must
// last the closed-form Hertz contact time and, without damping, return the impact speed; a pair
// that parted and meets again starts with a fresh tangential spring.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "sample/deposition.hpp"

using namespace rockdem;

namespace {

/// t_c = 2 (ξ_max/v) · (2/5) B(2/5, 1/2), ξ_max = (5 m v²/(4K))^{2/5}, for F = K ξ^{3/2} and
/// reduced mass m (docs/model.md §4.2: K = 2 E_p √R_eff / (3(1 − ν_p²))).
double hertz_contact_time(double k, double m_eff, double v) {
    const double xi_max = std::pow(5.0 * m_eff * v * v / (4.0 * k), 0.4);
    const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    return 2.0 * xi_max / v * integral;
}

struct Collision {
    double contact_time = 0;
    double restitution = 0;
};

/// Two spheres of radii r1, r2 in the middle of the container, approaching along x at v0.
Collision collide(double r1, double r2, double v0, double damping, double youngs) {
    SampleParams sp;
    sp.particles = 500;  // container D = 128, H = 295: the pair stays far from floor and wall
    sp.deposition.drag = 0;
    ContactParams c;
    c.youngs_modulus = youngs;
    c.damping = damping;
    DepositionControls ctl;
    ctl.dt = 0.05;
    Deposition d(sp, c, 1, ctl);
    d.set_gravity(false);
    const double z = 0.5 * sp.height();
    const int32_t a = d.place_sphere({-r1 - 0.01, 0, z}, r1);
    const int32_t b = d.place_sphere({r2 + 0.01, 0, z}, r2);
    ParticleState& p = d.particles();
    // Opposite momenta: the centre of mass stays put.
    const double m1 = p.mass[a], m2 = p.mass[b];
    p.v[a] = {v0 * m2 / (m1 + m2), 0, 0};
    p.v[b] = {-v0 * m1 / (m1 + m2), 0, 0};
    Collision out;
    int64_t touching_steps = 0;
    bool touched = false;
    for (int step = 0; step < 2000000; ++step) {
        d.step();
        const bool overlap = norm(p.x[b] - p.x[a]) < r1 + r2;
        touched = touched || overlap;
        touching_steps += overlap ? 1 : 0;
        if (touched && !overlap) {
            out.contact_time = double(touching_steps) * ctl.dt;
            out.restitution = (p.v[b].x - p.v[a].x) / v0;
            return out;
        }
    }
    FAIL("the collision did not end");
    return out;
}

}  // namespace

TEST_CASE("deposition contacts: an elastic head-on collision lasts the closed-form Hertz contact time",
          "[engine][sample][deposition][contact]") {
    const double r1 = 5, r2 = 3, v0 = 1e-3, e_p = 1.0, nu = ContactParams{}.poisson;
    const double r_eff = r1 * r2 / (r1 + r2);
    const double k = 2.0 * e_p * std::sqrt(r_eff) / (3.0 * (1.0 - nu * nu));
    const double m1 = 4.0 / 3.0 * M_PI * r1 * r1 * r1, m2 = 4.0 / 3.0 * M_PI * r2 * r2 * r2;
    const double expected = hertz_contact_time(k, m1 * m2 / (m1 + m2), v0);
    REQUIRE(expected > 40);  // ≈ 80 τ0: Δt = 0.05 resolves it with > 1000 steps
    const Collision col = collide(r1, r2, v0, /*damping=*/0, e_p);
    CHECK(col.contact_time == Approx(expected).epsilon(0.01));
    // Undamped Hertz is elastic: the spheres separate at the impact speed (head-on: no spin).
    CHECK(col.restitution == Approx(1.0).epsilon(0.005));
}

TEST_CASE("deposition contacts: the contact time follows Hertz for a faster impact and for a stiffer grain",
          "[engine][sample][deposition][contact]") {
    // A stiffer grain and a faster impact, against the same closed form: a contact stage with a
    // different force law (a linear spring, a wrong prefactor) fails at least one of them.
    const double r = 4, m_eff = 0.5 * 4.0 / 3.0 * M_PI * r * r * r, nu = ContactParams{}.poisson;
    for (const auto& [v0, e_p] : {std::pair{4e-3, 1.0}, std::pair{1e-3, 20.0}}) {
        const double k = 2.0 * e_p * std::sqrt(0.5 * r) / (3.0 * (1.0 - nu * nu));
        const double expected = hertz_contact_time(k, m_eff, v0);
        INFO("v0 " << v0 << " E_p " << e_p << " expected " << expected);
        const Collision col = collide(r, r, v0, 0, e_p);
        CHECK(col.contact_time == Approx(expected).epsilon(0.01));
    }
}

TEST_CASE("deposition contacts: damping A makes the collision inelastic", "[engine][sample][deposition][contact]") {
    // The Brilliantov term dissipates: e < 1, and more so for larger A (§4.2).
    const Collision weak = collide(5, 5, 1e-3, 5, 1.0), strong = collide(5, 5, 1e-3, 25, 1.0);
    CHECK(weak.restitution < 0.99);
    CHECK(strong.restitution < weak.restitution);
    CHECK(strong.restitution > 0);
}

TEST_CASE("deposition contacts: a pair that separated meets again with a fresh tangential spring",
          "[engine][sample][deposition][contact]") {
    // An oblique, frictional collision, run twice from the same state: the second must repeat
    // the first bit for bit, which it does only if the spring was erased when the pair parted.
    // Undamped, so that the normal force (and with it the Coulomb limit on the spring) stays
    // positive up to the parting step: the spring left behind is not zero.
    SampleParams sp;
    sp.particles = 500;
    sp.deposition.drag = 0;
    ContactParams c;
    c.youngs_modulus = 1;
    c.damping = 0;
    DepositionControls ctl;
    ctl.dt = 0.05;
    Deposition d(sp, c, 1, ctl);
    d.set_gravity(false);
    const double r1 = 5, r2 = 3, z = 0.5 * sp.height();
    const int32_t a = d.place_sphere({-r1 - 0.01, -1.0, z}, r1);
    const int32_t b = d.place_sphere({r2 + 0.01, 1.0, z}, r2);
    ParticleState& p = d.particles();
    const Vec3 x_a = p.x[a], x_b = p.x[b];
    auto collide_once = [&] {
        p.x[a] = x_a;
        p.x[b] = x_b;
        p.v[a] = {1e-3, 2e-4, 0};
        p.v[b] = {-2e-3, -4e-4, 0};
        p.w[a] = p.w[b] = Vec3{};
        bool touched = false;
        for (int step = 0; step < 200000; ++step) {
            d.step();
            const bool overlap = norm(p.x[b] - p.x[a]) < r1 + r2;
            touched = touched || overlap;
            if (touched && !overlap) {
                for (int k = 0; k < 10; ++k) d.step();
                return std::vector<double>{p.v[a].x, p.v[a].y, p.v[b].x, p.v[b].y, p.w[a].z, p.w[b].z};
            }
        }
        FAIL("the collision did not end");
        return std::vector<double>{};
    };
    const std::vector<double> first = collide_once();
    const std::vector<double> second = collide_once();
    REQUIRE(first.size() == 6);
    CHECK(first[4] != 0.0);  // the contact was frictional: the spring carried a force
    for (std::size_t k = 0; k < first.size(); ++k) {
        INFO("component " << k);
        CHECK(second[k] == first[k]);
    }
}
