#pragma once
// Conditional averages ⟨y⟩(Δ) ∝ Δ^ν (docs/model.md §8.3): log bins in the size Δ (integer-aware),
// mean and median of y per bin, and ν by ordinary (unweighted) least squares of log10⟨y⟩ on
// log10 of the bin's geometric-mean size over the bins holding ≥ min_count bursts.
//
// Unweighted on purpose: with count weights (or inverse-variance weights) the few smallest-Δ
// bins hold most of the bursts and decide the slope, although they carry the least range and
// are where the scaling is least expected to hold; every qualifying bin is one point of the
// relation instead. The error is the larger of two standard errors of that slope: from the
// residual scatter about the line (s²/Sxx, which also catches curvature), and from the
// sampling errors of the bin means (Σ (x_b − x̄)² σ_b² / Sxx², σ_b the standard error of
// log10 of bin b's mean by the delta method, s_b/(⟨y⟩_b √m_b ln 10)).
// Cross-check: ordinary least squares of ln y on ln Δ over the individual bursts (y > 0) in the
// fitted range.
#include <nlohmann/json.hpp>
#include <span>

namespace rockdem::analysis {

struct ScalingOptions {
    int bins_per_decade = 10;
    /// A bin enters the fit with at least this many bursts (and a positive mean).
    int min_count = 10;
    /// Sizes below it are left out altogether (2 for durations: T = 0 for every single break).
    double min_size = 1;
};

/// `size` and `y` of equal length; pairs with Δ < min_size, y < 0 or non-finite are left out
/// (y = 0 counts towards the means: a burst within one instant has T = 0).
/// JSON: {"bins": [{"x", "x_fit", "mean", "median", "count", "log_mean_err"}], "exponent",
///        "exponent_err", "exponent_err_residual", "exponent_err_sampling", "prefactor",
///        "range": [lo, hi], "bins_fitted", "min_count", "min_size", "method", "n", "n_fitted",
///        "burst_exponent"}; exponent null with fewer than 2 fitted bins. "x" is the bin's
///        geometric centre, "x_fit" the geometric mean of its sizes (the abscissa of the fit).
nlohmann::json scaling_relation(std::span<const double> size, std::span<const double> y, const ScalingOptions& options = {});

}  // namespace rockdem::analysis
