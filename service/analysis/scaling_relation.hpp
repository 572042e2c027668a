#pragma once
// Conditional averages ⟨y⟩(Δ) ∝ Δ^ν (docs/model.md §8.2): log bins in the size Δ (integer-aware),
// mean and median of y per bin, and ν by weighted least squares of log10⟨y⟩ on log10 Δ with
// weights = bin counts over the bins holding ≥ min_count bursts (the range is reported).
// Cross-check: ordinary least squares of ln y on ln Δ over the individual bursts in that range.
#include <nlohmann/json.hpp>
#include <span>

namespace rockdem::analysis {

struct ScalingOptions {
    int bins_per_decade = 10;
    int min_count = 5;
};

/// `size` and `y` of equal length; pairs with y ≤ 0 or non-finite are left out.
/// JSON: {"bins": [{"x", "mean", "median", "count"}], "exponent", "exponent_err", "range": [lo, hi],
///        "bins_fitted", "burst_exponent", "n"}; exponents null with fewer than 2 fitted bins.
nlohmann::json scaling_relation(std::span<const double> size, std::span<const double> y, const ScalingOptions& options = {});

}  // namespace rockdem::analysis
