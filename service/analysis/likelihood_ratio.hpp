#pragma once
// Log-likelihood-ratio comparison of two fitted forms on the same tail, as the Python
// `powerlaw` package's loglikelihood_ratio does (Clauset et al. §5.1, Vuong 1989):
// R = Σ (ln p1 − ln p2); for nested forms p = P(χ²_k > 2|R|) with k the number of extra
// parameters (powerlaw uses k = 1); otherwise Vuong's two-sided p = erfc(|R| / √(2 n σ²)),
// σ² the variance of the pointwise differences. R > 0 favours the first form.
#include <span>

namespace rockdem::analysis {

struct LikelihoodRatio {
    double R = 0;              ///< Σ (ln p1 − ln p2)
    double R_normalized = 0;   ///< R / √(n σ²), Vuong's statistic
    double p = 1;
    bool nested = false;
};

/// Pointwise log-densities given per cell with weights (counts).
LikelihoodRatio likelihood_ratio(std::span<const double> log_p1, std::span<const double> log_p2,
                                 std::span<const double> weight, bool nested, int extra_parameters = 1);

}  // namespace rockdem::analysis
