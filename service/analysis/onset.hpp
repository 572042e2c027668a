#pragma once
// Where breaking starts (docs/model.md §8.1, the paper's "first breaks at ε ≈ 0.0015"). The
// first break's strain is a single order statistic and so outlier-prone: one weak beam can
// break long before the rest. Beside it, two robust onsets: the strain of the 5th break and
// the strain by which 0.5 % of the pre-peak breaks have happened.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>

#include "analysis/event_point.hpp"

namespace rockdem::analysis {

inline constexpr int64_t kOnsetRank = 5;          ///< the "5th break"
inline constexpr double kOnsetFraction = 0.005;   ///< 0.5 % of the pre-peak breaks

struct Onset {
    double first_strain = std::numeric_limits<double>::quiet_NaN();
    double rank_strain = std::numeric_limits<double>::quiet_NaN();      ///< of break kOnsetRank
    double fraction_strain = std::numeric_limits<double>::quiet_NaN();  ///< of break fraction_break
    int64_t fraction_break = 0;     ///< max(1, ⌈kOnsetFraction · pre_peak_breaks⌉), 1-based
    int64_t pre_peak_breaks = 0;    ///< every break when the run has no peak
};

/// Breaks a run must provide (its first ones, in time order) for the onset.
int64_t onset_breaks_needed(int64_t pre_peak_breaks);

/// The onset from the run's first breaks in time order (at least onset_breaks_needed of them
/// when the run has that many). None without breaks or when the first break's strain is unknown
/// (imported catalogues); a rank beyond the given breaks stays NaN.
std::optional<Onset> find_onset(std::span<const EventPoint> first_breaks, int64_t pre_peak_breaks);

/// {"first_break_strain", "fifth_break_strain", "fraction", "fraction_break",
///  "fraction_break_strain", "pre_peak_breaks"} (NaN → null), or null.
nlohmann::json onset_json(const std::optional<Onset>& onset);

}  // namespace rockdem::analysis
