#pragma once
// The paper's form p(x) = x^-a · exp(−(x/x*)^c) / Z on x ≥ xmin (docs/model.md §8.2), its
// exponentially truncated special case c = 1 (the `powerlaw` package's truncated_power_law,
// λ = 1/x*), and their maximum-likelihood fits on TailCells.
//
// Z: continuous data by composite Gauss–Legendre quadrature in u = ln x (the integrand
// e^{(1−a)u − e^{c(u − ln x*)}} is smooth in u and its cutoff region is resolved by panels
// across which (x/x*)^c grows by at most 2); integer data by the explicit sum over the first 64 integers and the quadrature
// with an Euler–Maclaurin correction for the rest (error O(f'''/1920), below 1e-10 relative).
// Fit: Nelder–Mead on (a, ln x*, ln c) mapped smoothly into bounds: ln x* within
// [ln xmin − 3, ln max_x + 7] and c within [0.1, 5]. A cutoff at the upper bound means the data
// show no cutoff within their range (reported, not hidden).
#include <cmath>
#include <optional>
#include <vector>

#include "analysis/fit_bounds.hpp"
#include "analysis/tail_cells.hpp"

namespace rockdem::analysis {

struct CutoffModel {
    double exponent = 2;     ///< a
    double log_cutoff = 0;   ///< ln x*
    double shape = 1;        ///< c
};

/// ln Z of the model on [xmin, ∞) (continuous) or {xmin, xmin+1, …} (discrete).
double cutoff_log_normaliser(const CutoffModel& m, double xmin, bool discrete);

/// ln p(x) at ln x = log_x, for the model normalised with ln Z = log_z.
inline double cutoff_log_pdf(const CutoffModel& m, double log_x, double log_z);

/// Σ weight · ln p over the cells.
double cutoff_log_likelihood(const TailCells& cells, const CutoffModel& m);

struct CutoffFit {
    CutoffModel model;
    double log_likelihood = 0;
    bool cutoff_at_bound = false;   ///< ln x* ended at a bound (either; see at_bound): no cutoff resolved
    /// Every parameter that ended at a bound: "cutoff" (ln x* within 0.05 of either end) and,
    /// with a free shape, "shape" (ln c within 0.02 of ln 0.1 or ln 5). With the cutoff at its
    /// upper bound the shape is not constrained by the data at all.
    std::vector<BoundHit> at_bound;
    bool converged = false;
    int evaluations = 0;
};

struct CutoffFitOptions {
    bool free_shape = true;          ///< false: c fixed at 1 (exponentially truncated)
    std::optional<CutoffModel> start;  ///< default: a from the pure power law, x* = max_x, c = 1
    /// Hold the exponent at this value and fit only the cutoff (and shape): a profile point.
    std::optional<double> fixed_exponent;
    double x_tolerance = 1e-5;       ///< in the optimiser's coordinates (a itself, logits of the rest)
    double initial_step = 0.2;
    bool restart = true;             ///< restart once from the optimum
};

/// Maximum-likelihood fit. Throws std::invalid_argument on an empty tail.
CutoffFit fit_cutoff_power_law(const TailCells& cells, const CutoffFitOptions& options = {});

/// ln L maximised over the cutoff and shape with the exponent held at `exponent`, from `start`.
double profile_log_likelihood(const TailCells& cells, double exponent, const CutoffModel& start);

/// The profile-likelihood interval of the exponent: the a on either side of the joint optimum
/// `best` (a fit with free shape) where the profile ln L has dropped by `drop` below
/// best.log_likelihood. drop = 1.92 (χ²₁ 95 % / 2) gives a 95 % interval, 0.5 a 68 % one.
/// `step` is the first probe's distance from the optimum (e.g. a bootstrap error; default 0.05).
/// An end not reached within 5 of the optimum is NaN. The profile's nuisance parameters stay
/// inside the fit's search box, so where they sit at a bound the interval is conditional on it.
struct ProfileInterval {
    double lo = NAN, hi = NAN;
    double drop = 0;
};
inline constexpr double kProfileDrop95 = 1.92;
ProfileInterval profile_exponent_interval(const TailCells& cells, const CutoffFit& best, double drop = kProfileDrop95,
                                          double step = NAN);

// ---------------------------------------------------------------------------------------------
inline double cutoff_log_pdf(const CutoffModel& m, double log_x, double log_z) {
    return -m.exponent * log_x - std::exp(m.shape * (log_x - m.log_cutoff)) - log_z;
}

}  // namespace rockdem::analysis
