#pragma once
// The beam between two bonded spheres as stateless inline functions of plain values
// (docs/model.md §3.3–§3.7): co-rotational total kinematics, forces and torques (Euler–Bernoulli
// or Timoshenko), Rayleigh-β damping, elastic energy and the breaking rule. No world, no
// arrays: the beam stage feeds it one beam at a time and the unit tests call it directly.
#include <cmath>

#include "dynamics/quaternion.hpp"
#include "rockdem/vec3.hpp"

namespace rockdem {

/// Per-beam stiffnesses precomputed once at bonding (§3.4 shorthands).
/// k_a = E A/L0, kb4 = f K_b (4+Φ_s), kb2 = f K_b (2−Φ_s), ks6 = 6 f K_b, k_t = G J/L0.
struct BeamStiffness {
    double k_a = 0, kb4 = 0, kb2 = 0, ks6 = 0, k_t = 0;
};

/// An Euler–Bernoulli beam's k_b2 and k_s6 from its k_b4 (2EI/L0 and 6EI/L0 against 4EI/L0, §3.4):
/// exact scalings, so a beam set stores k_b4 alone. T: double or a batch of doubles.
template <class T>
T euler_bernoulli_kb2(const T& kb4) { return kb4 * 0.5; }
template <class T>
T euler_bernoulli_ks6(const T& kb4) { return kb4 * 1.5; }

/// Stiffnesses of a circular beam of radius r_b and rest length L0 (§3.1, §3.2, §3.4).
inline BeamStiffness beam_stiffness(double r_b, double L0, double E, double nu, bool timoshenko) {
    constexpr double pi = 3.14159265358979323846;
    const double A = pi * r_b * r_b;
    const double I = pi * r_b * r_b * r_b * r_b / 4;
    const double J = 2 * I;
    const double G = E / (2 * (1 + nu));
    const double Kb = E * I / L0;
    if (!timoshenko) {
        const double kb4 = 4 * Kb;
        return {E * A / L0, kb4, euler_bernoulli_kb2(kb4), euler_bernoulli_ks6(kb4), G * J / L0};
    }
    const double kappa = 6 * (1 + nu) / (7 + 6 * nu);
    const double phi_s = 12 * E * I / (kappa * G * A * L0 * L0);
    const double f = 1 / (1 + phi_s);
    return {E * A / L0, f * Kb * (4 + phi_s), f * Kb * (2 - phi_s), 6 * f * Kb, G * J / L0};
}

/// The beam's frozen body-frame vectors (§3.3): axis a and reference normal b in each
/// particle's body frame.
struct BeamFrame {
    Vec3 a_i, a_j, b_i, b_j;
};

/// Frame at bonding from the two centres and the current rotations R(q_i), R(q_j).
inline BeamFrame beam_frame(const Vec3& x_i, const Vec3& x_j, const Mat3& r_i, const Mat3& r_j) {
    const Vec3 d = x_j - x_i;
    const Vec3 n0 = d / norm(d);
    const Vec3 t = std::fabs(n0.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 e0 = cross(n0, t);
    e0 = e0 / norm(e0);
    return {apply_transpose(r_i, n0), apply_transpose(r_j, n0), apply_transpose(r_i, e0),
            apply_transpose(r_j, e0)};
}

/// The deformation measures of §3.3 at one configuration.
struct BeamDeformation {
    Vec3 n;                 ///< current chord direction (x_j − x_i)/L
    double L = 0;           ///< current centre distance
    double inv_L = 0;       ///< 1/L: one division shared by n, the chord spin and the shear force
    double eps = 0;         ///< ε = (L − L0)/L0
    Vec3 phi_i, phi_j;      ///< end rotations relative to the chord, ⟂ n, radians
    double theta_i = 0, theta_j = 0;  ///< |φ_i|, |φ_j|
    double psi = 0;         ///< twist of end j relative to end i about n, radians
};

/// atan(t)/t as a function of u = t² for |t| ≤ 0.1 (u ≤ 0.01): the alternating series to u⁸,
/// truncation error < u⁹/19 < 1e-19, i.e. exact in double precision. Beams live at angles below
/// Θ_th = 0.035 rad, so the hot path never calls atan2 (≈ 3 calls per beam otherwise).
inline double atan_over_t(double u) {
    // constexpr so that the coefficients are folded even under -frounding-math (which CGAL
    // imposes on the files that use it): otherwise each is a runtime division.
    constexpr double c3 = -1.0 / 3, c5 = 1.0 / 5, c7 = -1.0 / 7, c9 = 1.0 / 9, c11 = -1.0 / 11, c13 = 1.0 / 13,
                     c15 = -1.0 / 15, c17 = 1.0 / 17;
    // Estrin's scheme rather than Horner: the series sits on the longest dependency chain of the
    // beam (it feeds φ, the transport of b and the twist), and Estrin halves its depth from
    // eight dependent FMAs to four. Same polynomial; round-off differs in the last bit.
    const double u2 = u * u, u4 = u2 * u2;
    const double p01 = 1 + c3 * u, p23 = c5 + c7 * u, p45 = c9 + c11 * u, p67 = c13 + c15 * u;
    const double p03 = p01 + u2 * p23, p47 = p45 + u2 * p67;
    return p03 + u4 * (p47 + u4 * c17);
}

/// atan2(y, x), through the series when x > 0 and |y| ≤ 0.1 x.
inline double small_atan2(double y, double x) {
    if (x > 0 && y * y <= 0.01 * x * x) {
        const double t = y / x;
        return t * atan_over_t(t * t);
    }
    return std::atan2(y, x);
}

/// rotvec(n → a) = (n×a)/|n×a| · atan2(|n×a|, n·a), with the series n×a for tiny angles.
/// Also returns w = n×a, c = n·a for the transport of the reference normal.
struct ChordRotation {
    Vec3 phi, w;
    double angle = 0, c = 1;
};

inline ChordRotation chord_rotation(const Vec3& n, const Vec3& a) {
    ChordRotation r;
    r.w = cross(n, a);
    r.c = dot(n, a);
    const double s2 = norm2(r.w);
    if (r.c > 0 && s2 <= 0.01 * r.c * r.c) {
        // θ/s = atan(t)/(t c) with t = s/c: no sqrt or atan2 needed for φ. One reciprocal 1/c
        // instead of two dependent divisions (round-off differs from s2/c²/c in the last bit).
        const double ic = 1 / r.c;
        const double g = atan_over_t(s2 * ic * ic) * ic;
        r.phi = r.w * g;
        r.angle = std::sqrt(s2) * g;
    } else {
        const double s = std::sqrt(s2);
        r.angle = std::atan2(s, r.c);
        r.phi = r.w * (r.angle / s);
    }
    return r;
}

/// Rot(−φ) b: carries the reference normal b with the smallest rotation that takes the end
/// tangent a onto the chord n (Rodrigues with sin = |w|, cos = c; no trigonometry needed).
inline Vec3 transport_to_chord(const ChordRotation& r, const Vec3& b) {
    return b * r.c - cross(r.w, b) + r.w * (dot(r.w, b) / (1 + r.c));
}

inline BeamDeformation beam_deformation(const Vec3& x_i, const Vec3& x_j, const Mat3& r_i,
                                        const Mat3& r_j, const BeamFrame& frame, double L0) {
    BeamDeformation d;
    const Vec3 dx = x_j - x_i;
    d.L = norm(dx);
    d.inv_L = 1 / d.L;
    d.n = dx * d.inv_L;
    d.eps = (d.L - L0) / L0;
    const ChordRotation ci = chord_rotation(d.n, apply(r_i, frame.a_i));
    const ChordRotation cj = chord_rotation(d.n, apply(r_j, frame.a_j));
    d.phi_i = ci.phi;
    d.phi_j = cj.phi;
    d.theta_i = ci.angle;
    d.theta_j = cj.angle;
    const Vec3 bi = transport_to_chord(ci, apply(r_i, frame.b_i));
    const Vec3 bj = transport_to_chord(cj, apply(r_j, frame.b_j));
    d.psi = small_atan2(dot(cross(bi, bj), d.n), dot(bi, bj));
    return d;
}

/// Deformation rates of §3.6 from the particle velocities.
struct BeamRates {
    double L_dot = 0;
    Vec3 phi_i_dot, phi_j_dot;
    double psi_dot = 0;
};

inline BeamRates beam_rates(const BeamDeformation& d, const Vec3& v_i, const Vec3& v_j,
                            const Vec3& w_i, const Vec3& w_j) {
    const Vec3 vr = v_j - v_i;
    const Vec3 w_chord = cross(d.n, vr) * d.inv_L;
    BeamRates r;
    r.L_dot = dot(d.n, vr);
    r.phi_i_dot = w_i - d.n * dot(w_i, d.n) - w_chord;
    r.phi_j_dot = w_j - d.n * dot(w_j, d.n) - w_chord;
    r.psi_dot = dot(d.n, w_j - w_i);
    return r;
}

/// Force on j (the force on i is its negative) and torques on i and j.
struct BeamLoads {
    Vec3 f_j, t_i, t_j;
};

/// §3.4 with (L − L0, φ_i, φ_j, ψ) + β·(L̇, φ̇_i, φ̇_j, ψ̇): elastic plus damping in one pass,
/// since both use the same linear map (§3.6).
inline BeamLoads beam_loads(const BeamStiffness& k, const BeamDeformation& d, double L0,
                            const BeamRates& r, double beta) {
    const double stretch = (d.L - L0) + beta * r.L_dot;
    const Vec3 pi = d.phi_i + r.phi_i_dot * beta;
    const Vec3 pj = d.phi_j + r.phi_j_dot * beta;
    const double twist = k.k_t * (d.psi + beta * r.psi_dot);
    BeamLoads out;
    out.f_j = d.n * (-k.k_a * stretch) + cross(pi + pj, d.n) * (k.ks6 * d.inv_L);
    out.t_i = pi * (-k.kb4) - pj * k.kb2 + d.n * twist;
    out.t_j = pi * (-k.kb2) - pj * k.kb4 - d.n * twist;
    return out;
}

/// Elastic energy parts of §3.5 (axial, bending, torsion).
struct BeamEnergy {
    double axial = 0, bend = 0, torsion = 0;
    double total() const { return axial + bend + torsion; }
};

inline BeamEnergy beam_energy(const BeamStiffness& k, const BeamDeformation& d, double L0) {
    const double dl = d.L - L0;
    return {0.5 * k.k_a * dl * dl,
            0.5 * k.kb4 * (d.theta_i * d.theta_i + d.theta_j * d.theta_j) + k.kb2 * dot(d.phi_i, d.phi_j),
            0.5 * k.k_t * d.psi * d.psi};
}

/// The breaking rule of §3.7 with its switches; thresholds in radians.
struct BreakRule {
    double eps_th = 0.003;
    double theta_th = 0.03490658503988659;  ///< 2° in radians
    bool tension_only = false;
    bool theta_includes_twist = false;
};

struct BreakTerms {
    double stretch = 0;  ///< (ε_eff/ε_th)²
    double bend = 0;     ///< max(Θ_i, Θ_j)/Θ_th
    double value() const { return stretch + bend; }
    bool breaks() const { return stretch + bend > 1; }
};

inline BreakTerms break_terms(const BreakRule& rule, const BeamDeformation& d) {
    const double e = rule.tension_only && d.eps < 0 ? 0.0 : d.eps;
    double ti = d.theta_i, tj = d.theta_j;
    if (rule.theta_includes_twist) {
        ti = std::sqrt(ti * ti + d.psi * d.psi);
        tj = std::sqrt(tj * tj + d.psi * d.psi);
    }
    const double s = e / rule.eps_th;
    // A plain max, not std::fmax: fmax is a libm call that clobbers every vector register of
    // the beam loop. (NaN angles cannot reach here unnoticed: the integrator's finiteness probe
    // stops the run.)
    return {s * s, (ti > tj ? ti : tj) / rule.theta_th};
}

}  // namespace rockdem
