#include "beam/beam_stage.hpp"
#include "beam/beam_kernel_names.hpp"

#include "beam/beam_batch_single.hpp"

namespace rockdem {

BreakEvent make_break_event(const BeamRecord& r, const BeamDeformation& d, const BreakTerms& terms,
                            const ParticleState& p) {
    const BeamEnergy u = beam_energy(r.k, d, r.L0);
    BreakEvent e;
    e.beam_id = r.bond;
    e.i = r.i;
    e.j = r.j;
    e.midpoint = (p.x[r.i] + p.x[r.j]) * 0.5;
    e.energy_axial = u.axial;
    e.energy_bend = u.bend;
    e.energy_torsion = u.torsion;
    e.energy = u.total();
    e.axial_strain = d.eps;
    e.theta_i = d.theta_i;
    e.theta_j = d.theta_j;
    e.psi = d.psi;
    e.stretch_term = terms.stretch;
    e.bend_term = terms.bend;
    e.mode = terms.stretch >= terms.bend ? BreakMode::stretch : BreakMode::bend;
    e.clamped = r.clamped_end;
    return e;
}

std::size_t beam_batch_width() { return simd::kWidth; }
std::size_t beam_single_width() { return simd::kFloatWidth; }
std::string beam_kernel_name(BeamKernelPath path) {
    switch (path) {
        case BeamKernelPath::reference: return name_of(path);
        case BeamKernelPath::batched: return name_of(path) + " " + simd::arch_name() + " x" + std::to_string(simd::kWidth);
        case BeamKernelPath::single: return name_of(path) + " " + simd::arch_name() + " x" + std::to_string(simd::kFloatWidth);
    }
    return "unknown";
}
const char* beam_batch_arch() { return simd::arch_name(); }

namespace {
constexpr std::size_t kPrefetchAhead = 8;  // beams; 16 measured no better

/// The particle arrays one lane reads and writes.
struct LaneArrays {
    const Vec3* x;
    const Vec3* v;
    const Vec3* w;
    const Quat* q;
    Vec3* f;
    Vec3* t;
};

inline void prefetch_particle(int32_t q, const LaneArrays& a) {
    __builtin_prefetch(a.x + q);
    __builtin_prefetch(a.v + q);
    __builtin_prefetch(a.w + q);
    __builtin_prefetch(a.q + q);
    __builtin_prefetch(a.f + q, 1);
    __builtin_prefetch(a.t + q, 1);
}

/// The scalar reference kernel on beam slot s; returns U when asked (else 0).
inline double reference_beam(const BeamSet& beams, std::size_t s, const ParticleState& p, const LaneArrays& a,
                             const BeamStageSettings& settings, BeamLaneOutput& out) {
    const int32_t i = beams.i(s), j = beams.j(s);
    const double L0 = beams.rest_length(s);
    const BeamDeformation d =
        beam_deformation(a.x[i], a.x[j], rotation_matrix(a.q[i]), rotation_matrix(a.q[j]), beams.frame(s), L0);
    const BreakTerms terms = break_terms(settings.rule, d);
    if (out.break_value) out.break_value[s] = terms.value();
    if (settings.breaking && terms.breaks()) {
        out.breaks.push_back({static_cast<int32_t>(s), make_break_event(beams.record(s), d, terms, p)});
        return 0;  // a breaking beam exerts no force in its last step (§3.8)
    }
    const BeamStiffness k = beams.stiffness(s);
    const BeamRates rates = beam_rates(d, a.v[i], a.v[j], a.w[i], a.w[j]);
    const BeamLoads l = beam_loads(k, d, L0, rates, settings.beta);
    a.f[i] -= l.f_j;
    a.f[j] += l.f_j;
    a.t[i] += l.t_i;
    a.t[j] += l.t_j;
    return settings.want_energy ? beam_energy(k, d, L0).total() : 0.0;
}

void reference_lane(const BeamSet& beams, const ParticleState& p, const LaneArrays& a, LaneRange range,
                    const BeamStageSettings& settings, BeamLaneOutput& out) {
    const int32_t* jj = beams.columns().j;
    double energy = 0;
    for (std::size_t s = range.begin; s < range.end; ++s) {
        // The partner j of a beam a few slots ahead is the one irregular access (beams are sorted
        // by i, so the i data and the records stream): fetch its data while this beam computes.
        if (s + kPrefetchAhead < range.end) prefetch_particle(jj[s + kPrefetchAhead], a);
        energy += reference_beam(beams, s, p, a, settings, out);
    }
    out.energy = energy;
}

/// One batch's results, stored lane by lane for the in-order accumulation.
struct alignas(64) BatchResult {
    double f[3][simd::kWidth], ti[3][simd::kWidth], tj[3][simd::kWidth];
    double stretch[simd::kWidth], bend[simd::kWidth], energy[simd::kWidth];
};

/// The scalar BeamDeformation of lane l of a batch (for the break event of that beam).
BeamDeformation lane_deformation(const simd::Deformation& d, std::size_t l) {
    alignas(64) double buf[15][simd::kWidth];
    const simd::Batch* src[15] = {&d.n.x,     &d.n.y,     &d.n.z,     &d.L,       &d.inv_L,
                                  &d.eps,     &d.phi_i.x, &d.phi_i.y, &d.phi_i.z, &d.phi_j.x,
                                  &d.phi_j.y, &d.phi_j.z, &d.theta_i, &d.theta_j, &d.psi};
    for (int k = 0; k < 15; ++k) src[k]->store_aligned(buf[k]);
    BeamDeformation out;
    out.n = {buf[0][l], buf[1][l], buf[2][l]};
    out.L = buf[3][l];
    out.inv_L = buf[4][l];
    out.eps = buf[5][l];
    out.phi_i = {buf[6][l], buf[7][l], buf[8][l]};
    out.phi_j = {buf[9][l], buf[10][l], buf[11][l]};
    out.theta_i = buf[12][l];
    out.theta_j = buf[13][l];
    out.psi = buf[14][l];
    return out;
}

void batched_lane(const BeamSet& beams, const ParticleState& p, const LaneArrays& a, LaneRange range,
                  const BeamStageSettings& settings, BeamLaneOutput& out) {
    using simd::Batch;
    using simd::kWidth;
    const BeamColumns c = beams.columns();
    const Batch beta(settings.beta);
    simd::BreakRuleBatch rule;
    rule.inv_eps_th = Batch(1.0 / settings.rule.eps_th);
    rule.inv_theta_th = Batch(1.0 / settings.rule.theta_th);
    rule.tension_only = settings.rule.tension_only;
    rule.theta_includes_twist = settings.rule.theta_includes_twist;
    alignas(64) double lane_index[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) lane_index[l] = static_cast<double>(l);
    const Batch lane_of = Batch::load_aligned(lane_index);
    BatchResult res;
    double energy = 0;
    for (std::size_t s = range.begin; s < range.end; s += kWidth) {
        const std::size_t count = std::min(kWidth, range.end - s);
        // Partners j two batches ahead (the irregular access; the i side streams).
        for (std::size_t l = 0; l < kWidth && s + 2 * kWidth + l < range.end; ++l)
            prefetch_particle(c.j[s + 2 * kWidth + l], a);
        // Columns are padded: a full batch may be loaded at any slot, lanes ≥ count are ignored.
        const Batch L0 = Batch::load_unaligned(c.L0 + s);
        const simd::Deformation d =
            simd::deformation(simd::gather3(a.x, c.i + s), simd::gather3(a.x, c.j + s), simd::rotation_from(a.q, c.i + s),
                              simd::rotation_from(a.q, c.j + s), simd::load3(c.a, s), simd::load3(c.b, s), L0);
        const simd::Mask valid = lane_of < Batch(static_cast<double>(count));
        if (!xsimd::all(d.series_ok | !valid)) {
            // Some beam of the batch is outside the small-angle series: the reference kernel
            // takes the whole batch (atan2 and the general rotation vector).
            for (std::size_t l = 0; l < count; ++l) energy += reference_beam(beams, s + l, p, a, settings, out);
            out.fallback_beams += static_cast<int64_t>(count);
            continue;
        }
        Batch stretch, bend;
        simd::break_terms(rule, d, stretch, bend);
        const Batch value = stretch + bend;
        if (out.break_value) {
            alignas(64) double v[kWidth];
            value.store_aligned(v);
            for (std::size_t l = 0; l < count; ++l) out.break_value[s + l] = v[l];
        }
        const bool any_break = settings.breaking && xsimd::any((value > Batch(1.0)) & valid);
        const Batch k_a = Batch::load_unaligned(c.k_a + s), kb4 = Batch::load_unaligned(c.kb4 + s);
        // Euler–Bernoulli beams carry no k_b2, k_s6 columns (beam_set.hpp).
        const Batch kb2 = c.kb2 ? Batch::load_unaligned(c.kb2 + s) : euler_bernoulli_kb2(kb4);
        const Batch ks6 = c.ks6 ? Batch::load_unaligned(c.ks6 + s) : euler_bernoulli_ks6(kb4);
        const Batch k_t = Batch::load_unaligned(c.k_t + s);
        const simd::Loads l = simd::loads(d, L0, k_a, kb4, kb2, ks6, k_t, simd::gather3(a.v, c.i + s),
                                          simd::gather3(a.v, c.j + s), simd::gather3(a.w, c.i + s), simd::gather3(a.w, c.j + s),
                                          beta);
        l.f_j.x.store_aligned(res.f[0]);
        l.f_j.y.store_aligned(res.f[1]);
        l.f_j.z.store_aligned(res.f[2]);
        l.t_i.x.store_aligned(res.ti[0]);
        l.t_i.y.store_aligned(res.ti[1]);
        l.t_i.z.store_aligned(res.ti[2]);
        l.t_j.x.store_aligned(res.tj[0]);
        l.t_j.y.store_aligned(res.tj[1]);
        l.t_j.z.store_aligned(res.tj[2]);
        if (settings.want_energy) simd::energy(d, L0, k_a, kb4, kb2, k_t).store_aligned(res.energy);
        if (any_break) {
            stretch.store_aligned(res.stretch);
            bend.store_aligned(res.bend);
        }
        // Accumulation in slot order, one beam after the other, as the reference does: beams of
        // one batch share particles (they are sorted by i), and the order fixes the sums.
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t slot = s + k;
            if (any_break) {
                const BreakTerms terms{res.stretch[k], res.bend[k]};
                if (terms.breaks()) {
                    out.breaks.push_back({static_cast<int32_t>(slot),
                                          make_break_event(beams.record(slot), lane_deformation(d, k), terms, p)});
                    continue;
                }
            }
            const int32_t i = c.i[slot], j = c.j[slot];
            const Vec3 fj{res.f[0][k], res.f[1][k], res.f[2][k]};
            a.f[i] -= fj;
            a.f[j] += fj;
            a.t[i] += Vec3{res.ti[0][k], res.ti[1][k], res.ti[2][k]};
            a.t[j] += Vec3{res.tj[0][k], res.tj[1][k], res.tj[2][k]};
            if (settings.want_energy) energy += res.energy[k];
        }
    }
    out.energy = energy;
}

/// Beams whose single-precision f_break exceeds this are decided by the double reference kernel:
/// the float value's error is below 2e-6 on realistic deformations (tests/engine/beam), so every
/// beam the double kernel would break is among them, and the break events carry double values.
constexpr float kRecheckAbove = 1.0f - 1e-3f;

/// One float batch's results, converted to double for the accumulation.
struct alignas(64) SingleBatchResult {
    double f[3][simd::kFloatWidth], ti[3][simd::kFloatWidth], tj[3][simd::kFloatWidth];
    double energy[simd::kFloatWidth];
    float value[simd::kFloatWidth];
};

/// The double data of W beams from slot s that the single-precision kernel reads as differences.
struct DoubleHalf {
    simd::V3 u, vr, w_i, dw;
};

inline DoubleHalf double_half(const BeamColumns& c, const LaneArrays& a, std::size_t s) {
    const simd::V3 dx = simd::gather3(a.x, c.j + s) - simd::gather3(a.x, c.i + s);
    const simd::Batch L0 = simd::Batch::load_unaligned(c.L0 + s);
    DoubleHalf h;
    h.u = dx - simd::load3(c.a, s) * L0;
    h.vr = simd::gather3(a.v, c.j + s) - simd::gather3(a.v, c.i + s);
    h.w_i = simd::gather3(a.w, c.i + s);
    h.dw = simd::gather3(a.w, c.j + s) - h.w_i;
    return h;
}

void single_lane(const BeamSet& beams, const ParticleState& p, const LaneArrays& a, LaneRange range,
                 const BeamStageSettings& settings, BeamLaneOutput& out) {
    using simd::FBatch;
    constexpr std::size_t W = simd::kWidth, FW = simd::kFloatWidth;
    const BeamColumns c = beams.columns();
    const FBatch beta(static_cast<float>(settings.beta));
    simd::BreakRuleT<FBatch> rule;
    rule.inv_eps_th = FBatch(static_cast<float>(1.0 / settings.rule.eps_th));
    rule.inv_theta_th = FBatch(static_cast<float>(1.0 / settings.rule.theta_th));
    rule.tension_only = settings.rule.tension_only;
    rule.theta_includes_twist = settings.rule.theta_includes_twist;
    alignas(64) float lane_index[FW];
    for (std::size_t l = 0; l < FW; ++l) lane_index[l] = static_cast<float>(l);
    const FBatch lane_of = FBatch::load_aligned(lane_index);
    SingleBatchResult res;
    double energy = 0;
    for (std::size_t s = range.begin; s < range.end; s += FW) {
        const std::size_t count = std::min(FW, range.end - s);
        // Partners j one batch ahead (the irregular access; the i side streams).
        for (std::size_t l = 0; l < FW && s + FW + l < range.end; ++l) prefetch_particle(c.j[s + FW + l], a);
        // Columns are padded: a full batch may be loaded at any slot, lanes ≥ count are ignored.
        const DoubleHalf lo = double_half(c, a, s), hi = double_half(c, a, s + W);
        simd::SingleInput in;
        in.u = simd::to_float(lo.u, hi.u);
        in.a = simd::load3_float(c.a, s);
        in.b = simd::load3_float(c.b, s);
        in.L0 = simd::load_float(c.L0, s);
        in.d_i = simd::rotation_minus_identity(a.q, c.i + s);
        in.d_j = simd::rotation_minus_identity(a.q, c.j + s);
        const simd::SingleDeformation d = simd::deformation(in);
        const simd::FMask valid = lane_of < FBatch(static_cast<float>(count));
        if (!xsimd::all(d.series_ok | !valid)) {
            // Some beam of the batch is outside the small-angle series: the reference kernel
            // takes the whole batch (atan2 and the general rotation vector).
            for (std::size_t l = 0; l < count; ++l) energy += reference_beam(beams, s + l, p, a, settings, out);
            out.fallback_beams += static_cast<int64_t>(count);
            continue;
        }
        FBatch stretch, bend;
        simd::break_terms(rule, d, stretch, bend);
        (stretch + bend).store_aligned(res.value);
        const FBatch k_a = simd::load_float(c.k_a, s), kb4 = simd::load_float(c.kb4, s);
        // Euler–Bernoulli beams carry no k_b2, k_s6 columns (beam_set.hpp).
        const FBatch kb2 = c.kb2 ? simd::load_float(c.kb2, s) : euler_bernoulli_kb2(kb4);
        const FBatch ks6 = c.ks6 ? simd::load_float(c.ks6, s) : euler_bernoulli_ks6(kb4);
        const FBatch k_t = simd::load_float(c.k_t, s);
        const simd::LoadsT<FBatch> l = simd::loads(d, k_a, kb4, kb2, ks6, k_t, simd::to_float(lo.vr, hi.vr),
                                                   simd::to_float(lo.w_i, hi.w_i), simd::to_float(lo.dw, hi.dw), beta);
        simd::to_double(l.f_j.x, res.f[0]);
        simd::to_double(l.f_j.y, res.f[1]);
        simd::to_double(l.f_j.z, res.f[2]);
        simd::to_double(l.t_i.x, res.ti[0]);
        simd::to_double(l.t_i.y, res.ti[1]);
        simd::to_double(l.t_i.z, res.ti[2]);
        simd::to_double(l.t_j.x, res.tj[0]);
        simd::to_double(l.t_j.y, res.tj[1]);
        simd::to_double(l.t_j.z, res.tj[2]);
        if (settings.want_energy) simd::to_double(simd::energy_of(d, d.dl, k_a, kb4, kb2, k_t), res.energy);
        // Accumulation in slot order, one beam after the other, as the reference does.
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t slot = s + k;
            if (settings.breaking && res.value[k] > kRecheckAbove) {
                // Near or past the threshold: the double kernel decides, and loads the beam if it holds.
                energy += reference_beam(beams, slot, p, a, settings, out);
                ++out.rechecked_beams;
                continue;
            }
            if (out.break_value) out.break_value[slot] = res.value[k];
            const int32_t i = c.i[slot], j = c.j[slot];
            const Vec3 fj{res.f[0][k], res.f[1][k], res.f[2][k]};
            a.f[i] -= fj;
            a.f[j] += fj;
            a.t[i] += Vec3{res.ti[0][k], res.ti[1][k], res.ti[2][k]};
            a.t[j] += Vec3{res.tj[0][k], res.tj[1][k], res.tj[2][k]};
            if (settings.want_energy) energy += res.energy[k];
        }
    }
    out.energy = energy;
}
}  // namespace

void beam_forces_lane(const BeamSet& beams, ParticleState& p, ForceBuffers& buffers, int lane,
                      const BeamStageSettings& settings, BeamLaneOutput& out) {
    const LaneRange range = lane_range(beams.size(), buffers.lanes(), lane);
    const LaneArrays a{p.x.data(), p.v.data(), p.w.data(), p.q.data(), buffers.force(p, lane), buffers.torque(p, lane)};
    out.breaks.clear();
    out.fallback_beams = 0;
    out.rechecked_beams = 0;
    switch (settings.path) {
        case BeamKernelPath::reference: reference_lane(beams, p, a, range, settings, out); break;
        case BeamKernelPath::batched: batched_lane(beams, p, a, range, settings, out); break;
        case BeamKernelPath::single: single_lane(beams, p, a, range, settings, out); break;
    }
}

void beam_forces(const BeamSet& beams, ParticleState& p, ForceBuffers& buffers,
                 const BeamStageSettings& settings, std::vector<BeamLaneOutput>& out) {
    const int lanes = buffers.lanes();
#pragma omp parallel for num_threads(lanes) schedule(static, 1)
    for (int lane = 0; lane < lanes; ++lane) beam_forces_lane(beams, p, buffers, lane, settings, out[lane]);
}

}  // namespace rockdem
