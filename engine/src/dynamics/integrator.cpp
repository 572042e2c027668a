#include "dynamics/integrator.hpp"

#include "dynamics/force_buffers.hpp"
#include "dynamics/simd.hpp"

#include <algorithm>
#include <cmath>

namespace rockdem {

namespace {
/// Steps 1–2 of §5.3 for particle p (the reference; the batched path computes the same).
/// §5.3 steps 1–2 for particle p without the rotation: the one kick-and-drift of both phases.
inline void kick_and_drift(ParticleState& s, std::size_t p, double h, double dt) {
    s.v[p] += s.f[p] * (h * s.inv_mass[p]);
    s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
    s.x[p] += s.v[p] * dt;
}

inline void turn(ParticleState& s, std::size_t p, double dt) {
    s.q[p] = normalized(exp_map(s.w[p] * dt) * s.q[p]);
    s.rot[p] = rotation_matrix(s.q[p]);
}

inline void kick_drift_one(ParticleState& s, std::size_t p, double h, double dt) {
    if (s.kind[p] != ParticleKind::free) return;
    kick_and_drift(s, p, h, dt);
    turn(s, p, dt);
}

using simd::Batch;
using simd::kWidth;
static_assert(sizeof(Quat) == 4 * sizeof(double), "quaternions are gathered as plain doubles");

/// Offsets of W consecutive particles in arrays of 3, 4 and 9 doubles per particle.
struct StrideOffsets {
    simd::Offsets o3, o4;
};
StrideOffsets stride_offsets() {
    alignas(64) int32_t k3[kWidth], k4[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) {
        k3[l] = static_cast<int32_t>(3 * l);
        k4[l] = static_cast<int32_t>(4 * l);
    }
    return {simd::load_offsets(k3), simd::load_offsets(k4)};
}

/// Steps 1–2 of §5.3 for the W particles from p on, lanes computed together. Particles are
/// written back one by one (free ones only), so clamped particles stay untouched. Returns false,
/// having written nothing, when some free particle's rotation leaves exp_map's series branch
/// (|ω|Δt > 0.1): the caller then takes the reference for these particles.
bool kick_drift_batch(ParticleState& s, std::size_t p, double h, double dt, const StrideOffsets& so) {
    const double* f = &s.f[p].x;
    const double* t = &s.t[p].x;
    const double* v0 = &s.v[p].x;
    const double* w0 = &s.w[p].x;
    const double* x0 = &s.x[p].x;
    const double* q0 = &s.q[p].w;
    const Batch hm = Batch::load_unaligned(s.inv_mass.data() + p) * Batch(h);
    const Batch hi = Batch::load_unaligned(s.inv_inertia.data() + p) * Batch(h);
    const Batch vdt(dt);
    Batch v[3], w[3], x[3], th[3];
    for (int c = 0; c < 3; ++c) {
        v[c] = simd::gather(v0 + c, so.o3) + simd::gather(f + c, so.o3) * hm;
        w[c] = simd::gather(w0 + c, so.o3) + simd::gather(t + c, so.o3) * hi;
        x[c] = simd::gather(x0 + c, so.o3) + v[c] * vdt;
        th[c] = w[c] * vdt;
    }
    // exp_map of quaternion.hpp, series branch.
    const Batch a2 = th[0] * th[0] + th[1] * th[1] + th[2] * th[2];
    const Batch h2 = Batch(0.25) * a2;
    alignas(64) double h2v[kWidth];
    h2.store_aligned(h2v);
    for (std::size_t l = 0; l < kWidth; ++l)
        if (s.kind[p + l] == ParticleKind::free && !(h2v[l] <= 0.0025)) return false;
    constexpr double r12 = 1.0 / 12, r30 = 1.0 / 30, r56 = 1.0 / 56;
    constexpr double r6 = 1.0 / 6, r20 = 1.0 / 20, r42 = 1.0 / 42, r72 = 1.0 / 72;
    const Batch one(1.0);
    const Batch ec = one - h2 * Batch(0.5) * (one - h2 * Batch(r12) * (one - h2 * Batch(r30) * (one - h2 * Batch(r56))));
    const Batch es = Batch(0.5) * (one - h2 * Batch(r6) * (one - h2 * Batch(r20) * (one - h2 * Batch(r42) * (one - h2 * Batch(r72)))));
    const Batch ex = th[0] * es, ey = th[1] * es, ez = th[2] * es;
    const Batch qw = simd::gather(q0, so.o4), qx = simd::gather(q0 + 1, so.o4), qy = simd::gather(q0 + 2, so.o4),
                qz = simd::gather(q0 + 3, so.o4);
    // Hamilton product e ⊗ q, then normalised (quaternion.hpp).
    Batch nw = ec * qw - ex * qx - ey * qy - ez * qz;
    Batch nx = ec * qx + ex * qw + ey * qz - ez * qy;
    Batch ny = ec * qy - ex * qz + ey * qw + ez * qx;
    Batch nz = ec * qz + ex * qy - ey * qx + ez * qw;
    const Batch inv = one / xsimd::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    nw = nw * inv;
    nx = nx * inv;
    ny = ny * inv;
    nz = nz * inv;
    // R(q), rotation_matrix of quaternion.hpp.
    const Batch xx = nx * nx, yy = ny * ny, zz = nz * nz, xy = nx * ny, xz = nx * nz, yz = ny * nz;
    const Batch wx = nw * nx, wy = nw * ny, wz = nw * nz;
    const Batch two(2.0);
    const Batch m[9] = {one - two * (yy + zz), two * (xy - wz),       two * (xz + wy),
                        two * (xy + wz),       one - two * (xx + zz), two * (yz - wx),
                        two * (xz - wy),       two * (yz + wx),       one - two * (xx + yy)};
    alignas(64) double out[22][kWidth];
    for (int c = 0; c < 3; ++c) {
        v[c].store_aligned(out[c]);
        w[c].store_aligned(out[3 + c]);
        x[c].store_aligned(out[6 + c]);
    }
    nw.store_aligned(out[9]);
    nx.store_aligned(out[10]);
    ny.store_aligned(out[11]);
    nz.store_aligned(out[12]);
    for (int k = 0; k < 9; ++k) m[k].store_aligned(out[13 + k]);
    for (std::size_t l = 0; l < kWidth; ++l) {
        const std::size_t q = p + l;
        if (s.kind[q] != ParticleKind::free) continue;
        s.v[q] = {out[0][l], out[1][l], out[2][l]};
        s.w[q] = {out[3][l], out[4][l], out[5][l]};
        s.x[q] = {out[6][l], out[7][l], out[8][l]};
        s.q[q] = {out[9][l], out[10][l], out[11][l], out[12][l]};
        for (int k = 0; k < 9; ++k) s.rot[q].m[k] = out[13 + k][l];
    }
    return true;
}
}  // namespace

void half_kick_and_drift(ParticleState& s, double dt, int lanes) {
    const std::size_t n = s.size();
    const double h = 0.5 * dt;
    // Batches of W consecutive particles (a fixed partition, so each particle's path and result
    // do not depend on the thread count); the last n mod W particles by the reference.
    const int64_t batches = static_cast<int64_t>(n / kWidth);
    const StrideOffsets so = stride_offsets();
#pragma omp parallel for num_threads(lanes) schedule(static)
    for (int64_t b = 0; b < batches; ++b) {
        const std::size_t p = static_cast<std::size_t>(b) * kWidth;
        if (!kick_drift_batch(s, p, h, dt, so))
            for (std::size_t l = 0; l < kWidth; ++l) kick_drift_one(s, p + l, h, dt);
    }
    for (std::size_t p = static_cast<std::size_t>(batches) * kWidth; p < n; ++p) kick_drift_one(s, p, h, dt);
}

void half_kick_and_drift(ParticleState& s, double dt, std::span<const int32_t> ids, Orientations orientations) {
    const double h = 0.5 * dt;
    if (orientations == Orientations::track) {
        for (const int32_t p : ids) kick_drift_one(s, p, h, dt);
    } else {
        for (const int32_t p : ids)
            if (s.kind[p] == ParticleKind::free) kick_and_drift(s, p, h, dt);
    }
}

namespace {
/// Kick of particle p plus the finiteness / runaway probe; true if p is bad.
inline bool kick_and_probe(ParticleState& s, std::size_t p, double h, double v_max2, double w_max2) {
    if (s.kind[p] == ParticleKind::free) {
        s.v[p] += s.f[p] * (h * s.inv_mass[p]);
        s.w[p] += s.t[p] * (h * s.inv_inertia[p]);
    }
    // One sum of everything that can go bad: NaN/Inf anywhere makes it non-finite.
    const double probe = s.x[p].x + s.x[p].y + s.x[p].z + s.v[p].x + s.v[p].y + s.v[p].z + s.w[p].x + s.w[p].y + s.w[p].z;
    return !std::isfinite(probe) || norm2(s.v[p]) > v_max2 || norm2(s.w[p]) > w_max2;
}
}  // namespace

int64_t second_half_kick(ParticleState& s, double dt, int lanes, double max_step) {
    const int64_t n = static_cast<int64_t>(s.size());
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    int64_t bad = n;
#pragma omp parallel for num_threads(lanes) schedule(static) reduction(min : bad)
    for (int64_t p = 0; p < n; ++p)
        if (kick_and_probe(s, p, h, v_max2, w_max2)) bad = std::min(bad, p);
    return bad == n ? -1 : bad;
}

int64_t second_half_kick(ParticleState& s, double dt, std::span<const int32_t> ids, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    int64_t bad = -1;
    for (const int32_t p : ids)
        if (kick_and_probe(s, p, h, v_max2, w_max2) && bad < 0) bad = p;
    return bad;
}

int64_t reduce_and_second_half_kick(ParticleState& s, const ForceBuffers& buffers, double dt, std::size_t begin,
                                    std::size_t end, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    // Blocks of 256 particles: the lane sums of a block are still in L1 when it is kicked.
    int64_t bad = -1;
    for (std::size_t b = begin; b < end; b += 256) {
        const std::size_t e = std::min(end, b + 256);
        buffers.reduce(s, b, e);
        for (std::size_t p = b; p < e; ++p)
            if (kick_and_probe(s, p, h, v_max2, w_max2) && bad < 0) bad = static_cast<int64_t>(p);
    }
    return bad;
}

double kinetic_energy(const ParticleState& s) {
    double e = 0;
    for (std::size_t p = 0; p < s.size(); ++p) e += s.mass[p] * norm2(s.v[p]) + s.inertia[p] * norm2(s.w[p]);
    return 0.5 * e;
}

}  // namespace rockdem
