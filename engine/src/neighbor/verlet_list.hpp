#pragma once
// Verlet neighbour list with skin (docs/model.md §4.5) over any PairSearch.
//
// API
//   VerletList list(std::make_unique<HierarchicalGrid>(), skin);
//   list.set_excluded(ExcludedPairs{bonds});      // pairs never listed (bonded pairs)
//   bool changed = list.update(x, R);             // each step: rebuilds when some particle moved
//                                                 // more than skin/2 since the last build, or when
//                                                 // pairs were allowed, or on the first call
//   list.pairs()                                  // sorted (i < j) candidates: every pair that can
//                                                 // touch before the next rebuild is in it
//   list.allow(i, j)                              // un-exclude a pair (its beam broke): it enters
//                                                 // the list at the next update() without a rebuild
//   list.carry(history)                           // after update() returned true: re-aligns a
//                                                 // per-pair array (tangential springs, …) to the
//                                                 // new pairs; new pairs get T{}
//   list.invalidate()                             // force a rebuild (particles added or removed)
//
// Window form (deposition, docs/model.md §2.2: sleeping spheres are frozen):
//   if (list.needs_rebuild(x, movers)) list.rebuild(x, R, window, moving);
//   needs_rebuild checks only `movers` (the others do not move): true once the two largest
//   displacements since the build sum to more than the skin; a particle that stops moving
//   (falls asleep) is handed to list.retire(x, i), which keeps its displacement in the test.
//   rebuild searches only the particles of `window` (ascending ids) and lists a pair only if
//   one member is `moving`. Ids in pairs() stay indices of x. No excluded pairs in this form.
//
// The list guarantees completeness because a pair can close its gap by at most skin (each
// member moved at most skin/2) before the next rebuild. Not thread-safe; update() may use
// OpenMP inside the search. Output is independent of the thread count.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "neighbor/pair_search.hpp"

namespace rockdem {

/// Re-aligns `values`, parallel to the sorted `previous` pairs, to the sorted `current` pairs:
/// surviving pairs keep their value, new pairs get T{}. O(old + new), allocates once.
template <class T>
void carry_pair_values(std::span<const CandidatePair> previous, std::span<const CandidatePair> current,
                       std::vector<T>& values) {
    std::vector<T> next(current.size(), T{});
    std::size_t a = 0;
    const std::size_t n_old = std::min(previous.size(), values.size());
    for (std::size_t b = 0; b < current.size() && a < n_old; ++b) {
        while (a < n_old && previous[a] < current[b]) ++a;
        if (a < n_old && previous[a] == current[b]) next[b] = values[a];
    }
    values.swap(next);
}

class VerletList {
public:
    VerletList(std::unique_ptr<PairSearch> search, double skin);

    void set_excluded(ExcludedPairs excluded);
    const ExcludedPairs& excluded() const { return excluded_; }

    /// Returns true when pairs() changed (then call carry() for every per-pair array).
    bool update(std::span<const Vec3> x, std::span<const double> radius);
    void invalidate() { valid_ = false; }
    void allow(int32_t i, int32_t j);

    /// Window form (see the file note): true when the largest displacement of `movers` since
    /// the last build plus the next largest (of a mover or a retired particle) exceeds the
    /// skin, or the list was invalidated.
    bool needs_rebuild(std::span<const Vec3> x, std::span<const int32_t> movers) const;
    /// Window form: particle i stops moving (it leaves `movers`); its displacement so far still
    /// counts in needs_rebuild until the next rebuild.
    void retire(std::span<const Vec3> x, int32_t i);
    /// Window form: rebuilds over the particles `window` (ascending), keeping pairs with a
    /// member whose `moving` flag is set. Call carry() afterwards for every per-pair array.
    void rebuild(std::span<const Vec3> x, std::span<const double> radius, std::span<const int32_t> window,
                 std::span<const uint8_t> moving);

    std::span<const CandidatePair> pairs() const { return pairs_; }
    /// Allowed pairs not yet merged into pairs() (they enter at the next update()).
    std::span<const CandidatePair> pending() const { return pending_; }
    /// Positions at the last rebuild: the reference of the skin test.
    std::span<const Vec3> reference_positions() const { return x_at_build_; }
    bool valid() const { return valid_; }
    /// Puts the list back into a saved state (checkpoints): the next update() then decides and
    /// lists exactly as the saved list would have.
    void restore(std::vector<CandidatePair> pairs, std::vector<CandidatePair> pending, std::vector<Vec3> reference,
                 ExcludedPairs excluded, bool valid, int64_t builds) {
        pairs_ = std::move(pairs);
        pending_ = std::move(pending);
        x_at_build_ = std::move(reference);
        excluded_ = std::move(excluded);
        previous_.clear();
        retired2_ = 0;
        valid_ = valid;
        builds_ = builds;
    }
    double skin() const { return skin_; }
    int64_t builds() const { return builds_; }

    /// Re-aligns `values` (parallel to the previous pairs()) to the current pairs().
    template <class T>
    void carry(std::vector<T>& values) const {
        carry_pair_values<T>(previous_, pairs_, values);
    }

private:
    bool needs_rebuild(std::span<const Vec3> x) const;

    std::unique_ptr<PairSearch> search_;
    double skin_;
    ExcludedPairs excluded_;
    std::vector<CandidatePair> pairs_, previous_, pending_;
    std::vector<Vec3> x_at_build_;
    std::vector<Vec3> window_x_;        ///< window form: the searched particles, compacted
    std::vector<double> window_r_;
    std::vector<uint8_t> window_moving_;
    std::vector<CandidatePair> window_pairs_;
    double retired2_ = 0;               ///< window form: largest squared displacement of a retired particle
    bool valid_ = false;
    int64_t builds_ = 0;
};

}  // namespace rockdem
