#pragma once
// The profile's one clock: a scoped timer adds the wall time of its scope to a stage's figure
// (StageTimes), and to the step's serial part when given one. A timer opened inside another (the
// sink's calls inside the event stage) hands its time to the outer one, which leaves it out of
// its own stage, so every second counts in exactly one stage. Two reads of the steady clock, no
// allocation, no virtual call: cheap enough for every stage of every step (docs/performance.md).
#include <chrono>

namespace rockdem {

class StageTimer {
public:
    using Clock = std::chrono::steady_clock;

    /// Times the scope into `stage`, and into `*serial` too when it is given.
    explicit StageTimer(double& stage, double* serial = nullptr) noexcept : stage_(stage), serial_(serial) {}
    /// Times the scope into `stage`, and leaves it out of `outer`'s stage.
    StageTimer(double& stage, StageTimer& outer) noexcept : stage_(stage), outer_(&outer) {}
    ~StageTimer() {
        const double dt = std::chrono::duration<double>(Clock::now() - start_).count();
        stage_ += dt - inner_;
        if (serial_) *serial_ += dt;
        if (outer_) outer_->inner_ += dt;
    }
    StageTimer(const StageTimer&) = delete;
    StageTimer& operator=(const StageTimer&) = delete;

private:
    double& stage_;
    double* serial_ = nullptr;
    StageTimer* outer_ = nullptr;
    double inner_ = 0;                    ///< time of the timers inside this one
    Clock::time_point start_ = Clock::now();  ///< last member: the clock is read after the rest is set
};

}  // namespace rockdem
