#pragma once
// Spatial statistics of the burst sequence (docs/model.md §8.4): the RMS distance between
// consecutive bursts against strain, and the correlation integral C(r) of windows of
// consecutive bursts with its log-log slope D2.
#include <nlohmann/json.hpp>
#include <optional>
#include <span>

#include "analysis/bursts.hpp"

namespace rockdem::analysis {

/// The specimen's size, to express distances relative to D0 and H0 (none for imported runs).
struct SampleGeometry {
    double diameter = 0;   ///< D0, R_min
    double height = 0;     ///< H0, R_min
};

/// RMS of |r_{i+1} − r_i| over non-overlapping windows of `window` consecutive pairs of `bursts`
/// (time order): [{"index", "t", "strain", "rms", "over_D0", "over_H0", "pairs"}], plus the
/// shuffled baseline √(2 Σ Var) (the RMS distance of two bursts drawn at random from the set).
nlohmann::json consecutive_distance(std::span<const Burst> bursts, const std::optional<SampleGeometry>& g,
                                    int window = 50);

/// C(r) = 2/(n(n−1)) Σ_{a<b} H(r − |r_a − r_b|) for non-overlapping windows of `window`
/// consecutive bursts of a run, on `points` log-spaced radii from R_min = 1 to 2·H0 (imported:
/// from 10⁻³ to 2× the bursts' bounding-box diagonal).
struct CorrelationWindows {
    struct Window {
        int64_t index = 0;               ///< first burst's index
        double t = 0;                    ///< and time
        double strain = 0;               ///< first burst's strain (NaN when unknown)
        std::optional<BurstPhase> phase; ///< first burst's phase
        std::vector<double> pairs_within;  ///< pairs closer than r_k
    };
    int window = 0;
    std::vector<double> r;
    std::vector<Window> windows;
};
CorrelationWindows correlation_windows(std::span<const Burst> bursts, const std::optional<SampleGeometry>& g,
                                       int window = 200, int points = 24);

/// The windows of one phase (those whose first burst has it; all when phase is empty) as JSON:
/// {"window", "r": [...], "windows": [{"index", "t", "strain", "C", "slope"}],
///  "last_windows": {"count", "C", "slope"}}, D2 = least-squares slope of ln C on ln r over the
/// radii with 0.005 ≤ C ≤ 0.5, per window and for the phase's last four windows pooled (the
/// paper's Fig. 4 uses the last four before failure).
nlohmann::json correlation_integral_json(const CorrelationWindows& w, std::optional<BurstPhase> phase);

}  // namespace rockdem::analysis
