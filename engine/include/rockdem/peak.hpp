#pragma once
// The stress peak σ_c, ε_c of a run (docs/model.md §6.3), defined once and used everywhere:
// the engine's stop rule, the stored runs.peak_*, the pre/post split of the statistics and the
// bursts, the page and the export. σ_c is the largest mean stress over the curve points whose
// steps lie in a window (s − W, s] of W = 1000 steps, counted once the run has lasted W steps;
// the peak's step and strain are those of the window's middle point, so peak_step is always
// the step of a stored curve point. Ties keep the earliest window.
#include <cstdint>
#include <optional>
#include <vector>

namespace rockdem {

inline constexpr int64_t kPeakWindowSteps = 1000;

struct StressPeak {
    int64_t step = 0;   ///< step of the window's middle curve point
    double strain = 0;  ///< its strain
    double stress = 0;  ///< σ_c: the window's mean stress
};

/// Follows the peak as curve points arrive in step order. Capacity for the points of one
/// window is reserved up front (`max_points`), so pushing does not allocate in a time step.
class PeakTracker {
public:
    explicit PeakTracker(int64_t window_steps = kPeakWindowSteps, std::size_t max_points = 1024)
        : window_(window_steps) {
        ring_.resize(max_points < 2 ? 2 : max_points);
    }

    void push(int64_t step, double strain, double stress) {
        if (count_ == ring_.size()) grow();
        ring_[(head_ + count_) % ring_.size()] = {step, strain, stress};
        ++count_;
        while (count_ > 0 && ring_[head_].step <= step - window_) {  // keep (step − W, step]
            head_ = (head_ + 1) % ring_.size();
            --count_;
        }
        double sum = 0;  // ≤ W/interval terms, summed afresh: no drift, same order every time
        for (std::size_t k = 0; k < count_; ++k) sum += ring_[(head_ + k) % ring_.size()].stress;
        mean_ = sum / static_cast<double>(count_);
        if (step < window_) return;  // the window must lie inside the run
        if (!peak_ || mean_ > peak_->stress) {
            const Point& mid = ring_[(head_ + (count_ - 1) / 2) % ring_.size()];
            peak_ = StressPeak{mid.step, mid.strain, mean_};
        }
    }

    const std::optional<StressPeak>& peak() const { return peak_; }
    /// Mean stress of the current window (the smoothed curve at the last point).
    double smoothed() const { return mean_; }

    struct Point {
        int64_t step = 0;
        double strain = 0, stress = 0;
    };
    /// The points of the current window, oldest first (checkpoints).
    std::vector<Point> window_points() const {
        std::vector<Point> out(count_);
        for (std::size_t k = 0; k < count_; ++k) out[k] = ring_[(head_ + k) % ring_.size()];
        return out;
    }
    /// Restores a state saved through window_points(), smoothed() and peak(): the next push
    /// sums the same points in the same order.
    void restore(const std::vector<Point>& points, double mean, const std::optional<StressPeak>& peak) {
        if (ring_.size() < points.size() + 1) ring_.resize(points.size() + 1);
        for (std::size_t k = 0; k < points.size(); ++k) ring_[k] = points[k];
        head_ = 0;
        count_ = points.size();
        mean_ = mean;
        peak_ = peak;
    }

private:
    void grow() {
        std::vector<Point> bigger(2 * ring_.size());
        for (std::size_t k = 0; k < count_; ++k) bigger[k] = ring_[(head_ + k) % ring_.size()];
        ring_.swap(bigger);
        head_ = 0;
    }

    int64_t window_;
    std::vector<Point> ring_;
    std::size_t head_ = 0, count_ = 0;
    double mean_ = 0;
    std::optional<StressPeak> peak_;
};

}  // namespace rockdem
