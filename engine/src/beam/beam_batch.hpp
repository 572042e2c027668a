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

static_assert(kWidth <= kBeamPadding, "beam columns are padded for a batch at any slot");
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double),
              "particle arrays are loaded as plain doubles");

/// Vectors and 3×3 matrices of batches: B is a batch of doubles (Batch) or of floats (FBatch, the
/// single-precision kernel of beam_batch_single.hpp); the formulas below serve both.
template <class B>
struct V3T {
    B x, y, z;
};
using V3 = V3T<Batch>;
template <class B>
inline V3T<B> operator+(const V3T<B>& a, const V3T<B>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class B>
inline V3T<B> operator-(const V3T<B>& a, const V3T<B>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class B>
inline V3T<B> operator*(const V3T<B>& a, const B& s) { return {a.x * s, a.y * s, a.z * s}; }
template <class B>
inline B dot(const V3T<B>& a, const V3T<B>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class B>
inline V3T<B> cross(const V3T<B>& a, const V3T<B>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Rows of R(q) of W particles.
template <class B>
struct M3T {
    B m[9];
};
using M3 = M3T<Batch>;
template <class B>
inline V3T<B> apply(const M3T<B>& r, const V3T<B>& v) {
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

/// A constant as a batch of B's precision.
template <class B>
inline B constant(double v) { return B(static_cast<typename B::value_type>(v)); }

/// atan_over_t of beam_kernel.hpp (the same Estrin evaluation). In single precision the terms
/// past u⁴ are below its rounding (u ≤ 0.01) and cost four FMAs: harmless, kept for one formula.
template <class B>
inline B atan_over_t(const B& u) {
    constexpr double c3 = -1.0 / 3, c5 = 1.0 / 5, c7 = -1.0 / 7, c9 = 1.0 / 9, c11 = -1.0 / 11, c13 = 1.0 / 13,
                     c15 = -1.0 / 15, c17 = 1.0 / 17;
    const B u2 = u * u, u4 = u2 * u2;
    const B p01 = constant<B>(1.0) + constant<B>(c3) * u, p23 = constant<B>(c5) + constant<B>(c7) * u;
    const B p45 = constant<B>(c9) + constant<B>(c11) * u, p67 = constant<B>(c13) + constant<B>(c15) * u;
    const B p03 = p01 + u2 * p23, p47 = p45 + u2 * p67;
    return p03 + u4 * (p47 + u4 * constant<B>(c17));
}

template <class B>
struct ChordRotationT {
    V3T<B> phi, w;
    B angle, c;
    typename B::batch_bool_type series;  ///< inside the small-angle branch of the scalar chord_rotation
};
using ChordRotation = ChordRotationT<Batch>;

/// The chord rotation from w = n × a and c = n · a (the scalar chord_rotation's series branch).
template <class B>
inline ChordRotationT<B> chord_rotation_from(const V3T<B>& w, const B& c) {
    ChordRotationT<B> r;
    r.w = w;
    r.c = c;
    const B s2 = dot(r.w, r.w);
    r.series = (r.c > constant<B>(0.0)) & (s2 <= constant<B>(0.01) * r.c * r.c);
    const B ic = constant<B>(1.0) / r.c;
    const B g = atan_over_t(s2 * ic * ic) * ic;
    r.phi = r.w * g;
    r.angle = xsimd::sqrt(s2) * g;
    return r;
}

inline ChordRotation chord_rotation(const V3& n, const V3& a) { return chord_rotation_from(cross(n, a), dot(n, a)); }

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
template <class B>
struct BreakRuleT {
    B inv_eps_th, inv_theta_th;
    bool tension_only = false, theta_includes_twist = false;
};
using BreakRuleBatch = BreakRuleT<Batch>;

/// (ε_eff/ε_th)² and max(Θ_i, Θ_j)/Θ_th of §3.7 (break_terms of beam_kernel.hpp); D: a
/// deformation of batches B (Deformation, or SingleDeformation of beam_batch_single.hpp).
template <class B, class D>
inline void break_terms(const BreakRuleT<B>& rule, const D& d, B& stretch, B& bend) {
    const B zero = constant<B>(0.0);
    const B e = rule.tension_only ? xsimd::select(d.eps < zero, zero, d.eps) : d.eps;
    B ti = d.theta_i, tj = d.theta_j;
    if (rule.theta_includes_twist) {
        ti = xsimd::sqrt(ti * ti + d.psi * d.psi);
        tj = xsimd::sqrt(tj * tj + d.psi * d.psi);
    }
    const B s = e * rule.inv_eps_th;
    stretch = s * s;
    bend = xsimd::select(ti > tj, ti, tj) * rule.inv_theta_th;
}

/// Elastic + damping loads of §3.4/§3.6 (beam_rates and beam_loads of beam_kernel.hpp).
template <class B>
struct LoadsT {
    V3T<B> f_j, t_i, t_j;
};
using Loads = LoadsT<Batch>;

/// beam_loads of beam_kernel.hpp from the deformation (dl = L − L0) and its rates.
template <class B>
inline LoadsT<B> combined_loads(const V3T<B>& n, const B& inv_L, const B& dl, const V3T<B>& phi_i,
                                const V3T<B>& phi_j, const B& psi, const B& L_dot, const V3T<B>& phi_i_dot,
                                const V3T<B>& phi_j_dot, const B& psi_dot, const B& k_a, const B& kb4, const B& kb2,
                                const B& ks6, const B& k_t, const B& beta) {
    const B stretch = dl + beta * L_dot;
    const V3T<B> pi = phi_i + phi_i_dot * beta;
    const V3T<B> pj = phi_j + phi_j_dot * beta;
    const B twist = k_t * (psi + beta * psi_dot);
    LoadsT<B> out;
    out.f_j = n * (-(k_a * stretch)) + cross(pi + pj, n) * (ks6 * inv_L);
    out.t_i = pi * (-kb4) - pj * kb2 + n * twist;
    out.t_j = pi * (-kb2) - pj * kb4 - n * twist;
    return out;
}

inline Loads loads(const Deformation& d, const Batch& L0, const Batch& k_a, const Batch& kb4, const Batch& kb2,
                   const Batch& ks6, const Batch& k_t, const V3& v_i, const V3& v_j, const V3& w_i, const V3& w_j,
                   const Batch& beta) {
    const V3 vr = v_j - v_i;
    const V3 w_chord = cross(d.n, vr) * d.inv_L;
    const Batch L_dot = dot(d.n, vr);
    const V3 phi_i_dot = w_i - d.n * dot(w_i, d.n) - w_chord;
    const V3 phi_j_dot = w_j - d.n * dot(w_j, d.n) - w_chord;
    const Batch psi_dot = dot(d.n, w_j - w_i);
    return combined_loads(d.n, d.inv_L, d.L - L0, d.phi_i, d.phi_j, d.psi, L_dot, phi_i_dot, phi_j_dot, psi_dot, k_a,
                          kb4, kb2, ks6, k_t, beta);
}

/// U of §3.5 from dl = L − L0 (beam_energy of beam_kernel.hpp, summed).
template <class B, class D>
inline B energy_of(const D& d, const B& dl, const B& k_a, const B& kb4, const B& kb2, const B& k_t) {
    const B half = constant<B>(0.5);
    return half * k_a * dl * dl +
           (half * kb4 * (d.theta_i * d.theta_i + d.theta_j * d.theta_j) + kb2 * dot(d.phi_i, d.phi_j)) +
           half * k_t * d.psi * d.psi;
}
inline Batch energy(const Deformation& d, const Batch& L0, const Batch& k_a, const Batch& kb4, const Batch& kb2,
                    const Batch& k_t) {
    return energy_of(d, d.L - L0, k_a, kb4, kb2, k_t);
}

}  // namespace rockdem::simd
