// Contact kernel (docs/model.md §4.2–§4.4) against closed-form Hertz results.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "contact/hertz_mindlin.hpp"

using namespace rockdem;
using namespace rockdem::contact;

namespace {

struct Collision {
    double contact_time = 0;   ///< τ0
    double restitution = 0;    ///< |v_out| / |v_in|
    double min_normal_force = 0;
    double max_overlap = 0;
};

/// Head-on collision of two equal spheres (radius R, density 1) approaching at relative speed
/// v0, integrated with velocity Verlet at a step much smaller than the contact time.
Collision head_on(double radius, double v0, double damping, double dt) {
    const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius;
    const PairCoefficients c = sphere_pair_coefficients(1.0, 0.3, damping, 0.5, radius, radius);
    Vec3 x_i{0, 0, 0}, x_j{2 * radius + 1e-12, 0, 0};
    Vec3 v_i{0.5 * v0, 0, 0}, v_j{-0.5 * v0, 0, 0};
    const Vec3 zero{};
    Vec3 spring{};
    Collision out;
    out.min_normal_force = 1e300;
    Vec3 f_j{};
    bool touched = false;
    double t = 0, t_start = 0;
    for (int step = 0; step < 10000000; ++step) {
        v_i += (-0.5 * dt / mass) * f_j;
        v_j += (0.5 * dt / mass) * f_j;
        x_i += dt * v_i;
        x_j += dt * v_j;
        t += dt;
        ContactForce cf;
        const bool in_contact = sphere_sphere_contact(c, x_i, x_j, v_i, v_j, zero, zero, dt, spring, cf);
        f_j = in_contact ? cf.force_on_j : Vec3{};
        if (in_contact) {
            if (!touched) t_start = t;
            touched = true;
            out.min_normal_force = std::min(out.min_normal_force, cf.normal_force);
            out.max_overlap = std::max(out.max_overlap, cf.overlap);
        }
        v_i += (-0.5 * dt / mass) * f_j;
        v_j += (0.5 * dt / mass) * f_j;
        if (touched && !in_contact) {
            out.contact_time = t - t_start;
            out.restitution = (v_j.x - v_i.x) / v0;
            return out;
        }
    }
    FAIL("collision did not end");
    return out;
}

/// Analytic Hertz contact time for F = K ξ^{3/2}, reduced mass m, impact speed v:
/// t_c = 2 (ξ_max/v) ∫₀¹ dx/√(1−x^{5/2}) with ξ_max = (5 m v²/(4K))^{2/5} and the integral
/// = (2/5) B(2/5, 1/2).
double hertz_contact_time(double k, double m_eff, double v) {
    const double xi_max = std::pow(5.0 * m_eff * v * v / (4.0 * k), 0.4);
    const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    return 2.0 * xi_max / v * integral;
}

}  // namespace

TEST_CASE("Hertz head-on collision time within 2 % of the analytic value", "[engine][contact]") {
    const double radius = 5, v0 = 1e-3;
    const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius;
    const double k = sphere_pair_coefficients(1.0, 0.3, 0, 0.5, radius, radius).k_n;
    const double expected = hertz_contact_time(k, 0.5 * mass, v0);
    REQUIRE(expected > 50);  // ≈ 112 τ0: the step below resolves it with > 1000 steps
    const Collision col = head_on(radius, v0, /*damping=*/0, /*dt=*/0.1);
    CHECK(col.contact_time == Approx(expected).epsilon(0.02));
    // Without damping the collision is elastic.
    CHECK(col.restitution == Approx(1.0).epsilon(1e-3));
    const double xi_max = std::pow(5.0 * 0.5 * mass * v0 * v0 / (4.0 * k), 0.4);
    CHECK(col.max_overlap == Approx(xi_max).epsilon(0.01));
}

TEST_CASE("restitution falls as the damping constant grows", "[engine][contact]") {
    double previous = 1.0 + 1e-3;
    for (double damping : {0.0, 2.0, 10.0, 30.0, 100.0}) {
        const Collision col = head_on(5, 1e-3, damping, 0.1);
        INFO("A = " << damping << ", e = " << col.restitution);
        CHECK(col.restitution < previous);
        CHECK(col.restitution > 0);
        // The max{0,…} clamp: the normal force is never attractive during the collision.
        CHECK(col.min_normal_force >= 0);
        previous = col.restitution;
    }
    // Small A: the Schwager–Pöschel series e ≈ 1 − C1 A α^{2/5} v^{1/5} + C2 A² α^{4/5} v^{2/5}
    // (C1 = 1.153, C2 = 0.798, α = k_n/m_eff; docs/model.md §4.2) holds to a few 1e-3.
    {
        const double radius = 5, v0 = 1e-3, damping = 2;
        const double m_eff = 0.5 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
        const double alpha = sphere_pair_coefficients(1, 0.3, 0, 0.5, radius, radius).k_n / m_eff;
        const double series = 1 - 1.153 * damping * std::pow(alpha, 0.4) * std::pow(v0, 0.2) +
                              0.798 * damping * damping * std::pow(alpha, 0.8) * std::pow(v0, 0.4);
        CHECK(head_on(radius, v0, damping, 0.1).restitution == Approx(series).margin(3e-3));
    }
    // Strong damping is strongly dissipative (e well below 1, the pair still separates).
    CHECK(head_on(5, 1e-3, 100, 0.1).restitution < 0.6);
}

TEST_CASE("no attraction at separation", "[engine][contact]") {
    const PairCoefficients c = sphere_pair_coefficients(1, 0.3, 10, 0.5, 2, 3);
    const Vec3 zero{};
    ContactForce cf;
    SECTION("a separated pair has no contact and its spring is erased") {
        Vec3 spring{0.1, 0.2, 0};
        CHECK_FALSE(sphere_sphere_contact(c, {0, 0, 0}, {5.0001, 0, 0}, zero, {1, 0, 0}, zero, zero, 0.1,
                                          spring, cf));
        CHECK(norm2(spring) == 0);
    }
    SECTION("an overlapping pair separating fast gets zero, not negative, normal force") {
        Vec3 spring{};
        REQUIRE(sphere_sphere_contact(c, {0, 0, 0}, {4.99, 0, 0}, zero, {0.5, 0, 0}, zero, zero, 0.1, spring,
                                      cf));
        CHECK(cf.normal_force == 0);
        CHECK(norm(cf.force_on_j) == 0);
    }
    SECTION("an overlapping pair at rest is pushed apart along n") {
        Vec3 spring{};
        REQUIRE(sphere_sphere_contact(c, {0, 0, 0}, {4.99, 0, 0}, zero, zero, zero, zero, 0.1, spring, cf));
        const double expected = c.k_n * std::pow(0.01, 1.5);
        CHECK(cf.force_on_j.x == Approx(expected).epsilon(1e-9));
        CHECK(cf.force_on_j.y == 0);
    }
    SECTION("a wall never pulls a particle leaving it") {
        const PairCoefficients w = wall_coefficients(1, 0.3, 10, 0.5, 2);
        Vec3 spring{};
        REQUIRE(sphere_wall_contact(w, 0.01, {0, 0, -1}, {0, 0, 0.5}, zero, 0.1, spring, cf));
        CHECK(cf.normal_force == 0);
        CHECK_FALSE(sphere_wall_contact(w, -0.01, {0, 0, -1}, zero, zero, 0.1, spring, cf));
    }
}

TEST_CASE("wall prefactor is twice the identical-sphere prefactor at R_eff = R (§4.4)", "[engine][contact]") {
    const double r = 3;
    const PairCoefficients w = wall_coefficients(1, 0.3, 0, 0.5, r);
    // A sphere pair with R_eff = r needs R_i = R_j = 2r.
    const PairCoefficients s = sphere_pair_coefficients(1, 0.3, 0, 0.5, 2 * r, 2 * r);
    CHECK(w.k_n == Approx(2 * s.k_n));
    ContactForce cf;
    Vec3 spring{};
    REQUIRE(sphere_wall_contact(w, 0.02, {0, 0, -1}, {}, {}, 0.1, spring, cf));
    CHECK(cf.force_on_j.z == Approx(4.0 / 3.0 / (1 - 0.09) * std::sqrt(r) * std::pow(0.02, 1.5)));
}

TEST_CASE("Mindlin spring obeys the Coulomb limit and stores a sliding spring", "[engine][contact]") {
    const PairCoefficients c = sphere_pair_coefficients(1, 0.3, 0, 0.5, 2, 2);
    const Vec3 x_i{0, 0, 0}, x_j{3.99, 0, 0};  // ξ = 0.01
    Vec3 spring{};
    ContactForce cf;
    // Small tangential displacement: elastic, F_t = −k_t √ξ s, torques about the contact point.
    REQUIRE(sphere_sphere_contact(c, x_i, x_j, {}, {0, 1e-4, 0}, {}, {}, 1.0, spring, cf));
    const double kt = c.k_t * std::sqrt(0.01);
    CHECK(spring.y == Approx(1e-4));
    CHECK(cf.force_on_j.y == Approx(-kt * 1e-4));
    CHECK_FALSE(cf.sliding);
    CHECK(cf.torque_i.z == Approx(cf.torque_j.z));  // equal torques for equal radii
    // Large displacement: sliding, |F_t| = μ F_n, spring rescaled to the limit.
    REQUIRE(sphere_sphere_contact(c, x_i, x_j, {}, {0, 10, 0}, {}, {}, 1.0, spring, cf));
    CHECK(cf.sliding);
    CHECK(std::abs(cf.force_on_j.y) == Approx(0.5 * cf.normal_force));
    CHECK(kt * norm(spring) == Approx(0.5 * cf.normal_force));
    // Luding rotation: a spring left out of the tangent plane is turned into it at equal length.
    Vec3 tilted{0.001, 0.001, 0};
    REQUIRE(sphere_sphere_contact(c, x_i, x_j, {}, {}, {}, {}, 1.0, tilted, cf));
    CHECK(tilted.x == Approx(0).margin(1e-15));
    CHECK(norm(tilted) == Approx(std::sqrt(2.0) * 0.001));
}
