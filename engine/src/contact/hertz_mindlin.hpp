#pragma once
// Hertz–Mindlin contact kernels (docs/model.md §4.2–§4.4): stateless inline functions of plain
// values, testable without a world, shared by deposition (§2.2) and loading (§6).
//
// API
//   PairCoefficients sphere_pair_coefficients(E_p, ν_p, A, μ, R_i, R_j)   once per pair/list build
//   PairCoefficients wall_coefficients(E_p, ν_p, A, μ, R_i)               rigid wall (floor, cylinder)
//   bool sphere_sphere_contact(c, x_i, x_j, v_i, v_j, ω_i, ω_j, Δt, spring, out, ξ0 = 0)
//        → false (and spring erased) when the pair does not overlap; else fills `out`
//          (force on j; the force on i is −out.force_on_j) and advances the tangential spring.
//   bool sphere_wall_contact(c, ξ, n, v_i, ω_i, Δt, spring, out)
//        n = unit vector from the particle centre towards the wall; out.force_on_j is the
//        force on the PARTICLE here (the wall takes no force), out.torque_i its torque.
//   Vec3 rolling_resistance_torque(μ_r, R_eff, F_n, ω_j − ω_i, ω_reg)  optional, deposition only
//
// The tangential spring `s` (length units, lab frame) is the only contact history; the caller
// stores one Vec3 per contact, zero-initialised, and keeps it while the pair stays in the list.
// Units: lengths R_min, moduli E_b, time τ0. Nothing allocates, nothing throws.
#include <algorithm>
#include <cmath>

#include "rockdem/vec3.hpp"

namespace rockdem::contact {

/// Per-pair constants, precomputed outside the force loop (40 bytes + lever arms).
struct PairCoefficients {
    double k_n = 0;       ///< 2 E_p √R_eff / (3(1−ν_p²)); F_n = k_n (ξ^{3/2} + A √ξ ξ̇)  (§4.2)
    double damping = 0;   ///< A in τ0 (Brilliantov viscoelastic constant)
    double k_t = 0;       ///< 8 G* √R_eff; the tangential stiffness is k_t √ξ  (§4.3)
    double friction = 0;  ///< μ, Coulomb limit |F_t| ≤ μ F_n
    double r_i = 0, r_j = 0;  ///< lever arms R_i, R_j for the contact-point velocity and torques
    /// Largest normal damping coefficient k_n √ξ A the step resolves, m_red/Δt (§4.2): a
    /// stronger damper would reverse the pair's normal velocity within one step.
    double damping_cap = INFINITY;
};

/// What one contact produces. For sphere–sphere, force_on_j acts on j and −force_on_j on i.
struct ContactForce {
    Vec3 force_on_j;
    Vec3 torque_i, torque_j;
    double normal_force = 0;  ///< F_n ≥ 0
    double overlap = 0;       ///< ξ (after the ξ0 offset)
    Vec3 normal;              ///< n, from i to j (sphere–sphere) or particle to wall
    bool sliding = false;     ///< the Coulomb limit was active
};

/// Shear modulus G_p = E_p/(2(1+ν_p)) and the Mindlin G* = G_p/(2(2−ν_p)) for identical
/// materials (§4.3).
inline double mindlin_g_star(double youngs_modulus, double poisson) {
    const double g = youngs_modulus / (2.0 * (1.0 + poisson));
    return g / (2.0 * (2.0 - poisson));
}

inline PairCoefficients sphere_pair_coefficients(double youngs_modulus, double poisson, double damping,
                                                 double friction, double r_i, double r_j) {
    const double r_eff = r_i * r_j / (r_i + r_j);
    PairCoefficients c;
    c.k_n = 2.0 * youngs_modulus * std::sqrt(r_eff) / (3.0 * (1.0 - poisson * poisson));
    c.damping = damping;
    c.k_t = 8.0 * mindlin_g_star(youngs_modulus, poisson) * std::sqrt(r_eff);
    c.friction = friction;
    c.r_i = r_i;
    c.r_j = r_j;
    return c;
}

/// A rigid wall is a sphere of infinite radius and infinite stiffness: R_eff = R_i and both
/// E* and G* double relative to the identical-material pair (§4.4).
inline PairCoefficients wall_coefficients(double youngs_modulus, double poisson, double damping,
                                          double friction, double r_i) {
    PairCoefficients c;
    c.k_n = 4.0 * youngs_modulus * std::sqrt(r_i) / (3.0 * (1.0 - poisson * poisson));
    c.damping = damping;
    c.k_t = 16.0 * mindlin_g_star(youngs_modulus, poisson) * std::sqrt(r_i);
    c.friction = friction;
    c.r_i = r_i;
    c.r_j = 0;
    return c;
}

/// Viscoelastic Hertz normal force (§4.2); max{0,…} forbids attraction at the end of a collision.
/// The damping coefficient k_n √ξ A is limited to `damping_cap` (§4.2).
inline double hertz_normal_force(double k_n, double damping, double damping_cap, double xi, double sqrt_xi,
                                 double xi_dot) {
    const double stiffness = k_n * sqrt_xi;
    if (stiffness * damping <= damping_cap) return std::max(0.0, stiffness * (xi + damping * xi_dot));
    return std::max(0.0, stiffness * xi + damping_cap * xi_dot);
}
inline double hertz_normal_force(double k_n, double damping, double xi, double xi_dot) {
    return hertz_normal_force(k_n, damping, INFINITY, xi, std::sqrt(xi), xi_dot);
}

/// Mindlin spring with Luding rotation and Coulomb limit (§4.3). `v_c` is the relative velocity
/// of the contact points (j relative to i), `n` the contact normal, `sqrt_xi` = √ξ (computed once
/// for both forces). Returns F_t acting on j.
inline Vec3 mindlin_tangential_force(const PairCoefficients& c, double sqrt_xi, double normal_force,
                                     const Vec3& n, const Vec3& v_c, double dt, Vec3& spring,
                                     bool& sliding) {
    const Vec3 v_t = v_c - dot(v_c, n) * n;
    // Rotate the stored spring into the current tangent plane, keeping its length (Luding),
    // so that rigid rotation of the pair does not create or destroy tangential force.
    const double len_old2 = norm2(spring);
    Vec3 s = spring - dot(spring, n) * n;
    const double len_new2 = norm2(s);
    if (len_new2 > 0.0) s *= std::sqrt(len_old2 / len_new2);
    s += dt * v_t;
    const double k_t = c.k_t * sqrt_xi;
    Vec3 f_t = -k_t * s;
    const double limit = c.friction * normal_force;
    const double f_t2 = norm2(f_t);
    sliding = f_t2 > limit * limit;
    if (sliding) {
        const double scale = f_t2 > 0.0 ? limit / std::sqrt(f_t2) : 0.0;
        f_t *= scale;
        s = (k_t > 0.0) ? (-1.0 / k_t) * f_t : Vec3{};
    }
    spring = s;
    return f_t;
}

/// Sphere–sphere contact. `xi_offset` = ξ0 for formerly bonded pairs (§4.1), else 0.
inline bool sphere_sphere_contact(const PairCoefficients& c, const Vec3& x_i, const Vec3& x_j,
                                  const Vec3& v_i, const Vec3& v_j, const Vec3& w_i, const Vec3& w_j,
                                  double dt, Vec3& spring, ContactForce& out, double xi_offset = 0.0) {
    const Vec3 d = x_j - x_i;
    const double dist2 = norm2(d);
    const double reach = c.r_i + c.r_j - xi_offset;
    if (dist2 >= reach * reach || dist2 == 0.0) {
        spring = Vec3{};  // the contact opened: erase its history
        return false;
    }
    const double dist = std::sqrt(dist2);
    const Vec3 n = d / dist;
    const double xi = reach - dist;
    const Vec3 dv = v_j - v_i;
    const double xi_dot = -dot(n, dv);
    const double sqrt_xi = std::sqrt(xi);
    const double f_n = hertz_normal_force(c.k_n, c.damping, c.damping_cap, xi, sqrt_xi, xi_dot);
    const Vec3 v_c = dv - cross(c.r_i * w_i + c.r_j * w_j, n);
    bool sliding = false;
    const Vec3 f_t = mindlin_tangential_force(c, sqrt_xi, f_n, n, v_c, dt, spring, sliding);
    out.force_on_j = f_n * n + f_t;
    out.torque_j = cross(-c.r_j * n, f_t);
    out.torque_i = cross(c.r_i * n, -f_t);
    out.normal_force = f_n;
    out.overlap = xi;
    out.normal = n;
    out.sliding = sliding;
    return true;
}

/// Sphere–wall contact with overlap ξ and unit normal n pointing from the particle into the
/// wall. The wall is at rest; out.force_on_j is the force on the particle.
inline bool sphere_wall_contact(const PairCoefficients& c, double xi, const Vec3& n, const Vec3& v_i,
                                const Vec3& w_i, double dt, Vec3& spring, ContactForce& out) {
    if (xi <= 0.0) {
        spring = Vec3{};
        return false;
    }
    // Treat the wall as body j with v_j = ω_j = 0.
    const double xi_dot = dot(n, v_i);
    const double sqrt_xi = std::sqrt(xi);
    const double f_n = hertz_normal_force(c.k_n, c.damping, c.damping_cap, xi, sqrt_xi, xi_dot);
    const Vec3 v_c = -v_i - cross(c.r_i * w_i, n);
    bool sliding = false;
    const Vec3 f_t = mindlin_tangential_force(c, sqrt_xi, f_n, n, v_c, dt, spring, sliding);  // on the wall
    out.force_on_j = -(f_n * n + f_t);
    out.torque_i = cross(c.r_i * n, -f_t);
    out.torque_j = Vec3{};
    out.normal_force = f_n;
    out.overlap = xi;
    out.normal = n;
    out.sliding = sliding;
    return true;
}

/// Constant-torque rolling resistance (deposition only, §2.2 knob μ_r): a torque of magnitude
/// μ_r R_eff F_n opposing the relative rolling velocity ω_rel = ω_j − ω_i, returned for j (i gets
/// the negative). Below ω_reg the torque is scaled down linearly so that it cannot flip the
/// sign of ω_rel within one explicit step (the classical chatter of the constant-torque model).
inline Vec3 rolling_resistance_torque(double mu_r, double r_eff, double normal_force, const Vec3& w_rel,
                                      double w_reg) {
    const double w = norm(w_rel);
    if (w == 0.0 || mu_r == 0.0) return {};
    const double magnitude = mu_r * r_eff * normal_force * std::min(1.0, w / w_reg);
    return (-magnitude / w) * w_rel;
}

}  // namespace rockdem::contact
