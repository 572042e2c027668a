#include "contact/contact_stage.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cstddef>
#include <memory>

#include "contact/hertz_mindlin_batch.hpp"

#include "neighbor/hierarchical_grid.hpp"

namespace rockdem {

namespace {
ExcludedPairs bonded_pairs(const BeamSet& beams) {
    std::vector<CandidatePair> pairs;
    for (const auto& [i, j] : beams.intact_pairs()) pairs.push_back({i, j});
    return ExcludedPairs(pairs);
}
}  // namespace

ContactStage::ContactStage(const ContactParams& params, double dt, const ContactStageOptions& options)
    : beams_(options.beams),
      params_(params),
      dt_(dt),
      damping_limited_(options.limit_damping),
      lanes_(std::max(1, options.lanes)),
      rolling_friction_(options.rolling_friction),
      list_(std::make_unique<HierarchicalGrid>(), options.skin),
      hits_(static_cast<std::size_t>(lanes_)) {
    if (beams_) list_.set_excluded(bonded_pairs(*beams_));
}

void ContactStage::update_neighbors(const ParticleState& p) {
    if (list_.update(p.x, p.radius)) refresh_pair_data(p);
}

void ContactStage::rebuild(const ParticleState& p, std::span<const int32_t> window, std::span<const uint8_t> awake) {
    list_.rebuild(p.x, p.radius, window, awake);
    refresh_pair_data(p);
}

void ContactStage::refresh_distance_test() {
    reach2_.resize(data_.size());
    spring_set_.resize(data_.size());
    for (std::size_t k = 0; k < data_.size(); ++k) {
        const PairData& d = data_[k];
        const double reach = d.c.r_i + d.c.r_j - d.xi0;
        reach2_[k] = reach * reach;
        // Bits, not values: a spring of −0 is not the +0 an erase writes.
        const auto bits = [](double v) { return std::bit_cast<uint64_t>(v); };
        spring_set_[k] = (bits(d.spring.x) | bits(d.spring.y) | bits(d.spring.z)) != 0;
    }
    for (int lane = 0; lane < lanes_; ++lane) {
        const LaneRange r = lane_range(data_.size(), lanes_, lane);
        hits_[static_cast<std::size_t>(lane)].resize(r.end - r.begin);
    }
}

contact::PairCoefficients ContactStage::pair_coefficients(const ParticleState& p, int32_t i, int32_t j) const {
    contact::PairCoefficients c = contact::sphere_pair_coefficients(params_.youngs_modulus, params_.poisson,
                                                                    params_.damping, params_.friction, p.radius[i],
                                                                    p.radius[j]);
    if (damping_limited_) c.damping_cap = p.mass[i] * p.mass[j] / ((p.mass[i] + p.mass[j]) * dt_);
    return c;
}

void ContactStage::refresh_pair_data(const ParticleState& p) {
    list_.carry(data_);
    const auto pairs = list_.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        PairData& d = data_[k];
        if (d.c.k_n != 0) continue;  // carried over
        const int32_t i = pairs[k].i, j = pairs[k].j;
        d.c = pair_coefficients(p, i, j);
        int32_t bond = -1;
        d.xi0 = beams_ && beams_->status(i, j, &bond) == BondStatus::broken ? beams_->initial_overlap(bond) : 0.0;
    }
    refresh_distance_test();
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
        data[k].c = pair_coefficients(p, i, j);
        data[k].xi0 = xi0[k];
        data[k].spring = spring[k];
    }
    list_.restore(std::move(pairs), std::move(pending), std::move(reference), ExcludedPairs(excluded), valid, builds);
    data_.swap(data);
    refresh_distance_test();
}

void ContactStage::forces_lane(ParticleState& p, ForceBuffers& buffers, int lane, const ContactScope& scope) {
    // Chunk by chunk of the lane's pairs, so that a batch finds its pairs' data still in L1
    // where the distance test left them; fewer than W touching pairs left at the end of a chunk
    // wait for the next one (each lane of a batch is computed on its own, so the grouping does
    // not change a bit). The test reads the compact reach² and spring flags only: the 80-byte
    // pair data of a pair that does not touch stay out of the caches.
    using simd::kWidth;
    constexpr std::size_t kChunk = 256;
    assert(buffers.lanes() == lanes_ && lane >= 0 && lane < lanes_);  // the hit buffers are per lane
    const LaneRange range = lane_range(list_.pairs().size(), lanes_, lane);
    Vec3* f = buffers.force(p, lane);
    Vec3* t = buffers.torque(p, lane);
    const auto pairs = list_.pairs();
    const std::span<const uint8_t> awake = scope.awake;
    int32_t* hits = hits_[static_cast<std::size_t>(lane)].data();
    std::size_t count = 0, done = 0;
    for (std::size_t begin = range.begin; begin < range.end; begin += kChunk) {
        const std::size_t end = std::min(range.end, begin + kChunk);
        for (std::size_t k = begin; k < end; ++k) {
            const int32_t i = pairs[k].i, j = pairs[k].j;
            if (!awake.empty() && !awake[i] && !awake[j]) continue;  // two frozen sleepers
            const double dist2 = norm2(p.x[j] - p.x[i]);
            if (dist2 >= reach2_[k] || dist2 == 0.0) {
                if (spring_set_[k]) {  // the contact opened: erase its history
                    data_[k].spring = Vec3{};
                    spring_set_[k] = 0;
                }
                continue;
            }
            hits[count++] = static_cast<int32_t>(k);
        }
        for (; count - done >= kWidth; done += kWidth) add_batch(p, f, t, scope.touching, hits + done, kWidth);
    }
    if (done < count) add_batch(p, f, t, scope.touching, hits + done, count - done);
}

void ContactStage::add_batch(ParticleState& p, Vec3* f, Vec3* t, std::span<uint8_t> touching, const int32_t* hits,
                             std::size_t count) {
    using simd::kWidth;
    const auto pairs = list_.pairs();
    alignas(64) double o[13][kWidth];
    batch_kernel(p, hits, count, o);
    for (std::size_t l = 0; l < count; ++l) {
        const int32_t k = hits[l];
        const int32_t i = pairs[k].i, j = pairs[k].j;
        data_[k].spring = Vec3{o[9][l], o[10][l], o[11][l]};
        spring_set_[k] = 1;
        const Vec3 fl{o[0][l], o[1][l], o[2][l]};
        Vec3 t_i{o[3][l], o[4][l], o[5][l]}, t_j{o[6][l], o[7][l], o[8][l]};
        if (rolling_friction_ > 0) {
            const double f_n = o[12][l];
            const double r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            // Below ω_reg the torque could flip ω_rel within one step (hertz_mindlin.hpp).
            const double w_reg = std::max(
                rolling_friction_ * r_eff * f_n * dt_ * std::max(p.inv_inertia[i], p.inv_inertia[j]), 1e-300);
            const Vec3 roll = contact::rolling_resistance_torque(rolling_friction_, r_eff, f_n, p.w[j] - p.w[i], w_reg);
            t_j += roll;
            t_i -= roll;
        }
        f[i] -= fl;
        f[j] += fl;
        t[i] += t_i;
        t[j] += t_j;
        if (!touching.empty()) touching[i] = touching[j] = 1;
    }
}

void ContactStage::batch_kernel(const ParticleState& p, const int32_t* hits, std::size_t lanes,
                                double (&o)[13][simd::kWidth]) const {
    using simd::kWidth;
    static_assert(sizeof(PairData) == 11 * sizeof(double), "pair data are gathered as 11 doubles");
    static_assert(offsetof(PairData, spring) == 8 * sizeof(double));
    const auto pairs = list_.pairs();
    const double* pd = &data_.data()->c.k_n;
    // A short batch repeats its last pair in the spare lanes (computed, not used).
    alignas(64) int32_t ki[kWidth], ii[kWidth], jj[kWidth], k11[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) {
        const int32_t k = hits[std::min(l, lanes - 1)];
        ki[l] = k;
        k11[l] = 11 * k;
        ii[l] = pairs[k].i;
        jj[l] = pairs[k].j;
    }
    // The first 8 doubles of a pair's data (coefficients, ξ0) and the particles' x, v, ω by
    // transposing loads; the spring by gathers.
    simd::Batch c[8];
    simd::load_columns<8>(pd, 11, ki, c);
    contact::PairLanes in;
    in.k_n = c[0];
    in.damping = c[1];
    in.k_t = c[2];
    in.friction = c[3];
    in.r_i = c[4];
    in.r_j = c[5];
    in.damping_cap = c[6];
    in.reach = in.r_i + in.r_j - c[7];
    const simd::Offsets ok = simd::load_offsets(k11);
    in.spring[0] = simd::gather(pd + 8, ok);
    in.spring[1] = simd::gather(pd + 9, ok);
    in.spring[2] = simd::gather(pd + 10, ok);
    simd::Batch x_i[3], x_j[3], v_i[3], v_j[3];
    simd::load_columns<3>(&p.x.data()->x, 3, ii, x_i);
    simd::load_columns<3>(&p.x.data()->x, 3, jj, x_j);
    simd::load_columns<3>(&p.v.data()->x, 3, ii, v_i);
    simd::load_columns<3>(&p.v.data()->x, 3, jj, v_j);
    simd::load_columns<3>(&p.w.data()->x, 3, ii, in.w_i);
    simd::load_columns<3>(&p.w.data()->x, 3, jj, in.w_j);
    for (int k = 0; k < 3; ++k) {
        in.d[k] = x_j[k] - x_i[k];
        in.dv[k] = v_j[k] - v_i[k];
    }
    const contact::ContactLanes out = contact::sphere_sphere_contact_batch(in, dt_);
    for (int c = 0; c < 3; ++c) {
        out.force_on_j[c].store_aligned(o[c]);
        out.torque_i[c].store_aligned(o[3 + c]);
        out.torque_j[c].store_aligned(o[6 + c]);
        out.spring[c].store_aligned(o[9 + c]);
    }
    out.normal_force.store_aligned(o[12]);
}

}  // namespace rockdem
