#include "beam/beam_stage.hpp"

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

namespace {
constexpr std::size_t kPrefetchAhead = 8;  // beams; 16 measured no better

inline void prefetch_particle(int32_t q, const Vec3* x, const Vec3* v, const Vec3* w, const Mat3* rot, Vec3* f,
                              Vec3* t) {
    __builtin_prefetch(x + q);
    __builtin_prefetch(v + q);
    __builtin_prefetch(w + q);
    __builtin_prefetch(rot + q);
    __builtin_prefetch(reinterpret_cast<const char*>(rot + q) + 64);
    __builtin_prefetch(f + q, 1);
    __builtin_prefetch(t + q, 1);
}
}  // namespace

void beam_forces_lane(const BeamSet& beams, ParticleState& p, ForceBuffers& buffers, int lane,
                      const BeamStageSettings& settings, BeamLaneOutput& out) {
    const auto active = beams.active();
    const LaneRange range = lane_range(active.size(), buffers.lanes(), lane);
    Vec3* f = buffers.force(p, lane);
    Vec3* t = buffers.torque(p, lane);
    const Vec3* x = p.x.data();
    const Vec3* v = p.v.data();
    const Vec3* w = p.w.data();
    const Mat3* rot = p.rot.data();
    out.breaks.clear();
    double energy = 0;
    for (std::size_t s = range.begin; s < range.end; ++s) {
        // The partner j of a beam a few slots ahead is the one irregular access (beams are sorted
        // by i, so the i data and the records stream): fetch its data while this beam computes.
        if (s + kPrefetchAhead < range.end) prefetch_particle(active[s + kPrefetchAhead].j, x, v, w, rot, f, t);
        const BeamRecord& r = active[s];
        const BeamDeformation d = beam_deformation(x[r.i], x[r.j], rot[r.i], rot[r.j], r.frame, r.L0);
        if (settings.breaking) {
            const BreakTerms terms = break_terms(settings.rule, d);
            if (terms.breaks()) {
                out.breaks.push_back({static_cast<int32_t>(s), make_break_event(r, d, terms, p)});
                continue;  // a breaking beam exerts no force in its last step (§3.8)
            }
        }
        const BeamRates rates = beam_rates(d, v[r.i], v[r.j], w[r.i], w[r.j]);
        const BeamLoads l = beam_loads(r.k, d, r.L0, rates, settings.beta);
        f[r.i] -= l.f_j;
        f[r.j] += l.f_j;
        t[r.i] += l.t_i;
        t[r.j] += l.t_j;
        if (settings.want_energy) energy += beam_energy(r.k, d, r.L0).total();
    }
    out.energy = energy;
}

void beam_forces(const BeamSet& beams, ParticleState& p, ForceBuffers& buffers,
                 const BeamStageSettings& settings, std::vector<BeamLaneOutput>& out) {
    const int lanes = buffers.lanes();
#pragma omp parallel for num_threads(lanes) schedule(static, 1)
    for (int lane = 0; lane < lanes; ++lane) beam_forces_lane(beams, p, buffers, lane, settings, out[lane]);
}

}  // namespace rockdem
