#pragma once
// Pieces of the pulse measurement of c_L (docs/model.md §6.5), apart so tests can check them:
// the half-sine pulse of the top clamp, where the wave enters and leaves the free part of the
// sample, and the 10 % crossing time of a recorded force.
#include <cmath>
#include <cstddef>
#include <vector>

namespace rockdem {

class LoadingSimulation;

/// The top clamp's velocity v(t) = v_max sin(π t/T) for 0 < t < T, then 0; its displacement
/// u(t) = v_max T/π (1 − cos(π t/T)) ends at `final_displacement` = 2 v_max T/π.
struct HalfSinePulse {
    double duration = 200;
    double final_displacement = 0;

    double peak_speed() const { return final_displacement * kPi / (2 * duration); }
    double speed(double t) const { return t > 0 && t < duration ? peak_speed() * std::sin(kPi * t / duration) : 0.0; }
    double displacement(double t) const {
        if (t <= 0) return 0;
        if (t >= duration) return final_displacement;
        return 0.5 * final_displacement * (1 - std::cos(kPi * t / duration));
    }

    static constexpr double kPi = 3.14159265358979323846;
};

/// z of the two planes between which the pulse is timed, from the beams joining a clamp
/// particle to a free one, weighted by their axial stiffness along z (k_a n_z²), at bonding.
/// σ_top is the force of those beams on the moving clamp: it follows the outgoing wave at the
/// beams' midpoints (a chain: k (u_N − u_{N−1}) ≈ k a/c · v(t − a/2c)). σ_bottom sums incident
/// and reflected wave at the rigid clamp, whose delays average to that of the clamp particles'
/// centres (k u_1 ≈ 2 k a/c · v(t − H/c)). So: top = the beams' midpoints, bottom = their clamp ends.
struct ClampInterfaces {
    double top = 0, bottom = 0;
    double distance() const { return top - bottom; }
};
ClampInterfaces clamp_interfaces(const LoadingSimulation& sim);

/// The time at which `series` (sample k taken at time (k + 1)·dt) last rises through `level`
/// before index `peak`, interpolated linearly (the series is 0 at time 0: the sample at rest).
double rise_time(const std::vector<double>& series, std::size_t peak, double level, double dt);

}  // namespace rockdem
