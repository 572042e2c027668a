#include "neighbor/brute_force_search.hpp"

namespace rockdem {

void BruteForceSearch::find(std::span<const Vec3> x, std::span<const double> radius, double skin,
                            const ExcludedPairs& excluded, std::vector<CandidatePair>& out) {
    out.clear();
    const auto n = static_cast<int32_t>(x.size());
    for (int32_t i = 0; i < n; ++i)
        for (int32_t j = i + 1; j < n; ++j)
            if (within_reach(x[i], x[j], radius[i], radius[j], skin) && !excluded.contains(i, j))
                out.push_back({i, j});
}

}  // namespace rockdem
