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

inline void turn(ParticleState& s, std::size_t p, double dt) { s.q[p] = normalized(exp_map(s.w[p] * dt) * s.q[p]); }

using simd::Batch;
using simd::kWidth;
static_assert(sizeof(Quat) == 4 * sizeof(double), "quaternions are gathered as plain doubles");

constexpr std::size_t kBlock = 256;  ///< particles per block of the kick passes

/// Per-component kick factors h/m, h/I and free flags of a block of particles: filled once,
/// so that the kick and drift loops of the first half run over plain doubles with selects,
/// which the compiler vectorises (a struct-valued select or a per-particle factor inside a
/// per-component loop it does not).
struct BlockFactors {
    alignas(64) double hm[3 * kBlock], hi[3 * kBlock];
    alignas(64) uint8_t free[3 * kBlock];
};

/// v += F h/m and ω += T h/I (§5.3 step 1) for the free particles of [b, e), e − b ≤ kBlock;
/// the same formulas as kick_and_drift. Leaves the block's factors in k.
void kick_range(ParticleState& s, std::size_t b, std::size_t e, double h, BlockFactors& k) {
    for (std::size_t p = b; p < e; ++p)
        for (std::size_t c = 0; c < 3; ++c) {
            k.hm[3 * (p - b) + c] = h * s.inv_mass[p];
            k.hi[3 * (p - b) + c] = h * s.inv_inertia[p];
            k.free[3 * (p - b) + c] = s.kind[p] == ParticleKind::free;
        }
    double* __restrict v = &s.v[b].x;
    double* __restrict w = &s.w[b].x;
    const double* __restrict f = &s.f[b].x;
    const double* __restrict t = &s.t[b].x;
    for (std::size_t c = 0; c < 3 * (e - b); ++c) {
        const double vn = v[c] + f[c] * k.hm[c];
        const double wn = w[c] + t[c] * k.hi[c];
        v[c] = k.free[c] ? vn : v[c];
        w[c] = k.free[c] ? wn : w[c];
    }
}

/// x += v Δt (§5.3 step 2) for the free particles of the block kicked into k.
void drift_range(ParticleState& s, std::size_t b, std::size_t e, double dt, const BlockFactors& k) {
    double* __restrict x = &s.x[b].x;
    const double* __restrict v = &s.v[b].x;
    for (std::size_t c = 0; c < 3 * (e - b); ++c) x[c] = k.free[c] ? x[c] + v[c] * dt : x[c];
}

/// §5.3 step 2's rotation for the W particles from p on, after their kick: q ← exp(ω Δt) ⊗ q,
/// normalised, lanes computed together (exp_map of quaternion.hpp, series branch). Free
/// particles are written back one by one. Returns false, having written nothing, when some
/// free particle's rotation leaves the series branch (|ω|Δt > 0.1): the caller then turns these
/// particles by the reference.
bool turn_batch(ParticleState& s, std::size_t p, double dt) {
    alignas(64) int32_t ids[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) ids[l] = static_cast<int32_t>(p + l);
    const Batch vdt(dt);
    Batch th[3];
    simd::load_columns<3>(&s.w.data()->x, 3, ids, th);
    for (Batch& c : th) c = c * vdt;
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
    Batch q[4];
    simd::load_columns<4>(&s.q.data()->w, 4, ids, q);
    const Batch &qw = q[0], &qx = q[1], &qy = q[2], &qz = q[3];
    // Hamilton product e ⊗ q, then normalised (quaternion.hpp).
    Batch nw = ec * qw - ex * qx - ey * qy - ez * qz;
    Batch nx = ec * qx + ex * qw + ey * qz - ez * qy;
    Batch ny = ec * qy - ex * qz + ey * qw + ez * qx;
    Batch nz = ec * qz + ex * qy - ey * qx + ez * qw;
    const Batch inv = one / xsimd::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    alignas(64) double out[4][kWidth];
    (nw * inv).store_aligned(out[0]);
    (nx * inv).store_aligned(out[1]);
    (ny * inv).store_aligned(out[2]);
    (nz * inv).store_aligned(out[3]);
    for (std::size_t l = 0; l < kWidth; ++l)
        if (s.kind[p + l] == ParticleKind::free) s.q[p + l] = {out[0][l], out[1][l], out[2][l], out[3][l]};
    return true;
}

/// half_kick_and_drift over all particles.
void half_kick_and_drift_all(ParticleState& s, double dt, int lanes, bool turn_too, bool clear_forces) {
    const std::size_t n = s.size();
    const double h = 0.5 * dt;
    // Blocks of kBlock particles (a fixed partition, so each particle's path and result do not
    // depend on the thread count): kicked, then drifted, in flat passes over their components,
    // then turned in batches of W while their ω are still in L1; the turn of the last n mod W
    // particles, and of a batch with a fast spin, by the reference.
    static_assert(kBlock % kWidth == 0);
    const int64_t blocks = static_cast<int64_t>((n + kBlock - 1) / kBlock);
#pragma omp parallel for num_threads(lanes) schedule(static)
    for (int64_t k = 0; k < blocks; ++k) {
        const std::size_t b = static_cast<std::size_t>(k) * kBlock, e = std::min(n, b + kBlock);
        BlockFactors factors;
        kick_range(s, b, e, h, factors);
        drift_range(s, b, e, dt, factors);
        if (clear_forces)
            for (std::size_t p = b; p < e; ++p) s.f[p] = s.t[p] = Vec3{};
        if (!turn_too) continue;
        std::size_t p = b;
        for (; p + kWidth <= e; p += kWidth)
            if (!turn_batch(s, p, dt))
                for (std::size_t l = 0; l < kWidth; ++l)
                    if (s.kind[p + l] == ParticleKind::free) turn(s, p + l, dt);
        for (; p < e; ++p)
            if (s.kind[p] == ParticleKind::free) turn(s, p, dt);
    }
}

/// half_kick_and_drift over the listed ids, particle by particle (the same formulas).
void half_kick_and_drift_listed(ParticleState& s, double dt, std::span<const int32_t> ids, bool turn_too,
                                bool clear_forces) {
    const double h = 0.5 * dt;
    for (const int32_t p : ids) {
        if (s.kind[p] == ParticleKind::free) {
            kick_and_drift(s, p, h, dt);
            if (turn_too) turn(s, p, dt);
        }
        if (clear_forces) s.f[p] = s.t[p] = Vec3{};
    }
}
}  // namespace

void half_kick_and_drift(ParticleState& s, double dt, const ActiveSet& set, Orientations orientations,
                         bool clear_forces) {
    const bool turn_too = orientations == Orientations::track;
    if (set.is_all())
        half_kick_and_drift_all(s, dt, set.lanes(), turn_too, clear_forces);
    else
        half_kick_and_drift_listed(s, dt, set.ids(), turn_too, clear_forces);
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

int64_t second_half_kick(ParticleState& s, double dt, const ActiveSet& set, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    if (!set.is_all()) {
        int64_t bad = -1;
        for (const int32_t p : set.ids())
            if (kick_and_probe(s, p, h, v_max2, w_max2) && bad < 0) bad = p;
        return bad;
    }
    const int64_t n = static_cast<int64_t>(s.size());
    int64_t bad = n;
#pragma omp parallel for num_threads(set.lanes()) schedule(static) reduction(min : bad)
    for (int64_t p = 0; p < n; ++p)
        if (kick_and_probe(s, p, h, v_max2, w_max2)) bad = std::min(bad, p);
    return bad == n ? -1 : bad;
}

int64_t reduce_and_second_half_kick(ParticleState& s, ForceBuffers& buffers, double dt, std::size_t begin,
                                    std::size_t end, double max_step) {
    const double h = 0.5 * dt;
    const double v_max2 = (max_step / dt) * (max_step / dt), w_max2 = 1 / (dt * dt);
    // Blocks of kBlock particles: the lane sums of a block are still in L1 when it is kicked.
    // (The flat kick of the first half measured slower here: the probe reads every particle
    // again.)
    int64_t bad = -1;
    for (std::size_t b = begin; b < end; b += kBlock) {
        const std::size_t e = std::min(end, b + kBlock);
        buffers.reduce_and_clear(s, b, e);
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
