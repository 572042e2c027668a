#include "loading/stress_monitor.hpp"

#include <algorithm>
#include <stdexcept>

namespace rockdem {

StressMonitor::StressMonitor(int window, int curve_interval, double stop_fraction, double max_strain,
                             int64_t ramp_steps)
    : window_(window), curve_interval_(curve_interval), stop_fraction_(stop_fraction), max_strain_(max_strain),
      ramp_steps_(ramp_steps),
      tracker_(window, static_cast<std::size_t>(window / std::max(1, curve_interval)) + 2) {
    if (window < 1) throw std::invalid_argument("stress window must be >= 1");
    if (curve_interval < 1) throw std::invalid_argument("curve interval must be >= 1");
}

std::string StressMonitor::push(int64_t step, double strain, double stress) {
    if (step % curve_interval_ == 0) {
        tracker_.push(step, strain, stress);
        peak_ = tracker_.peak();
    }
    if (strain >= max_strain_) return "max_strain";
    // "After the peak" only once the peak lies a full window behind and the ramp is over.
    const bool after_peak = peak_stress() > 0 && step > peak_step() + window_ && step > ramp_steps_ + window_;
    if (!after_peak) return "";
    low_run_ = stress < stop_fraction_ * peak_stress() ? low_run_ + 1 : 0;
    if (low_run_ >= window_) return "stress_dropped";
    if (strain >= 3 * peak_strain()) return "three_peak_strain";
    return "";
}

void StressMonitor::save(checkpoint::ByteWriter& out) const {
    out.array("monitor.window", tracker_.window_points());
    out.value("monitor.mean", tracker_.smoothed());
    const uint8_t has_peak = peak_ ? 1 : 0;
    out.value("monitor.has_peak", has_peak);
    out.value("monitor.peak", peak_.value_or(StressPeak{}));
    out.value("monitor.low_run", low_run_);
}

void StressMonitor::restore(checkpoint::ByteReader& in) {
    const auto points = in.array<PeakTracker::Point>("monitor.window");
    const double mean = in.value<double>("monitor.mean");
    const bool has_peak = in.value<uint8_t>("monitor.has_peak") != 0;
    const StressPeak peak = in.value<StressPeak>("monitor.peak");
    low_run_ = in.value<int64_t>("monitor.low_run");
    tracker_.restore(points, mean, has_peak ? std::optional<StressPeak>(peak) : std::nullopt);
    peak_ = tracker_.peak();
}

}  // namespace rockdem
