#pragma once
// Multi-level cell grid for spheres with radii spanning 1:20; the design note is in pair_search.hpp.
#include <cstdint>
#include <vector>

#include "neighbor/pair_search.hpp"

namespace rockdem {

/// Multi-level grid (see the file note). Keeps its buffers between calls.
class HierarchicalGrid final : public PairSearch {
public:
    void find(std::span<const Vec3> x, std::span<const double> radius, double skin,
              const ExcludedPairs& excluded, std::vector<CandidatePair>& out) override;
    /// Number of levels used by the last find() (for tests and diagnostics).
    int levels() const { return static_cast<int>(levels_.size()); }

private:
    struct Level {
        double cell = 0;          ///< cell edge
        double r_max = 0;         ///< largest radius on this level
        int nx = 0, ny = 0, nz = 0;
        std::vector<int32_t> cell_start;  ///< CSR offsets, size nx·ny·nz + 1
        std::vector<int32_t> members;     ///< particle ids sorted by cell, then id
    };
    std::vector<Level> levels_;
    std::vector<int8_t> level_of_;
    std::vector<std::vector<CandidatePair>> per_thread_;
    Vec3 origin_;
};

}  // namespace rockdem
