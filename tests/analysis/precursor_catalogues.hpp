#pragma once
// Catalogues with known answers for the precursor analyses: Gutenberg–Richter magnitudes
// (exponential above m0, optionally thinned by a detection ramp), Omori–Utsu sequences, and
// event times whose inverse rate falls linearly to zero at a failure time.
#include <cmath>
#include <random>
#include <vector>

#include "analysis/b_value.hpp"
#include "analysis/omori.hpp"

namespace rockdem::analysis::test {

/// Magnitudes whose binned values (bin) start at m0: continuous m = m0 − bin/2 + Exp(b ln 10).
/// With ramp_sigma > 0 each is kept with probability Φ((m − ramp_mu)/ramp_sigma).
inline std::vector<double> draw_magnitudes(std::size_t n, double b, double m0, double bin, std::mt19937_64& rng,
                                           double ramp_mu = 0, double ramp_sigma = 0) {
    std::exponential_distribution<double> e(b * std::log(10.0));
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> out;
    while (out.size() < n) {
        const double m = m0 - bin / 2 + e(rng);
        if (ramp_sigma > 0 && u(rng) > 0.5 * std::erfc(-(m - ramp_mu) / (ramp_sigma * std::sqrt(2.0)))) continue;
        out.push_back(bin > 0 ? std::round(m / bin) * bin : m);
    }
    return out;
}

/// One Omori–Utsu sequence on [0, T]: Poisson(K I(T)) delays drawn from (τ + c)^−p by inversion.
inline OmoriSequence draw_sequence(double K, double p, double c, double T, std::mt19937_64& rng) {
    OmoriSequence q;
    q.window = T;
    const double total = omori_integral(T, c, p);
    std::poisson_distribution<int> count(K * total);
    std::uniform_real_distribution<double> u(0, 1);
    const int n = count(rng);
    for (int i = 0; i < n; ++i) {
        const double target = u(rng) * total;  // ∫_0^τ = target
        const double tau = std::abs(p - 1) < 1e-12 ? c * std::expm1(target / c)
                                                   : std::pow(std::pow(c, 1 - p) + (1 - p) * target, 1 / (1 - p)) - c;
        q.tau.push_back(tau);
    }
    std::sort(q.tau.begin(), q.tau.end());
    return q;
}

/// Event times of a Poisson process of rate 1/(A (t_f − t)) from t = 0: its compensator is
/// Λ(t) = ln(t_f/(t_f − t))/A, so t_i = t_f (1 − e^{−A s_i}) with s_i unit-rate arrivals.
/// `exact`: s_i = i, for which the inverse rate of every window is exactly linear in its mid time.
inline std::vector<double> draw_failure_times(double t_f, double A, double until, std::mt19937_64& rng, bool exact = false) {
    std::exponential_distribution<double> e(1.0);
    std::vector<double> out;
    double s = 0;
    while (true) {
        s += exact ? 1.0 : e(rng);
        const double t = t_f * -std::expm1(-A * s);
        if (t > until) break;
        out.push_back(t);
    }
    return out;
}

}  // namespace rockdem::analysis::test
