#pragma once
// The stress peak that splits pre- from post-peak bursts (docs/model.md §6.3, §7.4): the maximum of
// the curve smoothed by a centred moving average, so that wave noise does not pick a spike.
#include <optional>
#include <span>

#include "analysis/event_point.hpp"

namespace rockdem::analysis {

struct Peak {
    int64_t step = 0;       ///< step of σ_c; bursts starting before it are pre-peak
    double strain = 0;      ///< ε_c, the curve's strain at that step
    double stress = 0;      ///< σ_c of the smoothed curve
};

/// Default smoothing window of §6.3: about 1000 steps.
inline constexpr int64_t kPeakWindowSteps = 1000;

/// Peak of `curve` (rows sorted by step) smoothed with a centred moving average over all rows
/// with |step_j − step_i| ≤ window_steps/2. Empty curve → nullopt. Throws std::invalid_argument
/// when rows are not sorted by step or window_steps < 0.
std::optional<Peak> find_peak(std::span<const CurveRow> curve, int64_t window_steps = kPeakWindowSteps);

}  // namespace rockdem::analysis
