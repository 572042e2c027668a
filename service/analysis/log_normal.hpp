#pragma once
// The log-normal alternative of docs/model.md §8.2 on the same tail as the power-law forms:
// p(x) = g(x)/Z on x ≥ xmin with g(x) = (1/x) exp(−(ln x − μ)²/(2σ²)), the `powerlaw`
// package's `lognormal` (parameters mu, sigma). Continuous: Z = σ√(2π) · ½ erfc((ln xmin − μ)/(σ√2)).
// Integers: Z = Σ_{k ≥ xmin} g(k), the first 64 terms explicitly and the rest as
// ∫_{M−½}^∞ g + g'(M−½)/24 (midpoint Euler–Maclaurin, as cutoff_power_law does); the integral
// is the erfc above.
//
// Fit: maximum likelihood by Nelder–Mead in (a0, ln σ), where a0 = 1 + (ln xmin − μ)/σ² is the
// log-log slope −d ln p/d ln x at xmin. In these coordinates the power-law limit (σ → ∞ with
// μ = ln xmin − (a0 − 1)σ², where the log-normal becomes x^-a0) is an ordinary point of the
// search instead of μ → −∞. σ is bounded smoothly to [0.02, 10·max(1, ln(max_x/xmin))]: at the
// upper bound the log-log slope changes by < 1/(100 L) over the data's range L = ln(max_x/xmin),
// i.e. the data show no log-normal curvature; the fit reports that bound (`at_bound`).
#include <vector>

#include "analysis/fit_bounds.hpp"
#include "analysis/tail_cells.hpp"

namespace rockdem::analysis {

struct LogNormalModel {
    double mu = 0;      ///< μ, mean of ln x of the untruncated law
    double sigma = 1;   ///< σ > 0, its standard deviation
};

/// ln(½ erfc(z)) for any z, without underflow (asymptotic series beyond z = 20).
double log_half_erfc(double z);

/// ln Z of g on [xmin, ∞) (continuous) or {xmin, xmin + 1, …} (integers).
double log_normal_log_normaliser(const LogNormalModel& m, double xmin, bool discrete);

/// ln p at ln x = log_x for the normaliser log_z.
inline double log_normal_log_pdf(const LogNormalModel& m, double log_x, double log_z) {
    const double d = log_x - m.mu;
    return -log_x - d * d / (2 * m.sigma * m.sigma) - log_z;
}

struct LogNormalFit {
    LogNormalModel model;
    double log_likelihood = 0;
    bool converged = false;
    std::vector<BoundHit> at_bound;   ///< σ at a bound (upper: the power-law limit)
};

/// Maximum-likelihood fit on the tail cells. Throws std::invalid_argument on an empty tail.
LogNormalFit fit_log_normal(const TailCells& cells);

/// Per-cell ln p of the fitted law (for likelihood-ratio tests).
std::vector<double> log_normal_log_pdfs(const TailCells& cells, const LogNormalModel& m);

}  // namespace rockdem::analysis
