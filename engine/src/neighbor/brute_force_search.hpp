#pragma once
// O(N²) pair search: the test oracle for HierarchicalGrid, behind the same interface.
#include "neighbor/pair_search.hpp"

namespace rockdem {

/// The O(N²) oracle: same criterion, same output order.
class BruteForceSearch final : public PairSearch {
public:
    void find(std::span<const Vec3> x, std::span<const double> radius, double skin,
              const ExcludedPairs& excluded, std::vector<CandidatePair>& out) override;
};

}  // namespace rockdem
