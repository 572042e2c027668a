#pragma once
// Catalogues for the finite-size-scaling tests: pre-peak sizes drawn from
// Δ^−τ exp(−Δ/(c·N^D)) (a known collapse), as plain ScalingRuns (stored ones:
// tests/projection/stored_scaling_runs.hpp).
#include <random>
#include <string>
#include <vector>

#include "analysis/finite_size_scaling.hpp"
#include "analysis/synthetic.hpp"

namespace rockdem::analysis::test {

struct ScalingTruth {
    double tau = 1.8, d = 0.9, c = 0.05;
    double cutoff(double n) const { return c * std::pow(n, d); }
};

/// `count` sizes of a run of N particles (integers ≥ 1).
inline std::vector<double> draw_sizes(const ScalingTruth& truth, double n, std::size_t count, std::mt19937_64& rng) {
    return DiscreteSampler(truth.tau, 1, truth.cutoff(n), 1.0).draw(count, rng);
}

}  // namespace rockdem::analysis::test
