#pragma once
// Peak detection and the stop rule (docs/model.md §6.3, §6.4). The peak is rockdem's one
// definition (rockdem/peak.hpp) over the curve points the run stores, so the stored runs.peak_*
// are reproducible from the stored curve. Stop when, clearly after the peak, σ stays below
// `stop_fraction`·σ_c for `window` consecutive steps, or ε ≥ 3 ε_c, or ε ≥ max_strain.
#include <cstdint>
#include <string>
#include <vector>

#include "checkpoint/checkpoint_file.hpp"
#include "rockdem/peak.hpp"

namespace rockdem {

class StressMonitor {
public:
    /// `window` steps: the peak window and the "consecutive steps" of the stop rule;
    /// `curve_interval`: steps between the curve points the peak is taken from.
    StressMonitor(int window, int curve_interval, double stop_fraction, double max_strain, int64_t ramp_steps);

    /// Records σ and ε after step `step` (a curve point when step is a multiple of the curve
    /// interval); returns the stop reason or "" to continue.
    std::string push(int64_t step, double strain, double stress);

    double peak_stress() const { return peak_ ? peak_->stress : 0; }
    double peak_strain() const { return peak_ ? peak_->strain : 0; }
    int64_t peak_step() const { return peak_ ? peak_->step : 0; }
    double smoothed() const { return tracker_.smoothed(); }

    /// Checkpoints: the peak window, the peak and the stop rule's count of low steps.
    void save(checkpoint::ByteWriter& out) const;
    void restore(checkpoint::ByteReader& in);

private:
    int window_, curve_interval_;
    double stop_fraction_, max_strain_;
    int64_t ramp_steps_;
    PeakTracker tracker_;
    std::optional<StressPeak> peak_;
    int64_t low_run_ = 0;
};

}  // namespace rockdem
