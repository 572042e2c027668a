#pragma once
// The one optimiser of the analysis: Nelder–Mead downhill simplex with the standard
// coefficients (reflection 1, expansion 2, contraction ½, shrink ½; Lagarias et al., SIAM J.
// Optim. 9, 112 (1998)). Chosen because every objective here is a likelihood of 1–3
// parameters whose normaliser (Hurwitz zeta, quadrature) has no cheap gradient, and because it
// is the optimiser the Python `powerlaw` package uses (scipy.optimize.fmin), so fits cross-check.
// Bounds are handled by the callers through smooth reparametrisations, not here.
#include <Eigen/Core>
#include <functional>

namespace rockdem::analysis {

struct NelderMeadOptions {
    double initial_step = 0.1;   ///< edge of the initial simplex along each axis
    double f_tolerance = 1e-9;   ///< stop when max |f_i − f_best| ≤ f_tol·(1 + |f_best|) …
    double x_tolerance = 1e-7;   ///< … and the simplex's largest edge from the best ≤ x_tol
    int max_evaluations = 4000;
};

struct NelderMeadResult {
    Eigen::VectorXd x;           ///< the best vertex
    double value = 0;            ///< f(x)
    int evaluations = 0;
    bool converged = false;      ///< false when max_evaluations was reached first
};

/// Minimises f from x0. Non-finite values of f count as +∞ (the simplex moves away from them).
NelderMeadResult nelder_mead(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                             const NelderMeadOptions& options = {});

}  // namespace rockdem::analysis
