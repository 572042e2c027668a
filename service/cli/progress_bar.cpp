#include "progress_bar.hpp"

#include <algorithm>
#include <unistd.h>

namespace rockdem::cli {

ProgressBar::ProgressBar(std::FILE* out) : out_(out), tty_(isatty(fileno(out)) != 0) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(const Progress& p) {
    const double f = std::clamp(p.fraction, 0.0, 1.0);
    const auto now = std::chrono::steady_clock::now();
    const bool new_phase = p.phase != last_phase_;
    if (tty_) {
        if (!new_phase && now - last_draw_ < std::chrono::milliseconds(200)) return;
        constexpr int kWidth = 30;
        const int filled = static_cast<int>(f * kWidth + 0.5);
        std::string bar(filled, '#');
        bar.append(kWidth - filled, '.');
        std::fprintf(out_, "\r%-9s [%s] %5.1f%%  step %lld  strain %.5f ", phase_name(p.phase), bar.c_str(),
                     100 * f, static_cast<long long>(p.step), p.strain);
        drawn_ = true;
    } else {
        const int tenth = static_cast<int>(f * 10);
        if (!new_phase && tenth == last_tenth_) return;
        std::fprintf(out_, "%s %3d%%  step %lld  strain %.5f\n", phase_name(p.phase), tenth * 10,
                     static_cast<long long>(p.step), p.strain);
        last_tenth_ = tenth;
    }
    std::fflush(out_);
    last_phase_ = p.phase;
    last_draw_ = now;
}

void ProgressBar::finish() {
    if (tty_ && drawn_) std::fputc('\n', out_);
    drawn_ = false;
}

}  // namespace rockdem::cli
