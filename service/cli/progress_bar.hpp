#pragma once
// A progress bar on stderr for long foreground work (`rockdem run`, `rockdem bench`).
// On a terminal it redraws one line at most 5 times a second; otherwise (CI, pipes) it prints
// a plain line whenever the phase changes or another tenth of the phase is done.
#include <chrono>
#include <cstdio>
#include <string>

#include "rockdem/events.hpp"

namespace rockdem::cli {

class ProgressBar {
public:
    explicit ProgressBar(std::FILE* out = stderr);
    ~ProgressBar();
    void update(const Progress& p);
    /// Ends the bar's line so that later output starts on a fresh line.
    void finish();

private:
    std::FILE* out_;
    bool tty_;
    bool drawn_ = false;
    Phase last_phase_ = Phase::done;
    int last_tenth_ = -1;
    std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace rockdem::cli
