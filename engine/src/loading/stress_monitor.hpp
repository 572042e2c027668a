#pragma once
// Peak detection and the stop rule (docs/model.md §6.3, §6.4). σ is smoothed with a moving
// average over `window` steps (trailing; the peak strain is read at the window's centre so
// it matches the centred average of §6.3). Stop when, clearly after the peak, σ stays below
// `stop_fraction`·σ_c for `window` consecutive steps, or ε ≥ 3 ε_c, or ε ≥ max_strain.
#include <cstdint>
#include <string>
#include <vector>

namespace rockdem {

class StressMonitor {
public:
    StressMonitor(int window, double stop_fraction, double max_strain, int64_t ramp_steps);

    /// Records σ and ε after step `step`; returns the stop reason or "" to continue.
    std::string push(int64_t step, double strain, double stress);

    double peak_stress() const { return peak_stress_; }
    double peak_strain() const { return peak_strain_; }
    int64_t peak_step() const { return peak_step_; }
    double smoothed() const { return count_ > 0 ? sum_ / static_cast<double>(count_) : 0; }

private:
    int window_;
    double stop_fraction_, max_strain_;
    int64_t ramp_steps_;
    std::vector<double> stress_ring_, strain_ring_;
    std::vector<int64_t> step_ring_;
    int64_t count_ = 0;
    std::size_t head_ = 0;
    double sum_ = 0;
    double peak_stress_ = 0, peak_strain_ = 0;
    int64_t peak_step_ = 0;
    int64_t low_run_ = 0;
};

}  // namespace rockdem
