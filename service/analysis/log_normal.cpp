#include "analysis/log_normal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "analysis/fit_bounds.hpp"
#include "analysis/nelder_mead.hpp"

namespace rockdem::analysis {

double log_half_erfc(double z) {
    if (z < 20) return std::log(0.5 * std::erfc(z));
    // erfc z = e^{−z²}/(z√π) · (1 − 1/(2z²) + 3/(4z⁴) − 15/(8z⁶) + …); at z ≥ 20 the next
    // term is < 1e-11.
    const double r = 1 / (2 * z * z);
    const double series = 1 - r + 3 * r * r - 15 * r * r * r;
    return -z * z - std::log(2 * z * std::sqrt(std::numbers::pi)) + std::log(series);
}

namespace {

// ln of ∫_A^∞ g(x) dx = σ√(2π) · ½ erfc((ln A − μ)/(σ√2)).
double log_tail_integral(const LogNormalModel& m, double log_a) {
    return std::log(m.sigma * std::sqrt(2 * std::numbers::pi)) +
           log_half_erfc((log_a - m.mu) / (m.sigma * std::numbers::sqrt2));
}

double log_g(const LogNormalModel& m, double u) {
    const double d = u - m.mu;
    return -u - d * d / (2 * m.sigma * m.sigma);
}

constexpr int kExplicitTerms = 64;

}  // namespace

double log_normal_log_normaliser(const LogNormalModel& m, double xmin, bool discrete) {
    if (!(xmin > 0)) throw std::invalid_argument("log_normal_log_normaliser: xmin = " + std::to_string(xmin));
    if (!(m.sigma > 0)) throw std::invalid_argument("log_normal_log_normaliser: sigma = " + std::to_string(m.sigma));
    if (!discrete) return log_tail_integral(m, std::log(xmin));
    double head[kExplicitTerms];
    double best = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < kExplicitTerms; ++k) best = std::max(best, head[k] = log_g(m, std::log(xmin + k)));
    double acc = 0;
    for (double h : head) acc += std::exp(h - best);
    const double log_head = best + std::log(acc);
    // Σ_{x ≥ M} g(x) ≈ ∫_{M−½}^∞ g + g'(M−½)/24, with g'/g = −(1 + (ln x − μ)/σ²)/x.
    const double mh = xmin + kExplicitTerms - 0.5, lm = std::log(mh);
    const double log_tail = log_tail_integral(m, lm);
    const double dlogg = -(1 + (lm - m.mu) / (m.sigma * m.sigma)) / mh;
    const double corr = std::exp(log_g(m, lm) - log_tail) * dlogg / 24.0;
    const double log_rest = log_tail + std::log1p(std::max(corr, -0.5));
    const double hi = std::max(log_head, log_rest);
    return hi + std::log(std::exp(log_head - hi) + std::exp(log_rest - hi));
}

std::vector<double> log_normal_log_pdfs(const TailCells& cells, const LogNormalModel& m) {
    const double lz = log_normal_log_normaliser(m, cells.xmin, cells.discrete);
    std::vector<double> out(cells.log_x.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = log_normal_log_pdf(m, cells.log_x[k], lz);
    return out;
}

namespace {


// The optimiser's coordinates (a0, s) ↔ (μ, σ): ln σ = lo + (hi − lo)·logistic(s),
// μ = ln xmin − (a0 − 1)σ².
struct Coordinates {
    double u_min, ls_lo, ls_hi;
    LogNormalModel model(const Eigen::VectorXd& p) const {
        LogNormalModel m;
        m.sigma = std::exp(ls_lo + (ls_hi - ls_lo) * logistic(p[1]));
        m.mu = u_min - (p[0] - 1) * m.sigma * m.sigma;
        return m;
    }
    Eigen::VectorXd coords(double a0, double sigma) const {
        Eigen::VectorXd p(2);
        p[0] = a0;
        p[1] = logit((std::log(std::clamp(sigma, std::exp(ls_lo), std::exp(ls_hi))) - ls_lo) / (ls_hi - ls_lo));
        return p;
    }
};

}  // namespace

LogNormalFit fit_log_normal(const TailCells& cells) {
    const double n = cells.n();
    if (!(n > 0)) throw std::invalid_argument("fit_log_normal: empty tail");
    const double u_min = std::log(cells.xmin);
    const double range = std::max(1.0, std::log(std::max(cells.max_x, cells.xmin)) - u_min);
    const Coordinates cs{u_min, std::log(0.02), std::log(10 * range)};

    // Σ w d and Σ w d², d = ln x − ln xmin: the data enter the likelihood only through these,
    // Σ w (ln x − μ)² = D2 − 2 m D1 + m² n with m = μ − ln xmin (centred, so the large μ of the
    // power-law limit cancels without loss).
    double S1 = 0, D1 = 0, D2 = 0;
    for (std::size_t k = 0; k < cells.log_x.size(); ++k) {
        const double d = cells.log_x[k] - u_min;
        S1 += cells.weight[k] * cells.log_x[k];
        D1 += cells.weight[k] * d;
        D2 += cells.weight[k] * d * d;
    }
    auto nll = [&](const Eigen::VectorXd& p) {
        if (std::abs(p[0]) > 50) return std::numeric_limits<double>::infinity();
        const LogNormalModel m = cs.model(p);
        const double mm = m.mu - u_min, s2 = m.sigma * m.sigma;
        const double ll = -S1 - (D2 - 2 * mm * D1 + mm * mm * n) / (2 * s2) -
                          n * log_normal_log_normaliser(m, cells.xmin, cells.discrete);
        return -ll / n;
    };

    // Two starts: the moments of ln x in the tail (a log-normal whose body is in the data) and
    // the power-law limit with the pure power law's slope; the better optimum wins.
    const double mean_d = D1 / n, var_d = std::max(D2 / n - mean_d * mean_d, 1e-4);
    const double sd = std::sqrt(var_d);
    const double a0_moments = 1 + (0 - mean_d) / var_d;
    const double a0_power = 1 + n / std::max(D1, 1e-300);
    NelderMeadOptions nm;
    nm.initial_step = 0.3;
    nm.f_tolerance = 1e-12;
    nm.x_tolerance = 1e-6;
    nm.max_evaluations = 3000;
    NelderMeadResult best;
    best.value = std::numeric_limits<double>::infinity();
    for (auto start : {cs.coords(a0_moments, sd), cs.coords(std::clamp(a0_power, -40.0, 40.0), std::exp(cs.ls_hi) / 2)}) {
        auto r = nelder_mead(nll, start, nm);
        r = nelder_mead(nll, r.x, nm);  // restart once: guard against a collapsed simplex
        if (r.value < best.value) best = r;
    }
    LogNormalFit fit;
    fit.model = cs.model(best.x);
    fit.log_likelihood = -best.value * n;
    fit.converged = best.converged;
    check_bound(fit.at_bound, "sigma", std::log(fit.model.sigma), cs.ls_lo, cs.ls_hi, 0.01, std::exp(cs.ls_lo),
                std::exp(cs.ls_hi));
    return fit;
}

}  // namespace rockdem::analysis
