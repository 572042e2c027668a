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
    /// As find(), pairs with a moving member only: a frozen particle scans only the moving
    /// members of the cells around it (each cell lists its moving members first).
    void find_moving(std::span<const Vec3> x, std::span<const double> radius, double skin,
                     std::span<const uint8_t> moving, std::vector<CandidatePair>& out) override;
    /// Number of levels used by the last find() (for tests and diagnostics).
    int levels() const { return static_cast<int>(levels_.size()); }

private:
    void search(std::span<const Vec3> x, std::span<const double> radius, double skin, const ExcludedPairs& excluded,
                std::span<const uint8_t> moving, std::vector<CandidatePair>& out);
    struct Level {
        double cell = 0;          ///< cell edge
        double r_max = 0;         ///< largest radius on this level
        int nx = 0, ny = 0, nz = 0;
        std::vector<int32_t> cell_start;  ///< CSR offsets, size nx·ny·nz + 1
        std::vector<int32_t> members;     ///< particle ids sorted by cell (moving ones first), then id
        std::vector<int32_t> moving_end;  ///< with moving flags: per cell, end of its moving members
    };
    std::vector<Level> levels_;
    std::vector<int8_t> level_of_;
    std::vector<std::vector<CandidatePair>> per_thread_;
    Vec3 origin_;
};

}  // namespace rockdem
