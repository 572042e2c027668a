#pragma once
// Two-sample Kolmogorov–Smirnov test: are two catalogues (burst sizes, waiting times) drawn from
// the same distribution? D = sup |F_a − F_b| over the pooled values; the p-value is the
// asymptotic Kolmogorov distribution at λ = (√n_e + 0.12 + 0.11/√n_e) D with
// n_e = n_a n_b/(n_a + n_b) (Stephens' small-sample correction, as in Numerical Recipes §14.3).
// Ties (integer sizes) are handled by stepping both CDFs past every copy of a value at once.
#include <span>

namespace rockdem::analysis {

struct TwoSampleKs {
    double D = 0;      ///< largest distance between the two empirical CDFs
    double p = 1;      ///< probability of a D at least this large if both come from one distribution
    long n_a = 0, n_b = 0;
};

/// Q_KS(λ) = 2 Σ_{k≥1} (−1)^{k−1} exp(−2 k² λ²): the Kolmogorov survival function.
double kolmogorov_survival(double lambda);

/// Both samples must be non-empty; they need not be sorted.
TwoSampleKs two_sample_ks(std::span<const double> a, std::span<const double> b);

}  // namespace rockdem::analysis
