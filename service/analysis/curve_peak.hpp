#pragma once
// The stress peak that splits pre- from post-peak bursts (docs/model.md §6.3, §7.4): rockdem's one
// definition (rockdem/peak.hpp, the engine's), applied to a curve.
#include <optional>
#include <span>

#include "analysis/event_point.hpp"
#include "rockdem/peak.hpp"

namespace rockdem::analysis {

struct Peak {
    int64_t step = 0;       ///< step of σ_c; bursts starting before it are pre-peak
    double strain = 0;      ///< ε_c, the curve's strain at that step
    double stress = 0;      ///< σ_c of the smoothed curve
};

/// The window of §6.3 (rockdem::kPeakWindowSteps, 1000 steps).
inline constexpr int64_t kPeakWindowSteps = rockdem::kPeakWindowSteps;

/// Peak of `curve` (rows sorted by step) as rockdem::PeakTracker defines it: the largest mean
/// over the rows in a window (s − W, s] once s ≥ W, at the window's middle row. A curve shorter
/// than the window → nullopt. Throws std::invalid_argument when rows are not sorted by step or
/// window_steps < 1.
std::optional<Peak> find_peak(std::span<const CurveRow> curve, int64_t window_steps = kPeakWindowSteps);

}  // namespace rockdem::analysis
