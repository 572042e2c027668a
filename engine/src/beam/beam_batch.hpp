#pragma once
// The beam kernel of beam_kernel.hpp on a batch of W consecutive beams at once (xsimd batches of
// doubles; W = 8 with AVX-512, 4 with AVX2, 2 with SSE2, fixed at compile time by the target).
// The same formulas in the same order as the scalar reference; only the small-angle branches
// are taken for the whole batch: `series_ok` says whether every beam of the batch lies inside
// them, and the caller falls back to the scalar kernel when one does not (bending or twist
// angles above ≈ 5.7°: with breaking off, in verification runs, or with Θ_th set above that).
#include <cstddef>
#include <cstdint>

#include "beam/beam_set.hpp"
#include "dynamics/simd.hpp"
#include "dynamics/quaternion.hpp"
#include "rockdem/vec3.hpp"

namespace rockdem::simd {

static_assert(kWidth <= kBeamPadding, "beam columns are padded for batches of at most 8");
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double),
              "particle arrays are loaded as plain doubles");

struct V3 {
    Batch x, y, z;
};
inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(const V3& a, const Batch& s) { return {a.x * s, a.y * s, a.z * s}; }
inline Batch dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Rows of R(q) of W particles.
struct M3 {
    Batch m[9];
};
inline V3 apply(const M3& r, const V3& v) {
    return {r.m[0] * v.x + r.m[1] * v.y + r.m[2] * v.z, r.m[3] * v.x + r.m[4] * v.y + r.m[5] * v.z,
            r.m[6] * v.x + r.m[7] * v.y + r.m[8] * v.z};
}

/// W particles' Vec3 at the ids of W beam ends (load_columns of simd.hpp).
inline V3 gather3(const Vec3* a, const int32_t* ids) {
    Batch c[3];
    load_columns<3>(reinterpret_cast<const double*>(a), 3, ids, c);
    return {c[0], c[1], c[2]};
}
/// R(q) of W particles from their quaternions (rotation_matrix of quaternion.hpp): 32 bytes and
/// 21 flops a particle instead of the stored matrix's 72 bytes.
inline M3 rotation_from(const Quat* q, const int32_t* ids) {
    Batch c[4];
    load_columns<4>(&q->w, 4, ids, c);
    const Batch &w = c[0], &x = c[1], &y = c[2], &z = c[3];
    const Batch xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
    const Batch wx = w * x, wy = w * y, wz = w * z;
    const Batch one(1.0), two(2.0);
    return {{one - two * (yy + zz), two * (xy - wz), two * (xz + wy), two * (xy + wz), one - two * (xx + zz),
             two * (yz - wx), two * (xz - wy), two * (yz + wx), one - two * (xx + yy)}};
}
/// Beam columns c[0..2] at W consecutive slots from s.
inline V3 load3(const double* const c[3], std::size_t s) {
    return {Batch::load_unaligned(c[0] + s), Batch::load_unaligned(c[1] + s), Batch::load_unaligned(c[2] + s)};
}

/// atan_over_t of beam_kernel.hpp (the same Estrin evaluation).
inline Batch atan_over_t(const Batch& u) {
    constexpr double c3 = -1.0 / 3, c5 = 1.0 / 5, c7 = -1.0 / 7, c9 = 1.0 / 9, c11 = -1.0 / 11, c13 = 1.0 / 13,
                     c15 = -1.0 / 15, c17 = 1.0 / 17;
    const Batch u2 = u * u, u4 = u2 * u2;
    const Batch p01 = Batch(1.0) + Batch(c3) * u, p23 = Batch(c5) + Batch(c7) * u;
    const Batch p45 = Batch(c9) + Batch(c11) * u, p67 = Batch(c13) + Batch(c15) * u;
    const Batch p03 = p01 + u2 * p23, p47 = p45 + u2 * p67;
    return p03 + u4 * (p47 + u4 * Batch(c17));
}

struct ChordRotation {
    V3 phi, w;
    Batch angle, c;
    Mask series;  ///< inside the small-angle branch of the scalar chord_rotation
};

inline ChordRotation chord_rotation(const V3& n, const V3& a) {
    ChordRotation r;
    r.w = cross(n, a);
    r.c = dot(n, a);
    const Batch s2 = dot(r.w, r.w);
    r.series = (r.c > Batch(0.0)) & (s2 <= Batch(0.01) * r.c * r.c);
    const Batch ic = Batch(1.0) / r.c;
    const Batch g = atan_over_t(s2 * ic * ic) * ic;
    r.phi = r.w * g;
    r.angle = xsimd::sqrt(s2) * g;
    return r;
}

inline V3 transport_to_chord(const ChordRotation& r, const V3& b) {
    return b * r.c - cross(r.w, b) + r.w * (dot(r.w, b) / (Batch(1.0) + r.c));
}

/// Deformation of §3.3 for W beams (the scalar BeamDeformation, lane by lane).
struct Deformation {
    V3 n;
    Batch L, inv_L, eps;
    V3 phi_i, phi_j;
    Batch theta_i, theta_j, psi;
    Mask series_ok;  ///< every quantity came from the small-angle branches
};

/// a and b: the frame's axis and normal, the same in both ends' body frames (beam_set.hpp).
inline Deformation deformation(const V3& x_i, const V3& x_j, const M3& r_i, const M3& r_j, const V3& a,
                               const V3& b, const Batch& L0) {
    Deformation d;
    const V3 dx = x_j - x_i;
    d.L = xsimd::sqrt(dot(dx, dx));
    d.inv_L = Batch(1.0) / d.L;
    d.n = dx * d.inv_L;
    d.eps = (d.L - L0) / L0;
    const ChordRotation ci = chord_rotation(d.n, apply(r_i, a));
    const ChordRotation cj = chord_rotation(d.n, apply(r_j, a));
    d.phi_i = ci.phi;
    d.phi_j = cj.phi;
    d.theta_i = ci.angle;
    d.theta_j = cj.angle;
    const V3 bi = transport_to_chord(ci, apply(r_i, b));
    const V3 bj = transport_to_chord(cj, apply(r_j, b));
    const Batch y = dot(cross(bi, bj), d.n), x = dot(bi, bj);
    const Mask psi_series = (x > Batch(0.0)) & (y * y <= Batch(0.01) * x * x);
    const Batch t = y / x;
    d.psi = t * atan_over_t(t * t);
    d.series_ok = ci.series & cj.series & psi_series;
    return d;
}

/// The settings of the breaking rule as batches.
struct BreakRuleBatch {
    Batch inv_eps_th, inv_theta_th;
    bool tension_only = false, theta_includes_twist = false;
};

/// (ε_eff/ε_th)² and max(Θ_i, Θ_j)/Θ_th of §3.7 (break_terms of beam_kernel.hpp).
inline void break_terms(const BreakRuleBatch& rule, const Deformation& d, Batch& stretch, Batch& bend) {
    const Batch e = rule.tension_only ? xsimd::select(d.eps < Batch(0.0), Batch(0.0), d.eps) : d.eps;
    Batch ti = d.theta_i, tj = d.theta_j;
    if (rule.theta_includes_twist) {
        ti = xsimd::sqrt(ti * ti + d.psi * d.psi);
        tj = xsimd::sqrt(tj * tj + d.psi * d.psi);
    }
    const Batch s = e * rule.inv_eps_th;
    stretch = s * s;
    bend = xsimd::select(ti > tj, ti, tj) * rule.inv_theta_th;
}

/// Elastic + damping loads of §3.4/§3.6 (beam_rates and beam_loads of beam_kernel.hpp).
struct Loads {
    V3 f_j, t_i, t_j;
};

inline Loads loads(const Deformation& d, const Batch& L0, const Batch& k_a, const Batch& kb4, const Batch& kb2,
                   const Batch& ks6, const Batch& k_t, const V3& v_i, const V3& v_j, const V3& w_i, const V3& w_j,
                   const Batch& beta) {
    const V3 vr = v_j - v_i;
    const V3 w_chord = cross(d.n, vr) * d.inv_L;
    const Batch L_dot = dot(d.n, vr);
    const V3 phi_i_dot = w_i - d.n * dot(w_i, d.n) - w_chord;
    const V3 phi_j_dot = w_j - d.n * dot(w_j, d.n) - w_chord;
    const Batch psi_dot = dot(d.n, w_j - w_i);
    const Batch stretch = (d.L - L0) + beta * L_dot;
    const V3 pi = d.phi_i + phi_i_dot * beta;
    const V3 pj = d.phi_j + phi_j_dot * beta;
    const Batch twist = k_t * (d.psi + beta * psi_dot);
    Loads out;
    out.f_j = d.n * (-(k_a * stretch)) + cross(pi + pj, d.n) * (ks6 * d.inv_L);
    out.t_i = pi * (-kb4) - pj * kb2 + d.n * twist;
    out.t_j = pi * (-kb2) - pj * kb4 - d.n * twist;
    return out;
}

/// U of §3.5 (beam_energy of beam_kernel.hpp, summed).
inline Batch energy(const Deformation& d, const Batch& L0, const Batch& k_a, const Batch& kb4, const Batch& kb2,
                    const Batch& k_t) {
    const Batch dl = d.L - L0;
    return Batch(0.5) * k_a * dl * dl +
           (Batch(0.5) * kb4 * (d.theta_i * d.theta_i + d.theta_j * d.theta_j) + kb2 * dot(d.phi_i, d.phi_j)) +
           Batch(0.5) * k_t * d.psi * d.psi;
}

}  // namespace rockdem::simd
