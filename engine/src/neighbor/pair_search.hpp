#pragma once
// Candidate-pair search for polydisperse spheres (docs/model.md §4.5).
//
// API
//   CandidatePair {i, j}                       i < j, dense particle ids
//   within_reach(x_i, x_j, R_i, R_j, skin)     the one pair criterion: |x_i − x_j| < R_i + R_j + skin
//   PairSearch::find(x, R, skin, excluded, out)   all pairs meeting the criterion and not excluded,
//                                              sorted by (i, j); `out` is overwritten
//   HierarchicalGrid   (hierarchical_grid.hpp) multi-level grid, close to linear in N for 1:20 radii
//   BruteForceSearch   (brute_force_search.hpp) O(N²) oracle with exactly the same output (tests)
//   VerletList         (verlet_list.hpp) the list with skin that callers actually use
//   ExcludedPairs      sorted set of pairs never to report (bonded pairs during loading)
//
// Why multi-level: a single grid sized for the largest sphere (2R_max + skin = 40.5) holds
// dozens of small spheres per cell, so the pair scan degenerates. Each level k holds spheres
// with R in [R_min 2^k, R_min 2^{k+1}) on its own grid of cell size 2 R_max(k) + skin. A sphere of
// level a looks for partners only in levels b ≥ a (its own level: j > i), over the cells within
// R_i + R_max(b) + skin, which is at most one cell of level b in each direction; every
// unordered pair is thus found exactly once, by its smaller member (LAMMPS `neighbor multi`).
// Output is sorted, so it does not depend on the thread count.
#include <cstdint>
#include <span>
#include <vector>

#include "rockdem/vec3.hpp"

namespace rockdem {

struct CandidatePair {
    int32_t i = 0, j = 0;  ///< i < j
    friend bool operator==(const CandidatePair&, const CandidatePair&) = default;
    friend bool operator<(const CandidatePair& a, const CandidatePair& b) {
        return a.i != b.i ? a.i < b.i : a.j < b.j;
    }
};

/// The single pair criterion shared by every search, so that grid and oracle agree bit for bit.
inline bool within_reach(const Vec3& x_i, const Vec3& x_j, double r_i, double r_j, double skin) {
    const double reach = r_i + r_j + skin;
    return norm2(x_j - x_i) < reach * reach;
}

/// A sorted set of unordered pairs (i < j). Membership is a binary search.
class ExcludedPairs {
public:
    ExcludedPairs() = default;
    /// Any order, duplicates allowed; (i, j) and (j, i) are the same pair.
    explicit ExcludedPairs(std::span<const CandidatePair> pairs);
    bool contains(int32_t i, int32_t j) const;
    void insert(int32_t i, int32_t j);
    /// Returns true when the pair was present.
    bool erase(int32_t i, int32_t j);
    std::size_t size() const { return keys_.size(); }
    /// The pairs, sorted (checkpoints).
    std::vector<CandidatePair> pairs() const {
        std::vector<CandidatePair> out;
        out.reserve(keys_.size());
        for (const uint64_t k : keys_) out.push_back({static_cast<int32_t>(k >> 32), static_cast<int32_t>(k & 0xffffffffu)});
        return out;
    }
    bool empty() const { return keys_.empty(); }

private:
    static uint64_t key(int32_t i, int32_t j);
    std::vector<uint64_t> keys_;
};

class PairSearch {
public:
    virtual ~PairSearch() = default;
    /// All pairs with within_reach(…, skin) that are not in `excluded`, sorted by (i, j).
    /// Called at list rebuilds only, never per step.
    virtual void find(std::span<const Vec3> x, std::span<const double> radius, double skin,
                      const ExcludedPairs& excluded, std::vector<CandidatePair>& out) = 0;
    /// The pairs of find() (nothing excluded) with at least one member whose `moving` flag is
    /// set (the deposition's window, where most particles are frozen). This default filters
    /// find(); a search may skip the pairs of two frozen particles before testing them.
    virtual void find_moving(std::span<const Vec3> x, std::span<const double> radius, double skin,
                             std::span<const uint8_t> moving, std::vector<CandidatePair>& out) {
        find(x, radius, skin, {}, out);
        std::erase_if(out, [&](const CandidatePair& p) { return !moving[p.i] && !moving[p.j]; });
    }
};

}  // namespace rockdem
