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

namespace {

/// A grain of R = 1 pushed from rest into a fixed grain of R = 15 by a constant force F0 that
/// balances the Hertz force at ξ_eq = 0.045 (≈ ε_th L0: a beam broken in compression), with
/// the loading's contact law (E_p = 20, A = 10) at Δt = 0.69, where c Δt/m ≈ 5 at ξ_eq.
/// Returns the grain's largest speed over the last 500 of `steps` steps (∞ if it ran away).
double pressed_grain_speed(bool capped, int steps) {
    const double mass = 4.0 / 3.0 * M_PI, dt = 0.69, xi_eq = 0.045;
    PairCoefficients c = sphere_pair_coefficients(20.0, 0.3, 10.0, 0.5, 15.0, 1.0);
    if (capped) c.damping_cap = mass / dt;  // m_red = m of the small grain: the large one is held
    const double f0 = c.k_n * std::pow(xi_eq, 1.5);
    const Vec3 zero{}, x_i{};
    Vec3 x_j{16, 0, 0}, v_j{}, spring{}, f{-f0, 0, 0};
    double late = 0;
    for (int step = 0; step < steps; ++step) {
        v_j += (0.5 * dt / mass) * f;
        x_j += dt * v_j;
        ContactForce cf;
        f = Vec3{-f0, 0, 0};
        if (sphere_sphere_contact(c, x_i, x_j, zero, v_j, zero, zero, dt, spring, cf)) f += cf.force_on_j;
        v_j += (0.5 * dt / mass) * f;
        if (!std::isfinite(norm(v_j)) || norm(v_j) > 1e3) return INFINITY;
        if (step >= steps - 500) late = std::max(late, norm(v_j));
    }
    return late;
}

}  // namespace

TEST_CASE("damping cap lets a stiffly damped contact settle at a step where the plain law runs away",
          "[engine][contact]") {
    // The speed scale of the push: √(2 F0 ξ_eq / m) ≈ 0.05.
    const double capped = pressed_grain_speed(true, 5000), plain = pressed_grain_speed(false, 5000);
    INFO("late speed with the cap " << capped << ", without " << plain);
    CHECK(capped < 1e-9);
    CHECK(plain > 1.0);
}

TEST_CASE("damping cap leaves a contact the step resolves as it was and limits the others", "[engine][contact]") {
    const double k_n = 14.2, damping = 10, xi = 0.01, sqrt_xi = 0.1, xi_dot = 1e-3;
    const double c = k_n * sqrt_xi * damping;  // 14.2
    CHECK(hertz_normal_force(k_n, damping, c, xi, sqrt_xi, xi_dot) ==
          hertz_normal_force(k_n, damping, INFINITY, xi, sqrt_xi, xi_dot));
    CHECK(hertz_normal_force(k_n, damping, 0.5 * c, xi, sqrt_xi, xi_dot) ==
          Approx(k_n * sqrt_xi * xi + 0.5 * c * xi_dot).epsilon(1e-14));
    CHECK(hertz_normal_force(k_n, damping, 0.5 * c, xi, sqrt_xi, -1.0) == 0.0);  // still no attraction
}
