#pragma once
// The tail x ≥ xmin of a sample in the compact form every likelihood here uses: cells with a
// weight (count) and the mean of ln x over their members. Integer data and any sample with few
// distinct values keep one cell per distinct value, so the likelihood is exact. Continuous data
// with more distinct values than max_cells is grouped into max_cells equal cells in ln x; the
// power-law term Σ a·ln x stays exact and the cutoff term Σ (x/x*)^c is taken at each cell's
// mean ln x, a relative error ≤ (c·δ)²/24 per point for cells of width δ in ln x (δ ≈ 0.01 for
// 1024 cells over 4–5 decades: 1e-5 · c², far below the statistical error of any fit here).
// The bootstrap resamples these counts, which is what resampling the points would do.
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "analysis/power_law.hpp"

namespace rockdem::analysis {

struct TailCells {
    double xmin = 0;
    bool discrete = false;
    std::vector<double> log_x;   ///< representative ln x of each cell, ascending
    std::vector<double> weight;  ///< points in each cell (real so resampled counts fit too)
    double below = 0;            ///< points of the sample below xmin (for resampling)
    double max_x = 0;            ///< largest x of the sample
    /// Grouped cells only: the grid in ln x and which cell each grid slot became (−1: empty).
    double grid_l0 = 0, grid_width = 0;
    std::vector<int> grid_to_cell;

    double n() const;            ///< Σ weight
};

inline constexpr int kDefaultMaxCells = 1024;

/// Cells of the tail x ≥ xmin of `s`. Throws std::invalid_argument if the tail is empty.
TailCells make_tail_cells(const SortedSample& s, double xmin, int max_cells = kDefaultMaxCells);

/// Counts of `values` (a subset of the sample the cells were made from, e.g. one run of an
/// ensemble) over the same cells; values below xmin are counted in `below`.
std::vector<double> cell_counts(const TailCells& cells, std::span<const double> values, double& below);

/// A bootstrap replicate: the whole sample (below + tail) resampled with replacement, i.e. a
/// multinomial draw of its size over {below, cells}, drawn by sequential binomials.
TailCells resample(const TailCells& cells, std::mt19937_64& rng);

}  // namespace rockdem::analysis
