#pragma once
// The batched beam kernel in single precision: 2W beams per batch of floats (16 with AVX-512),
// twice the beams per instruction of beam_batch.hpp. Rounding to float (relative 6e-8) is done
// only after the differences that cancel have been taken in double, and every small quantity
// is formed from small quantities, so that its error is relative to itself and not to the
// unit vectors and distances it is the difference of:
// - the chord's change since bonding, u = x_j − x_i − L0 a, is taken in double from the
//   double positions; the stretch is then L − L0 = (2 L0 a·u + u·u)/(L + L0), and n × a = (u × a)/L
//   (a is the bonding chord's direction, the axis in both body frames, beam_set.hpp);
// - the ends' axes and normals are a + (R − I) a and b + (R − I) b, with R − I built from the
//   quaternion's products (no 1 − 2(y² + z²) that would round away a small rotation);
// - cos of the chord angle is 1 − |n − R a|²/2, and the twist's sine comes from b × (β_j − β_i)
//   + β_i × β_j with β the small change of the transported normal;
// - relative velocities and spins are differences of doubles.
// Loads are added into the double particle buffers, in slot order (beam_stage.cpp); beams near
// the breaking threshold are decided by the double reference kernel there.
#include <cstddef>
#include <cstdint>

#include "beam/beam_batch.hpp"

namespace rockdem::simd {

using FBatch = xsimd::batch<float>;
using FMask = FBatch::batch_bool_type;
inline constexpr std::size_t kFloatWidth = FBatch::size;
static_assert(kFloatWidth == 2 * kWidth, "a register holds twice as many floats as doubles");
static_assert(kFloatWidth <= kBeamPadding, "beam columns are padded for a float batch at any slot");
using FV3 = V3T<FBatch>;
using FM3 = M3T<FBatch>;

/// Two batches of doubles (lanes 0..W−1, W..2W−1) as one batch of floats, rounded to nearest.
inline FBatch to_float(const Batch& lo, const Batch& hi) {
#if XSIMD_WITH_AVX512F
    const __m512d joined = _mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(_mm512_cvtpd_ps(lo))),
                                              _mm256_castps_pd(_mm512_cvtpd_ps(hi)), 1);
    return _mm512_castpd_ps(joined);
#elif XSIMD_WITH_AVX
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(lo)), _mm256_cvtpd_ps(hi), 1);
#else
    alignas(64) double d[kFloatWidth];
    alignas(64) float f[kFloatWidth];
    lo.store_aligned(d);
    hi.store_aligned(d + kWidth);
    for (std::size_t l = 0; l < kFloatWidth; ++l) f[l] = static_cast<float>(d[l]);
    return FBatch::load_aligned(f);
#endif
}
inline FV3 to_float(const V3& lo, const V3& hi) { return {to_float(lo.x, hi.x), to_float(lo.y, hi.y), to_float(lo.z, hi.z)}; }

/// Lanes 0..W−1 and W..2W−1 of a batch of floats as doubles (exact).
inline void to_double(const FBatch& f, double* out) {
#if XSIMD_WITH_AVX512F
    _mm512_store_pd(out, _mm512_cvtps_pd(_mm512_castps512_ps256(f)));
    _mm512_store_pd(out + kWidth, _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(f), 1))));
#else
    alignas(64) float v[kFloatWidth];
    f.store_aligned(v);
    for (std::size_t l = 0; l < kFloatWidth; ++l) out[l] = static_cast<double>(v[l]);
#endif
}

/// A double column at 2W consecutive slots from s, as floats.
inline FBatch load_float(const double* c, std::size_t s) {
    return to_float(Batch::load_unaligned(c + s), Batch::load_unaligned(c + s + kWidth));
}
inline FV3 load3_float(const double* const c[3], std::size_t s) {
    return {load_float(c[0], s), load_float(c[1], s), load_float(c[2], s)};
}

/// R(q) − I of the 2W particles at ids (rotation_from of beam_batch.hpp less the identity): every
/// entry is a product with the vector part, so a small rotation keeps its relative precision.
inline FM3 rotation_minus_identity(const Quat* q, const int32_t* ids) {
    Batch lo[4], hi[4];
    load_columns<4>(&q->w, 4, ids, lo);
    load_columns<4>(&q->w, 4, ids + kWidth, hi);
    const FBatch w = to_float(lo[0], hi[0]), x = to_float(lo[1], hi[1]), y = to_float(lo[2], hi[2]),
                 z = to_float(lo[3], hi[3]);
    const FBatch xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
    const FBatch wx = w * x, wy = w * y, wz = w * z;
    const FBatch two(2.0f);
    return {{-two * (yy + zz), two * (xy - wz), two * (xz + wy), two * (xy + wz), -two * (xx + zz), two * (yz - wx),
             two * (xz - wy), two * (yz + wx), -two * (xx + yy)}};
}

/// What the single-precision deformation reads for 2W beams.
struct SingleInput {
    FV3 u;         ///< x_j − x_i − L0 a (taken in double)
    FV3 a, b;      ///< the frame's axis and normal (beam_set.hpp)
    FBatch L0;
    FM3 d_i, d_j;  ///< R(q_i) − I, R(q_j) − I
};

/// Deformation of §3.3 for 2W beams; dl = L − L0 kept apart from L (the stretch's precision).
struct SingleDeformation {
    FV3 n;
    FBatch L, inv_L, dl, eps;
    FV3 phi_i, phi_j;
    FBatch theta_i, theta_j, psi;
    FMask series_ok;
};

/// One end: the chord rotation that takes its axis a + D a onto n, and β = Rot(−φ)(b + D b) − b.
struct SingleEnd {
    ChordRotationT<FBatch> rot;
    FV3 beta;
};

inline SingleEnd single_end(const SingleInput& in, const FM3& d_end, const FV3& n, const FV3& n_minus_a,
                            const FV3& n_cross_a) {
    const FV3 da = apply(d_end, in.a);
    const FV3 e = n_minus_a - da;                  // n − R a
    const FBatch c_minus_1 = FBatch(-0.5f) * dot(e, e);  // n·R a − 1 of two unit vectors
    SingleEnd end;
    end.rot = chord_rotation_from(n_cross_a + cross(n, da), FBatch(1.0f) + c_minus_1);
    const FV3 db = apply(d_end, in.b);
    const FV3 rb = in.b + db;  // R b; only multiplied by the small w below
    // transport_to_chord(rot, b + db) − b, the terms of size 1 cancelled by hand.
    const V3T<FBatch>& w = end.rot.w;
    end.beta = in.b * c_minus_1 + db * end.rot.c - cross(w, rb) + w * (dot(w, rb) / (FBatch(2.0f) + c_minus_1));
    return end;
}

inline SingleDeformation deformation(const SingleInput& in) {
    SingleDeformation d;
    const FBatch au = dot(in.a, in.u);
    const FBatch l2_minus_l02 = in.L0 * (au + au) + dot(in.u, in.u);  // L² − L0², |a| = 1
    d.L = xsimd::sqrt(in.L0 * in.L0 + l2_minus_l02);
    d.inv_L = FBatch(1.0f) / d.L;
    d.dl = l2_minus_l02 / (d.L + in.L0);
    d.eps = d.dl / in.L0;
    d.n = (in.a * in.L0 + in.u) * d.inv_L;
    const FV3 n_minus_a = (in.u - in.a * d.dl) * d.inv_L;
    const FV3 n_cross_a = cross(in.u, in.a) * d.inv_L;
    const SingleEnd ei = single_end(in, in.d_i, d.n, n_minus_a, n_cross_a);
    const SingleEnd ej = single_end(in, in.d_j, d.n, n_minus_a, n_cross_a);
    d.phi_i = ei.rot.phi;
    d.phi_j = ej.rot.phi;
    d.theta_i = ei.rot.angle;
    d.theta_j = ej.rot.angle;
    // (b + β_i) × (b + β_j) = b × (β_j − β_i) + β_i × β_j
    const FBatch y = dot(cross(in.b, ej.beta - ei.beta) + cross(ei.beta, ej.beta), d.n);
    const FBatch x = dot(in.b + ei.beta, in.b + ej.beta);
    const FMask psi_series = (x > FBatch(0.0f)) & (y * y <= FBatch(0.01f) * x * x);
    const FBatch t = y / x;
    d.psi = t * atan_over_t(t * t);
    d.series_ok = ei.rot.series & ej.rot.series & psi_series;
    return d;
}

/// Elastic + damping loads of §3.4/§3.6 from the relative velocity vr = v_j − v_i, the spin w_i
/// and the relative spin dw = w_j − w_i (beam_rates and beam_loads of beam_kernel.hpp).
inline LoadsT<FBatch> loads(const SingleDeformation& d, const FBatch& k_a, const FBatch& kb4, const FBatch& kb2,
                            const FBatch& ks6, const FBatch& k_t, const FV3& vr, const FV3& w_i, const FV3& dw,
                            const FBatch& beta) {
    const FV3 w_chord = cross(d.n, vr) * d.inv_L;
    const FBatch L_dot = dot(d.n, vr);
    const FV3 phi_i_dot = w_i - d.n * dot(w_i, d.n) - w_chord;
    const FBatch psi_dot = dot(d.n, dw);
    const FV3 phi_j_dot = phi_i_dot + dw - d.n * psi_dot;  // end j's formula with w_j = w_i + dw
    return combined_loads(d.n, d.inv_L, d.dl, d.phi_i, d.phi_j, d.psi, L_dot, phi_i_dot, phi_j_dot, psi_dot, k_a, kb4,
                          kb2, ks6, k_t, beta);
}

}  // namespace rockdem::simd
