#pragma once
// The intact beams (docs/model.md §3.1–§3.4 constants precomputed per beam), plus the bookkeeping
// that outlives a beam: which sample bond sits in which slot, each particle's bonded partners and
// each bond's initial overlap ξ0 (§2.3 item 5, §4.1).
//
// Storage is a structure of arrays. The hot fields that the beam kernel reads every step are one
// column each, so a batch of consecutive beams is one contiguous load per field; the cold fields
// (bond id, clamp flag) are read only on a break and sit in their own columns. Every column is
// padded past the last beam (`kBeamPadding` entries, i = j = 0), so a batch starting at any slot
// may load a full vector. Broken beams are removed after the force loop, the survivors closing
// ranks in their order (sorted by particle i); `slot_of_bond` is the back-reference that the
// removal fixes up.
//
// The hot fields are as few bytes as the kernel can do with, since at paper size they stream
// from beyond L2 every step (88 bytes per Euler–Bernoulli beam instead of 152):
// - Beams are bonded with their particles at the reference orientation (q = 1), so the frame's
//   axis a and normal b are the same vectors in both particles' body frames: stored once.
// - Euler–Bernoulli stiffnesses: k_b2 = k_b4/2 and k_s6 = 3 k_b4/2 exactly (§3.4), so only
//   k_a, k_b4 and k_t are stored; Timoshenko beams (§3.2) add their own k_b2 and k_s6 columns.
#include <cstdint>
#include <iterator>
#include <span>
#include <utility>
#include <vector>

#include "beam/beam_kernel.hpp"
#include "dynamics/particle_state.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"

namespace rockdem {

/// One intact, evaluated beam as a plain value (assembled from the columns on request).
struct BeamRecord {
    int32_t i = 0, j = 0;       ///< particles, i < j
    int32_t bond = 0;           ///< index into Sample::bonds (the event's beam id)
    bool clamped_end = false;   ///< one end in a clamped layer (§6.3a)
    double L0 = 0;              ///< rest length
    BeamStiffness k;
    BeamFrame frame;
};

enum class BondStatus : uint8_t { none, intact, broken };

/// Entries past the last beam in every column: at least the widest vector batch (16 floats) minus one.
inline constexpr std::size_t kBeamPadding = 16;

/// Read-only pointers to the hot columns, for the beam kernels. Index s < size() + kBeamPadding.
struct BeamColumns {
    const int32_t* i = nullptr;
    const int32_t* j = nullptr;
    const double* L0 = nullptr;
    const double *k_a = nullptr, *kb4 = nullptr, *k_t = nullptr;
    /// Timoshenko beams only; null for Euler–Bernoulli beams, whose k_b2 and k_s6 follow from k_b4.
    const double *kb2 = nullptr, *ks6 = nullptr;
    const double* a[3] = {};  ///< frame.a_i = frame.a_j: .x, .y, .z
    const double* b[3] = {};  ///< frame.b_i = frame.b_j
};

class BeamSet;

/// The active beams as a range of BeamRecord values (`for (const BeamRecord& r : set.active())`,
/// `set.active()[s].bond`, `.size()`).
class BeamRange {
public:
    class iterator {
    public:
        using iterator_category = std::input_iterator_tag;
        using value_type = BeamRecord;
        using difference_type = std::ptrdiff_t;
        using pointer = void;
        using reference = BeamRecord;
        iterator(const BeamSet* set, std::size_t s) : set_(set), s_(s) {}
        BeamRecord operator*() const;
        iterator& operator++() {
            ++s_;
            return *this;
        }
        bool operator==(const iterator& o) const { return s_ == o.s_; }
        bool operator!=(const iterator& o) const { return s_ != o.s_; }

    private:
        const BeamSet* set_;
        std::size_t s_;
    };
    BeamRange(const BeamSet* set, std::size_t size) : set_(set), size_(size) {}
    std::size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    BeamRecord operator[](std::size_t s) const;
    iterator begin() const { return {set_, 0}; }
    iterator end() const { return {set_, size_}; }

private:
    const BeamSet* set_;
    std::size_t size_;
};

class BeamSet {
public:
    /// Bonds of `sample` between particles at their reference orientation (every bonded
    /// particle's q = 1: the bonding frame is then the same in both ends' body frames).
    /// Beams whose both ends are clamped never deform (§6.1): they stay intact but are not
    /// evaluated. Throws std::invalid_argument for bad ids, zero rest length or a bonded
    /// particle that is already turned.
    BeamSet(const Sample& sample, const ParticleState& particles, const BeamParams& params);

    /// Evaluated (intact, not clamp–clamp) beams by slot, sorted by (i, j) at construction.
    BeamRange active() const { return {this, size_}; }
    std::size_t size() const { return size_; }
    /// Slot accessors (s < size()).
    int32_t i(std::size_t s) const { return i_[s]; }
    int32_t j(std::size_t s) const { return j_[s]; }
    int32_t bond(std::size_t s) const { return bond_[s]; }
    bool clamped_end(std::size_t s) const { return clamped_[s] != 0; }
    double rest_length(std::size_t s) const { return col(kL0)[s]; }
    BeamStiffness stiffness(std::size_t s) const;
    BeamFrame frame(std::size_t s) const;
    BeamRecord record(std::size_t s) const;
    /// The hot columns for the kernels.
    BeamColumns columns() const;

    std::size_t bond_count() const { return slot_of_bond_.size(); }
    int64_t broken_count() const { return broken_; }
    double initial_overlap(int32_t bond) const { return xi0_[bond]; }
    /// Whether (i, j) is bonded, and if so the bond id.
    BondStatus status(int32_t i, int32_t j, int32_t* bond = nullptr) const;
    bool intact(int32_t bond) const { return slot_of_bond_[bond] != kBroken; }
    /// (i, j), i < j, of every intact bond, in bond order.
    std::vector<std::pair<int32_t, int32_t>> intact_pairs() const;

    /// Removes the beams in `slots` (any order, no duplicates); the others keep their order.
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
    // Double columns of hot_, each `stride_` long; the last two only for Timoshenko beams.
    enum Column : int { kL0, kKa, kKb4, kKt, kA, kB = kA + 3, kKb2 = kB + 3, kKs6, kAllColumns };
    const double* col(int c) const { return hot_.data() + static_cast<std::size_t>(c) * stride_; }
    double* col(int c) { return hot_.data() + static_cast<std::size_t>(c) * stride_; }
    void store(std::size_t s, const BeamRecord& r);
    void move_slot(std::size_t to, std::size_t from);

    std::size_t size_ = 0, stride_ = 0;
    int columns_ = kKb2;               ///< kKb2 (Euler–Bernoulli) or kAllColumns (Timoshenko)
    std::vector<int32_t> i_, j_;       ///< hot, padded
    std::vector<double> hot_;          ///< columns_ columns of stride_ doubles
    std::vector<int32_t> bond_;        ///< cold
    std::vector<uint8_t> clamped_;     ///< cold
    std::vector<int32_t> slot_of_bond_;
    std::vector<double> xi0_;
    std::vector<int32_t> partner_offset_;  ///< CSR over particles
    std::vector<int32_t> partner_, partner_bond_;
    int64_t broken_ = 0;
};

inline BeamRecord BeamRange::operator[](std::size_t s) const { return set_->record(s); }
inline BeamRecord BeamRange::iterator::operator*() const { return set_->record(s_); }

}  // namespace rockdem
