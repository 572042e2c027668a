#pragma once
// Unit quaternions (body → lab) and 3×3 rotation matrices for the particle orientations of
// docs/model.md §5.2/§5.3. Particles carry q alone; the beam kernels build R(q) for each beam end
// (21 flops) and multiply the frozen body-frame vectors by it (9 mul + 6 add each instead of two
// quaternion products).
#include <cmath>

#include "rockdem/vec3.hpp"

namespace rockdem {

struct Quat {
    double w = 1, x = 0, y = 0, z = 0;
};

/// Hamilton product a ⊗ b (apply b first, then a).
constexpr Quat operator*(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat normalized(const Quat& q) {
    const double s = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return {q.w * s, q.x * s, q.y * s, q.z * s};
}

/// exp(θ) = (cos(|θ|/2), sin(|θ|/2) θ/|θ|): the rotation by the rotation vector θ (§5.3).
/// Per-step rotations are tiny (|ω|Δt ~ 1e-5), so for half-angles h ≤ 0.05 the Taylor series of
/// cos h and sin(h)/(2h) to h⁸ is used (truncation < h¹⁰/10! ≈ 3e-20): exact in double
/// precision and free of sin, cos and sqrt.
inline Quat exp_map(const Vec3& theta) {
    const double a2 = norm2(theta);
    const double h2 = 0.25 * a2;
    if (h2 <= 0.0025) {
        // Products with the reciprocals 1/k (folded at compile time) instead of divisions by k:
        // same series, last-bit round-off differs.
        constexpr double r12 = 1.0 / 12, r30 = 1.0 / 30, r56 = 1.0 / 56;
        constexpr double r6 = 1.0 / 6, r20 = 1.0 / 20, r42 = 1.0 / 42, r72 = 1.0 / 72;
        const double c = 1 - h2 * 0.5 * (1 - h2 * r12 * (1 - h2 * r30 * (1 - h2 * r56)));
        const double s = 0.5 * (1 - h2 * r6 * (1 - h2 * r20 * (1 - h2 * r42 * (1 - h2 * r72))));
        return {c, theta.x * s, theta.y * s, theta.z * s};
    }
    const double a = std::sqrt(a2);
    const double h = 0.5 * a;
    const double s = std::sin(h) / a;
    return {std::cos(h), theta.x * s, theta.y * s, theta.z * s};
}

/// Row-major rotation matrix R(q), body → lab. 72 bytes.
struct Mat3 {
    double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};

inline Mat3 rotation_matrix(const Quat& q) {
    const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
    const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
    const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
    return {{1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
             2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
             2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)}};
}

/// R v (body → lab).
inline Vec3 apply(const Mat3& r, const Vec3& v) {
    const double* m = r.m;
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z,
            m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
}

/// Rᵀ v (lab → body).
inline Vec3 apply_transpose(const Mat3& r, const Vec3& v) {
    const double* m = r.m;
    return {m[0] * v.x + m[3] * v.y + m[6] * v.z,
            m[1] * v.x + m[4] * v.y + m[7] * v.z,
            m[2] * v.x + m[5] * v.y + m[8] * v.z};
}

/// Rotates v by the rotation vector θ (Rodrigues), for tests and setup code.
inline Vec3 rotate(const Vec3& theta, const Vec3& v) {
    return apply(rotation_matrix(exp_map(theta)), v);
}

}  // namespace rockdem
