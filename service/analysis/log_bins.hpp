#pragma once
// Logarithmic binning (docs/model.md §8.2): the probability density p_k = n_k / (N w_k) of a
// sample, and the bin layout shared by the conditional averages. Continuous data use bins of
// equal width in log10 x (bins_per_decade per decade); integer data use bins whose edges are
// half-integers, w_k being the number of integers in the bin, so small sizes are not distorted.
#include <cstdint>
#include <span>
#include <vector>

namespace rockdem::analysis {

struct LogBin {
    double lo = 0, hi = 0;   ///< continuous: [lo, hi); integer: the integers lo..hi inclusive
    double x = 0;            ///< geometric centre √(lo·hi)
    double width = 0;        ///< hi − lo, or the number of integers in the bin
    bool integer = false;    ///< hi is inclusive
};

/// Bins covering [min, max] of positive values. Integer bins start at 1, 2, 3, … and follow
/// round(10^{k/bins_per_decade}) once those are more than one apart.
std::vector<LogBin> log_bins(double min, double max, bool discrete, int bins_per_decade);

/// Index of the bin holding x (bins as made by log_bins for a range containing x).
std::size_t bin_index(std::span<const LogBin> bins, double x);

struct DensityPoint {
    double x = 0, p = 0;
    int64_t count = 0;
};

/// Non-empty bins of the density of `values` (all > 0), normalised by the number of values.
std::vector<DensityPoint> log_density(std::span<const double> values, bool discrete, int bins_per_decade);

}  // namespace rockdem::analysis
