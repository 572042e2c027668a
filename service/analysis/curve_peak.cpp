#include "analysis/curve_peak.hpp"

#include <stdexcept>
#include <string>

namespace rockdem::analysis {

std::optional<Peak> find_peak(std::span<const CurveRow> curve, int64_t window_steps) {
    if (window_steps < 1)
        throw std::invalid_argument("find_peak: window_steps = " + std::to_string(window_steps) + " must be ≥ 1");
    for (std::size_t k = 1; k < curve.size(); ++k)
        if (curve[k].step < curve[k - 1].step)
            throw std::invalid_argument("find_peak: curve rows not sorted by step at row " + std::to_string(k));
    PeakTracker tracker(window_steps);
    for (const auto& row : curve) tracker.push(row.step, row.strain, row.stress);
    if (!tracker.peak()) return std::nullopt;
    return Peak{tracker.peak()->step, tracker.peak()->strain, tracker.peak()->stress};
}

}  // namespace rockdem::analysis
