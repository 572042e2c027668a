#pragma once
// The sphere–sphere Hertz–Mindlin kernel of hertz_mindlin.hpp (§4.2–§4.3) for W touching pairs
// at once (simd.hpp batches): the same formulas, lane by lane, so each lane equals the scalar
// sphere_sphere_contact up to the rounding of fused multiply-adds (tests/engine/contact).
//
// API
//   PairLanes in;   in.k_n … in.damping_cap, in.reach (R_i + R_j − ξ0), in.d = x_j − x_i, in.dv = v_j − v_i,
//                   in.w_i, in.w_j, in.spring (the stored tangential springs)
//   ContactLanes out = sphere_sphere_contact_batch(in, Δt);   out.spring is the advanced spring
// Precondition: every lane touches (0 < |d|² < reach²); the caller sorts out the others with
// the scalar distance test. Nothing allocates, nothing throws.
#include "dynamics/simd.hpp"

namespace rockdem::contact {

struct PairLanes {
    simd::Batch k_n, damping, k_t, friction, r_i, r_j, damping_cap, reach;
    simd::Batch d[3], dv[3], w_i[3], w_j[3], spring[3];
};

struct ContactLanes {
    simd::Batch force_on_j[3], torque_i[3], torque_j[3], spring[3];
    simd::Batch normal_force;
};

inline ContactLanes sphere_sphere_contact_batch(const PairLanes& in, double dt) {
    using simd::Batch;
    const Batch zero(0.0);
    const Batch dist = xsimd::sqrt(in.d[0] * in.d[0] + in.d[1] * in.d[1] + in.d[2] * in.d[2]);
    const Batch n[3] = {in.d[0] / dist, in.d[1] / dist, in.d[2] / dist};
    auto dot = [](const Batch* a, const Batch* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const Batch xi = in.reach - dist;
    const Batch xi_dot = -dot(n, in.dv);
    const Batch sqrt_xi = xsimd::sqrt(xi);
    const Batch stiffness = in.k_n * sqrt_xi;
    const Batch resolved = xsimd::max(zero, stiffness * (xi + in.damping * xi_dot));
    const Batch capped = xsimd::max(zero, stiffness * xi + in.damping_cap * xi_dot);
    const Batch f_n = xsimd::select(stiffness * in.damping <= in.damping_cap, resolved, capped);
    // v_c = dv − (R_i ω_i + R_j ω_j) × n
    const Batch a[3] = {in.r_i * in.w_i[0] + in.r_j * in.w_j[0], in.r_i * in.w_i[1] + in.r_j * in.w_j[1],
                        in.r_i * in.w_i[2] + in.r_j * in.w_j[2]};
    const Batch v_c[3] = {in.dv[0] - (a[1] * n[2] - a[2] * n[1]), in.dv[1] - (a[2] * n[0] - a[0] * n[2]),
                          in.dv[2] - (a[0] * n[1] - a[1] * n[0])};
    // Mindlin spring with Luding rotation and Coulomb limit (mindlin_tangential_force).
    const Batch vn = dot(v_c, n);
    const Batch v_t[3] = {v_c[0] - vn * n[0], v_c[1] - vn * n[1], v_c[2] - vn * n[2]};
    const Batch len_old2 = dot(in.spring, in.spring);
    const Batch sn = dot(in.spring, n);
    Batch s[3] = {in.spring[0] - sn * n[0], in.spring[1] - sn * n[1], in.spring[2] - sn * n[2]};
    const Batch len_new2 = dot(s, s);
    const Batch keep = xsimd::select(len_new2 > zero, xsimd::sqrt(len_old2 / len_new2), Batch(1.0));
    const Batch vdt(dt);
    for (int c = 0; c < 3; ++c) s[c] = s[c] * keep + vdt * v_t[c];
    const Batch k_t = in.k_t * sqrt_xi;
    Batch f_t[3] = {-k_t * s[0], -k_t * s[1], -k_t * s[2]};
    const Batch limit = in.friction * f_n;
    const Batch f_t2 = dot(f_t, f_t);
    const auto sliding = f_t2 > limit * limit;
    if (xsimd::any(sliding)) {
        const Batch scale = xsimd::select(f_t2 > zero, limit / xsimd::sqrt(f_t2), zero);
        const Batch inv_k = xsimd::select(k_t > zero, Batch(-1.0) / k_t, zero);
        for (int c = 0; c < 3; ++c) {
            const Batch limited = f_t[c] * scale;
            s[c] = xsimd::select(sliding, inv_k * limited, s[c]);
            f_t[c] = xsimd::select(sliding, limited, f_t[c]);
        }
    }
    ContactLanes out;
    for (int c = 0; c < 3; ++c) {
        out.force_on_j[c] = f_n * n[c] + f_t[c];
        out.spring[c] = s[c];
    }
    // torque_j = (−R_j n) × f_t, torque_i = (R_i n) × (−f_t) = (−R_i n) × f_t
    const Batch cr[3] = {n[1] * f_t[2] - n[2] * f_t[1], n[2] * f_t[0] - n[0] * f_t[2], n[0] * f_t[1] - n[1] * f_t[0]};
    for (int c = 0; c < 3; ++c) {
        out.torque_j[c] = -in.r_j * cr[c];
        out.torque_i[c] = -in.r_i * cr[c];
    }
    out.normal_force = f_n;
    return out;
}

}  // namespace rockdem::contact
