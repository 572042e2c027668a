#pragma once
// The intact beams as one dense array (docs/model.md §3.1–§3.4 constants precomputed per beam),
// plus the bookkeeping that outlives a beam: which sample bond sits in which slot, each
// particle's bonded partners and each bond's initial overlap ξ0 (§2.3 item 5, §4.1).
// Broken beams are swap-removed after the force loop; `slot_of_bond` is the back-reference
// that the swap fixes up, and the record keeps its original bond id for the events.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "beam/beam_kernel.hpp"
#include "dynamics/particle_state.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"

namespace rockdem {

/// One intact, evaluated beam. 168 bytes.
struct BeamRecord {
    int32_t i = 0, j = 0;       ///< particles, i < j
    int32_t bond = 0;           ///< index into Sample::bonds (the event's beam id)
    bool clamped_end = false;   ///< one end in a clamped layer (§6.3a)
    double L0 = 0;              ///< rest length
    BeamStiffness k;
    BeamFrame frame;
};

enum class BondStatus : uint8_t { none, intact, broken };

class BeamSet {
public:
    /// Bonds of `sample` with the particles' current rotations as the bonding frames.
    /// Beams whose both ends are clamped never deform (§6.1): they stay intact but are not
    /// evaluated. Throws std::invalid_argument for bad ids or zero rest length.
    BeamSet(const Sample& sample, const ParticleState& particles, const BeamParams& params);

    std::span<const BeamRecord> active() const { return beams_; }
    std::size_t bond_count() const { return slot_of_bond_.size(); }
    int64_t broken_count() const { return broken_; }
    double initial_overlap(int32_t bond) const { return xi0_[bond]; }
    /// Whether (i, j) is bonded, and if so the bond id.
    BondStatus status(int32_t i, int32_t j, int32_t* bond = nullptr) const;
    bool intact(int32_t bond) const { return slot_of_bond_[bond] != kBroken; }
    /// (i, j), i < j, of every intact bond, in bond order.
    std::vector<std::pair<int32_t, int32_t>> intact_pairs() const;

    /// Removes the beams in `slots` (any order, no duplicates) by swap-with-last.
    void remove(std::span<int32_t> slots);

    /// The bond ids of the evaluated beams in slot order (checkpoints): the order decides
    /// which lane sums which beam, hence the floating-point sums.
    std::vector<int32_t> active_bonds() const;
    /// Keeps exactly the beams of `bonds`, in that slot order, and marks every other evaluated
    /// bond broken. The set must be freshly constructed (all intact). Throws
    /// std::invalid_argument for an unknown, passive or repeated bond id.
    void restore_active(std::span<const int32_t> bonds);

private:
    static constexpr int32_t kBroken = -1;
    static constexpr int32_t kPassive = -2;  ///< intact between two clamped particles
    std::vector<BeamRecord> beams_;
    std::vector<int32_t> slot_of_bond_;
    std::vector<double> xi0_;
    std::vector<int32_t> partner_offset_;  ///< CSR over particles
    std::vector<int32_t> partner_, partner_bond_;
    int64_t broken_ = 0;
};

}  // namespace rockdem
