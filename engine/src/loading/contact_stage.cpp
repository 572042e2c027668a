#include "loading/contact_stage.hpp"

#include <memory>

#include "neighbor/hierarchical_grid.hpp"

namespace rockdem {

namespace {
ExcludedPairs bonded_pairs(const BeamSet& beams) {
    std::vector<CandidatePair> pairs;
    for (const auto& [i, j] : beams.intact_pairs()) pairs.push_back({i, j});
    return ExcludedPairs(pairs);
}
}  // namespace

ContactStage::ContactStage(const ParticleState& particles, const BeamSet& beams, const ContactParams& params,
                           double dt, double skin)
    : beams_(&beams), params_(params), dt_(dt), list_(std::make_unique<HierarchicalGrid>(), skin) {
    list_.set_excluded(bonded_pairs(beams));
    update_neighbors(particles);
}

void ContactStage::update_neighbors(const ParticleState& p) {
    if (!list_.update(p.x, p.radius)) return;
    list_.carry(data_);
    const auto pairs = list_.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        PairData& d = data_[k];
        if (d.c.k_n != 0) continue;  // carried over
        const int32_t i = pairs[k].i, j = pairs[k].j;
        d.c = contact::sphere_pair_coefficients(params_.youngs_modulus, params_.poisson, params_.damping,
                                                params_.friction, p.radius[i], p.radius[j]);
        int32_t bond = -1;
        d.xi0 = beams_->status(i, j, &bond) == BondStatus::broken ? beams_->initial_overlap(bond) : 0.0;
    }
}

void ContactStage::save(checkpoint::ByteWriter& out) const {
    out.array("contacts.pairs", list_.pairs());
    out.array("contacts.pending", list_.pending());
    out.array("contacts.reference_positions", list_.reference_positions());
    out.array("contacts.excluded", list_.excluded().pairs());
    const uint8_t valid = list_.valid() ? 1 : 0;
    out.value("contacts.valid", valid);
    out.value("contacts.builds", list_.builds());
    std::vector<double> xi0(data_.size());
    std::vector<Vec3> spring(data_.size());
    for (std::size_t k = 0; k < data_.size(); ++k) {
        xi0[k] = data_[k].xi0;
        spring[k] = data_[k].spring;
    }
    out.array("contacts.xi0", xi0);
    out.array("contacts.spring", spring);
}

void ContactStage::restore(checkpoint::ByteReader& in, const ParticleState& p) {
    auto pairs = in.array<CandidatePair>("contacts.pairs");
    auto pending = in.array<CandidatePair>("contacts.pending");
    auto reference = in.array<Vec3>("contacts.reference_positions");
    auto excluded = in.array<CandidatePair>("contacts.excluded");
    const bool valid = in.value<uint8_t>("contacts.valid") != 0;
    const auto builds = in.value<int64_t>("contacts.builds");
    const auto xi0 = in.array<double>("contacts.xi0", pairs.size());
    const auto spring = in.array<Vec3>("contacts.spring", pairs.size());
    const auto n = static_cast<int32_t>(p.size());
    auto bad = [n](const std::vector<CandidatePair>& v) {
        for (const auto& c : v)
            if (c.i < 0 || c.j <= c.i || c.j >= n) return true;
        return false;
    };
    if (bad(pairs) || bad(pending) || bad(excluded) || (!reference.empty() && reference.size() != p.size()))
        throw CheckpointError("checkpoint's neighbour list does not fit the sample's " + std::to_string(n) + " particles");
    std::vector<PairData> data(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const int32_t i = pairs[k].i, j = pairs[k].j;
        data[k].c = contact::sphere_pair_coefficients(params_.youngs_modulus, params_.poisson, params_.damping,
                                                      params_.friction, p.radius[i], p.radius[j]);
        data[k].xi0 = xi0[k];
        data[k].spring = spring[k];
    }
    list_.restore(std::move(pairs), std::move(pending), std::move(reference), ExcludedPairs(excluded), valid, builds);
    data_.swap(data);
}

void ContactStage::forces_lane(ParticleState& p, ForceBuffers& buffers, int lane) {
    const auto pairs = list_.pairs();
    const LaneRange range = lane_range(pairs.size(), buffers.lanes(), lane);
    Vec3* f = buffers.force(p, lane);
    Vec3* t = buffers.torque(p, lane);
    contact::ContactForce out;
    for (std::size_t k = range.begin; k < range.end; ++k) {
        const int32_t i = pairs[k].i, j = pairs[k].j;
        PairData& d = data_[k];
        if (!contact::sphere_sphere_contact(d.c, p.x[i], p.x[j], p.v[i], p.v[j], p.w[i], p.w[j], dt_, d.spring,
                                            out, d.xi0))
            continue;
        f[i] -= out.force_on_j;
        f[j] += out.force_on_j;
        t[i] += out.torque_i;
        t[j] += out.torque_j;
    }
}

void ContactStage::forces(ParticleState& p, ForceBuffers& buffers) {
    const int lanes = buffers.lanes();
#pragma omp parallel for num_threads(lanes) schedule(static, 1)
    for (int lane = 0; lane < lanes; ++lane) forces_lane(p, buffers, lane);
}

}  // namespace rockdem
