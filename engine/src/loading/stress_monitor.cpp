#include "loading/stress_monitor.hpp"

#include <stdexcept>

namespace rockdem {

StressMonitor::StressMonitor(int window, double stop_fraction, double max_strain, int64_t ramp_steps)
    : window_(window), stop_fraction_(stop_fraction), max_strain_(max_strain), ramp_steps_(ramp_steps),
      stress_ring_(window, 0.0), strain_ring_(window, 0.0), step_ring_(window, 0) {
    if (window < 1) throw std::invalid_argument("stress window must be >= 1");
}

std::string StressMonitor::push(int64_t step, double strain, double stress) {
    // The trailing window; the sum is recomputed when the ring wraps so no drift accumulates.
    if (count_ >= window_) sum_ -= stress_ring_[head_];
    stress_ring_[head_] = stress;
    strain_ring_[head_] = strain;
    step_ring_[head_] = step;
    sum_ += stress;
    head_ = (head_ + 1) % window_;
    if (count_ < window_) ++count_;
    if (head_ == 0) {
        sum_ = 0;
        for (const double s : stress_ring_) sum_ += s;
    }
    const double mean = sum_ / static_cast<double>(count_);
    if (count_ == window_ && mean > peak_stress_) {
        const std::size_t centre = (head_ + window_ / 2) % window_;  // oldest + window/2
        peak_stress_ = mean;
        peak_strain_ = strain_ring_[centre];
        peak_step_ = step_ring_[centre];
    }
    if (strain >= max_strain_) return "max_strain";
    // "After the peak" only once the peak lies a full window behind and the ramp is over.
    const bool after_peak = peak_stress_ > 0 && step > peak_step_ + window_ && step > ramp_steps_ + window_;
    if (!after_peak) return "";
    low_run_ = stress < stop_fraction_ * peak_stress_ ? low_run_ + 1 : 0;
    if (low_run_ >= window_) return "stress_dropped";
    if (strain >= 3 * peak_strain_) return "three_peak_strain";
    return "";
}

}  // namespace rockdem
