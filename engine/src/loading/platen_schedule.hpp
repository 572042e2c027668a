#pragma once
// Strain control of the top platen (docs/model.md §6.2): the speed rises linearly from rest to
// its full value ε̇ H_s over `ramp_steps`, then stays constant. During its k-th move (k = 1, 2, …)
// the top layer moves by δ_k = ε̇Δt · H_s · min(1, k/ramp); the strain after k moves is in
// closed form, so it carries no accumulated round-off. Under constant driving the platen moves in
// every step (k = the step); adiabatic driving skips the steps in which it is held.
#include <algorithm>
#include <cstdint>

namespace rockdem {

struct PlatenSchedule {
    double strain_per_step = 1.8e-7;  ///< ε̇Δt at full speed
    int64_t ramp_steps = 0;           ///< 0 = full speed from the first step
    double height = 1;                ///< H_s

    /// Fraction of full speed during step k.
    double speed_fraction(int64_t k) const {
        return ramp_steps <= 0 ? 1.0 : std::min(1.0, static_cast<double>(k) / static_cast<double>(ramp_steps));
    }
    /// Macroscopic strain ε after step k (Σ δ/H_s).
    double strain(int64_t k) const {
        if (ramp_steps <= 0) return strain_per_step * static_cast<double>(k);
        const double r = static_cast<double>(ramp_steps);
        if (k <= ramp_steps) return strain_per_step * static_cast<double>(k) * static_cast<double>(k + 1) / (2 * r);
        return strain_per_step * ((r + 1) / 2 + static_cast<double>(k - ramp_steps));
    }
    double displacement(int64_t k) const { return strain(k) * height; }
    /// Platen speed during step k in R_min/τ0.
    double speed(int64_t k, double dt) const { return strain_per_step * height * speed_fraction(k) / dt; }
};

}  // namespace rockdem
