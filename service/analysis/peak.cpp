#include "analysis/peak.hpp"

#include <stdexcept>
#include <string>

namespace rockdem::analysis {

std::optional<Peak> find_peak(std::span<const CurveRow> curve, int64_t window_steps) {
    if (window_steps < 0)
        throw std::invalid_argument("find_peak: window_steps = " + std::to_string(window_steps) + " must be ≥ 0");
    if (curve.empty()) return std::nullopt;
    for (std::size_t k = 1; k < curve.size(); ++k)
        if (curve[k].step < curve[k - 1].step)
            throw std::invalid_argument("find_peak: curve rows not sorted by step at row " + std::to_string(k));
    const int64_t half = window_steps / 2;
    // Two pointers over the sorted steps keep a running sum of the rows inside the window.
    std::size_t lo = 0, hi = 0;
    double sum = 0;
    std::optional<Peak> best;
    for (std::size_t i = 0; i < curve.size(); ++i) {
        while (hi < curve.size() && curve[hi].step <= curve[i].step + half) sum += curve[hi++].stress;
        while (curve[lo].step < curve[i].step - half) sum -= curve[lo++].stress;
        double mean = sum / static_cast<double>(hi - lo);
        if (!best || mean > best->stress) best = Peak{curve[i].step, curve[i].strain, mean};
    }
    return best;
}

}  // namespace rockdem::analysis
