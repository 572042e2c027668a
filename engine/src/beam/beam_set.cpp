#include "beam/beam_set.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rockdem {

namespace {
std::string bond_name(std::size_t b, const Bond& bond) {
    return "sample.bonds[" + std::to_string(b) + "] (" + std::to_string(bond.i) + ", " +
           std::to_string(bond.j) + ")";
}

bool at_reference_orientation(const Quat& q) { return q.w == 1 && q.x == 0 && q.y == 0 && q.z == 0; }
}  // namespace

BeamSet::BeamSet(const Sample& sample, const ParticleState& p, const BeamParams& params) {
    const std::size_t n = p.size();
    const std::size_t nb = sample.bonds.size();
    const bool timoshenko = params.theory == BeamTheory::timoshenko;
    slot_of_bond_.assign(nb, kPassive);
    xi0_.assign(nb, 0.0);
    std::vector<BeamRecord> beams;
    beams.reserve(nb);
    std::vector<int32_t> degree(n + 1, 0);
    for (std::size_t b = 0; b < nb; ++b) {
        const Bond& bond = sample.bonds[b];
        int32_t i = bond.i, j = bond.j;
        if (i > j) std::swap(i, j);
        if (i < 0 || static_cast<std::size_t>(j) >= n || i == j)
            throw std::invalid_argument(bond_name(b, bond) + ": particle ids must be distinct and in [0, " +
                                        std::to_string(n) + ")");
        const double dist = norm(p.x[j] - p.x[i]);
        const double L0 = bond.rest_length > 0 ? bond.rest_length : dist;
        if (!(L0 > 0)) throw std::invalid_argument(bond_name(b, bond) + ": rest length must be > 0");
        for (const int32_t q : {i, j})
            if (!at_reference_orientation(p.q[q]))
                throw std::invalid_argument(bond_name(b, bond) + ": particle " + std::to_string(q) +
                                            " is turned; beams bond particles at q = 1");
        const double r_b = bond.radius > 0 ? bond.radius
                                           : params.radius_factor * std::min(p.radius[i], p.radius[j]);
        xi0_[b] = std::max(0.0, p.radius[i] + p.radius[j] - L0);
        ++degree[i];
        ++degree[j];
        if (p.clamped(i) && p.clamped(j)) continue;  // never deforms (§6.1)
        BeamRecord r;
        r.i = i;
        r.j = j;
        r.bond = static_cast<int32_t>(b);
        r.clamped_end = p.clamped(i) || p.clamped(j);
        r.L0 = L0;
        r.k = beam_stiffness(r_b, L0, params.youngs_modulus, params.poisson, timoshenko);
        r.frame = beam_frame(p.x[i], p.x[j], Mat3{}, Mat3{});  // q = 1 at bonding, checked above
        beams.push_back(r);
    }
    // Sorted by first particle: consecutive beams then read nearby particle data.
    std::sort(beams.begin(), beams.end(), [](const BeamRecord& a, const BeamRecord& b) {
        return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
    size_ = beams.size();
    stride_ = size_ + kBeamPadding;
    columns_ = timoshenko ? kAllColumns : kKb2;
    // Padding entries are a zero beam between particle 0 and itself: loadable, never accumulated.
    i_.assign(stride_, 0);
    j_.assign(stride_, 0);
    hot_.assign(static_cast<std::size_t>(columns_) * stride_, 0.0);
    bond_.assign(size_, 0);
    clamped_.assign(size_, 0);
    for (std::size_t s = 0; s < size_; ++s) {
        store(s, beams[s]);
        slot_of_bond_[beams[s].bond] = static_cast<int32_t>(s);
    }

    partner_offset_.assign(n + 1, 0);
    for (std::size_t q = 0; q < n; ++q) partner_offset_[q + 1] = partner_offset_[q] + degree[q];
    partner_.resize(partner_offset_[n]);
    partner_bond_.resize(partner_offset_[n]);
    std::vector<int32_t> fill(partner_offset_.begin(), partner_offset_.end() - 1);
    for (std::size_t b = 0; b < nb; ++b) {
        const int32_t i = sample.bonds[b].i, j = sample.bonds[b].j;
        partner_[fill[i]] = j;
        partner_bond_[fill[i]++] = static_cast<int32_t>(b);
        partner_[fill[j]] = i;
        partner_bond_[fill[j]++] = static_cast<int32_t>(b);
    }
}

BondStatus BeamSet::status(int32_t i, int32_t j, int32_t* bond) const {
    for (int32_t k = partner_offset_[i]; k < partner_offset_[i + 1]; ++k)
        if (partner_[k] == j) {
            const int32_t b = partner_bond_[k];
            if (bond) *bond = b;
            if (slot_of_bond_[b] != kBroken) return BondStatus::intact;
            // Duplicate bonds of one pair: any intact one keeps the pair bonded.
            bool any_intact = false;
            for (int32_t m = k + 1; m < partner_offset_[i + 1]; ++m)
                if (partner_[m] == j && slot_of_bond_[partner_bond_[m]] != kBroken) any_intact = true;
            return any_intact ? BondStatus::intact : BondStatus::broken;
        }
    return BondStatus::none;
}

std::vector<std::pair<int32_t, int32_t>> BeamSet::intact_pairs() const {
    std::vector<std::pair<int32_t, int32_t>> out;
    for (std::size_t q = 0; q + 1 < partner_offset_.size(); ++q)
        for (int32_t k = partner_offset_[q]; k < partner_offset_[q + 1]; ++k)
            if (static_cast<int32_t>(q) < partner_[k] && slot_of_bond_[partner_bond_[k]] != kBroken)
                out.emplace_back(static_cast<int32_t>(q), partner_[k]);
    return out;
}

void BeamSet::store(std::size_t s, const BeamRecord& r) {
    i_[s] = r.i;
    j_[s] = r.j;
    bond_[s] = r.bond;
    clamped_[s] = r.clamped_end ? 1 : 0;
    col(kL0)[s] = r.L0;
    col(kKa)[s] = r.k.k_a;
    col(kKb4)[s] = r.k.kb4;
    col(kKt)[s] = r.k.k_t;
    if (columns_ > kKb2) {
        col(kKb2)[s] = r.k.kb2;
        col(kKs6)[s] = r.k.ks6;
    }
    for (int c = 0; c < 3; ++c) {
        col(kA + c)[s] = r.frame.a_i[c];
        col(kB + c)[s] = r.frame.b_i[c];
    }
}

void BeamSet::move_slot(std::size_t to, std::size_t from) {
    i_[to] = i_[from];
    j_[to] = j_[from];
    bond_[to] = bond_[from];
    clamped_[to] = clamped_[from];
    for (int c = 0; c < columns_; ++c) col(c)[to] = col(c)[from];
}

BeamStiffness BeamSet::stiffness(std::size_t s) const {
    const double kb4 = col(kKb4)[s];
    if (columns_ > kKb2) return {col(kKa)[s], kb4, col(kKb2)[s], col(kKs6)[s], col(kKt)[s]};
    return {col(kKa)[s], kb4, euler_bernoulli_kb2(kb4), euler_bernoulli_ks6(kb4), col(kKt)[s]};
}

BeamFrame BeamSet::frame(std::size_t s) const {
    const Vec3 a{col(kA)[s], col(kA + 1)[s], col(kA + 2)[s]};
    const Vec3 b{col(kB)[s], col(kB + 1)[s], col(kB + 2)[s]};
    return {a, a, b, b};
}

BeamRecord BeamSet::record(std::size_t s) const {
    BeamRecord r;
    r.i = i_[s];
    r.j = j_[s];
    r.bond = bond_[s];
    r.clamped_end = clamped_[s] != 0;
    r.L0 = col(kL0)[s];
    r.k = stiffness(s);
    r.frame = frame(s);
    return r;
}

BeamColumns BeamSet::columns() const {
    BeamColumns c;
    c.i = i_.data();
    c.j = j_.data();
    c.L0 = col(kL0);
    c.k_a = col(kKa);
    c.kb4 = col(kKb4);
    c.k_t = col(kKt);
    if (columns_ > kKb2) {
        c.kb2 = col(kKb2);
        c.ks6 = col(kKs6);
    }
    for (int k = 0; k < 3; ++k) {
        c.a[k] = col(kA + k);
        c.b[k] = col(kB + k);
    }
    return c;
}

void BeamSet::remove(std::span<int32_t> slots) {
    if (slots.empty()) return;
    // The survivors close ranks in their order: the slots stay sorted by particle i, so the beam
    // loop keeps streaming the i side (moving the last beam into each hole scattered a third of
    // the slots late in a run and cost ~35 % per beam at N = 20000).
    std::sort(slots.begin(), slots.end());
    for (const int32_t s : slots) slot_of_bond_[bond_[s]] = kBroken;
    const auto first = static_cast<std::size_t>(slots.front());
    auto compact = [&](auto* column) {
        std::size_t to = first;
        for (std::size_t k = 0; k < slots.size(); ++k) {
            const std::size_t begin = static_cast<std::size_t>(slots[k]) + 1;
            const std::size_t end = k + 1 < slots.size() ? static_cast<std::size_t>(slots[k + 1]) : size_;
            std::copy(column + begin, column + end, column + to);
            to += end - begin;
        }
        return to;
    };
    const std::size_t kept = compact(i_.data());
    compact(j_.data());
    compact(bond_.data());
    compact(clamped_.data());
    for (int c = 0; c < columns_; ++c) compact(col(c));
    for (std::size_t s = first; s < kept; ++s) slot_of_bond_[bond_[s]] = static_cast<int32_t>(s);
    // The vacated slots become padding again (zero beams 0–0), so full-width loads past the end
    // stay harmless.
    for (std::size_t s = kept; s < size_; ++s) {
        i_[s] = j_[s] = 0;
        for (int c = 0; c < columns_; ++c) col(c)[s] = 0.0;
    }
    broken_ += static_cast<int64_t>(size_ - kept);
    size_ = kept;
}

std::vector<int32_t> BeamSet::active_bonds() const { return {bond_.begin(), bond_.begin() + static_cast<std::ptrdiff_t>(size_)}; }

void BeamSet::restore_active(std::span<const int32_t> bonds) {
    if (broken_ != 0) throw std::logic_error("BeamSet::restore_active needs a fresh beam set");
    std::vector<BeamRecord> kept;
    kept.reserve(bonds.size());
    std::vector<int32_t> slot(slot_of_bond_.size(), kBroken);
    for (std::size_t s = 0; s < slot_of_bond_.size(); ++s)
        if (slot_of_bond_[s] == kPassive) slot[s] = kPassive;
    for (const int32_t b : bonds) {
        if (b < 0 || static_cast<std::size_t>(b) >= slot_of_bond_.size() || slot_of_bond_[b] < 0 || slot[b] != kBroken)
            throw std::invalid_argument("beam " + std::to_string(b) + " cannot be an evaluated beam of this sample");
        slot[b] = static_cast<int32_t>(kept.size());
        kept.push_back(record(static_cast<std::size_t>(slot_of_bond_[b])));
    }
    int64_t broken = 0;
    for (const int32_t s : slot) broken += s == kBroken ? 1 : 0;
    for (std::size_t s = 0; s < kept.size(); ++s) store(s, kept[s]);
    // Slots past the kept beams become padding again, as remove() leaves them.
    for (std::size_t s = kept.size(); s < size_; ++s) {
        i_[s] = j_[s] = 0;
        for (int c = 0; c < columns_; ++c) col(c)[s] = 0.0;
    }
    size_ = kept.size();
    slot_of_bond_.swap(slot);
    broken_ = broken;
}

}  // namespace rockdem
