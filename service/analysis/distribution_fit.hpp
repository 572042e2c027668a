#pragma once
// One quantity's distribution as the `stats` answer gives it: the log-binned
// density, the paper's form fitted above the KS-chosen xmin with bootstrap uncertainties, the pure
// and exponentially truncated power laws in `powerlaw`'s vocabulary, their likelihood-ratio
// comparisons and the exponent against xmin.
//
// Bootstrap: xmin is held at its KS value (re-scanning it per replicate would dominate the
// cost); each replicate resamples the whole sample (single run: the values; ensemble: whole
// runs, docs/model.md §8.2) and refits α, the truncated law and the paper's form from the point
// estimate. Errors are the replicates' standard deviations, ci68 their 16th–84th percentiles.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "analysis/cutoff_power_law.hpp"
#include "analysis/power_law.hpp"
#include "analysis/tail_cells.hpp"

namespace rockdem::analysis {

/// A fit is reliable (docs/model.md §8.5) with at least this many values in its tail ...
inline constexpr int64_t kReliableMinTail = 50;
/// ... spanning at least this factor above xmin (one decade) ...
inline constexpr double kReliableMinSpan = 10;
/// ... a cutoff at least a decade above xmin (not below it, not at its lower bound) and a shape
/// above the lower bound of its search box. The reasons a fit falls short, as the answer's
/// "unreliable" list (empty = reliable).
nlohmann::json unreliable_reasons(const PowerLawFit& pl, const TailCells& cells, const CutoffFit& fit);

struct DistributionOptions {
    bool discrete = false;
    int bootstrap = 100;          ///< replicates; 0 = none (errors null)
    uint64_t seed = 1;
    XminScanOptions scan;
    int max_cells = kDefaultMaxCells;
    int bins_per_decade = 10;
};

/// `values` > 0; `group` (empty, or one entry per value in [0, groups)) names the run of each
/// value so the bootstrap resamples whole runs.
nlohmann::json analyse_distribution(std::span<const double> values, std::span<const int> group, int groups,
                                    const DistributionOptions& options);

}  // namespace rockdem::analysis
