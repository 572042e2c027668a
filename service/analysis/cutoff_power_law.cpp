#include "analysis/cutoff_power_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/fit_bounds.hpp"
#include "analysis/nelder_mead.hpp"

namespace rockdem::analysis {

namespace {

// 8-point Gauss–Legendre nodes and weights on [−1, 1].
constexpr std::array<double, 8> kGLx = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                        -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                        0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGLw = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};
constexpr int kMaxPanels = 600;
const std::array<double, 8> kLogGLw = [] {
    std::array<double, 8> l{};
    for (int k = 0; k < 8; ++k) l[k] = std::log(kGLw[k]);
    return l;
}();

// ln ∫_0^∞ e^{φ(s)} ds with φ(s) = b s − e^{q + c s}, by Gauss–Legendre panels marched in s
// and summed with a running maximum (log-sum-exp). A panel's width keeps both factors smooth
// on it: ≤ 1, ≤ 3/|b| for the power part, and small enough that t = e^{q+cs} grows by at most
// max(2, t − t0) across it (t0 = t at s = 0), so the steep cutoff region gets ~8 panels for
// any c: where t − t0 > 8 the integrand is below e^{-8} of its start and an 8-point rule on a
// doubling of t − t0 is still accurate to 1e-9 of that panel's share.
double log_integral(double b, double q, double c) {
    // The cutoff factor relative to its value at s = 0 is e^{−(t − t0)}, t = e^{q+cs}, t0 = e^q:
    // beyond t − t0 = 60 (plus the power part's possible growth) the integrand is negligible;
    // for b < 0 the power part alone makes it negligible after s = 46/|b|.
    const double t0 = std::exp(q);
    double s_end = (std::log(t0 + 60.0) - q) / c;
    if (b > 0) s_end = (std::log(t0 + 106.0 + b * s_end) - q) / c;
    if (b < 0) s_end = std::min(s_end, 46.0 / -b);
    const double h_power = b != 0 ? std::min(1.0, 3.0 / std::abs(b)) : 1.0;

    // Nodes first (positions and log-weights), then the integrand on all of them at once with
    // Eigen's vectorised exp, summed as a log-sum-exp (no overflow when the power part grows
    // before the cutoff).
    thread_local std::vector<double> nodes, log_w;
    nodes.clear();
    log_w.clear();
    double s = 0;
    for (int panel = 0; s < s_end && panel < kMaxPanels; ++panel) {
        const double t = std::exp(q + c * s);
        double w = std::min({h_power, std::log1p(std::max(2.0, t - t0) / t) / c, s_end - s});
        if (panel == kMaxPanels - 1) w = s_end - s;
        const double mid = s + 0.5 * w, log_half_w = std::log(0.5 * w);
        for (int k = 0; k < 8; ++k) {
            nodes.push_back(mid + 0.5 * w * kGLx[k]);
            log_w.push_back(log_half_w + kLogGLw[k]);
        }
        s += w;
    }
    const auto n = static_cast<Eigen::Index>(nodes.size());
    Eigen::Map<const Eigen::ArrayXd> x(nodes.data(), n), lw(log_w.data(), n);
    thread_local Eigen::ArrayXd phi;
    phi = lw + b * x - (q + c * x).exp();
    const double best = phi.maxCoeff();
    const double acc = (phi - best).exp().sum();
    return best + std::log(acc);
}

// ln ∫_A^∞ x^-a e^{−(x/x*)^c} dx = (1 − a) ln A + ln ∫_0^∞ e^{(1−a)s − e^{c(ln A − ln x*) + cs}} ds.
double log_tail_integral(const CutoffModel& m, double log_a) {
    const double b = 1 - m.exponent;
    return b * log_a + log_integral(b, m.shape * (log_a - m.log_cutoff), m.shape);
}

constexpr int kExplicitTerms = 64;

double log_sum_exp2(double a, double b) {
    double hi = std::max(a, b);
    return hi + std::log(std::exp(a - hi) + std::exp(b - hi));
}

}  // namespace

double cutoff_log_normaliser(const CutoffModel& m, double xmin, bool discrete) {
    if (!(xmin > 0)) throw std::invalid_argument("cutoff_log_normaliser: xmin = " + std::to_string(xmin));
    if (!discrete) return log_tail_integral(m, std::log(xmin));
    // Σ_{x=xmin}^{M−1} f(x) + Σ_{x≥M} f(x), the latter by the midpoint rule with its
    // Euler–Maclaurin correction: Σ_{x≥M} f(x) ≈ ∫_{M−½}^∞ f + f'(M−½)/24.
    double head_max = -std::numeric_limits<double>::infinity(), head = 0;
    const double x0 = xmin;
    // ln(xmin + k) is the same for every evaluation of one fit: keep it per thread.
    thread_local double cached_xmin = -1;
    thread_local Eigen::Array<double, kExplicitTerms, 1> log_x;
    if (cached_xmin != x0) {
        for (int k = 0; k < kExplicitTerms; ++k) log_x[k] = std::log(x0 + k);
        cached_xmin = x0;
    }
    const Eigen::Array<double, kExplicitTerms, 1> lt = -m.exponent * log_x - (m.shape * (log_x - m.log_cutoff)).exp();
    head_max = lt.maxCoeff();
    head = (lt - head_max).exp().sum();
    const double log_head = head_max + std::log(head);
    const double mhalf = x0 + kExplicitTerms - 0.5;
    const double lm = std::log(mhalf);
    const double log_f_m = -m.exponent * lm - std::exp(m.shape * (lm - m.log_cutoff));
    // f'(x)/f(x) = −(a + c (x/x*)^c)/x; f' < 0 whenever the integrand decays.
    const double dlogf = -(m.exponent + m.shape * std::exp(m.shape * (lm - m.log_cutoff))) / mhalf;
    const double log_tail = log_tail_integral(m, lm);
    const double corr = std::exp(log_f_m - log_tail) * dlogf / 24.0;  // relative to the tail
    const double log_rest = log_tail + std::log1p(std::max(corr, -0.5));
    return log_sum_exp2(log_head, log_rest);
}

double cutoff_log_likelihood(const TailCells& cells, const CutoffModel& m) {
    const double log_z = cutoff_log_normaliser(m, cells.xmin, cells.discrete);
    double ll = 0;
    for (std::size_t k = 0; k < cells.log_x.size(); ++k)
        if (cells.weight[k] > 0) ll += cells.weight[k] * cutoff_log_pdf(m, cells.log_x[k], log_z);
    return ll;
}

namespace {


// The smooth map from the optimiser's unbounded coordinates to a model inside the bounds.
struct Bounds {
    double v_lo, v_hi, lc_lo = std::log(0.1), lc_hi = std::log(5.0);
    CutoffModel model(const Eigen::VectorXd& p, bool free_shape) const {
        CutoffModel m;
        m.exponent = p[0];
        m.log_cutoff = v_lo + (v_hi - v_lo) * logistic(p[1]);
        m.shape = free_shape ? std::exp(lc_lo + (lc_hi - lc_lo) * logistic(p[2])) : 1.0;
        return m;
    }
    Eigen::VectorXd coords(const CutoffModel& m, bool free_shape) const {
        Eigen::VectorXd p(free_shape ? 3 : 2);
        p[0] = m.exponent;
        p[1] = logit((m.log_cutoff - v_lo) / (v_hi - v_lo));
        if (free_shape) p[2] = logit((std::log(m.shape) - lc_lo) / (lc_hi - lc_lo));
        return p;
    }
};

// Σ w ln x and the per-cell data needed for Σ w (x/x*)^c without revisiting the cells twice.
double weighted_log_sum(const TailCells& c) {
    double s = 0;
    for (std::size_t k = 0; k < c.log_x.size(); ++k) s += c.weight[k] * c.log_x[k];
    return s;
}

}  // namespace

CutoffFit fit_cutoff_power_law(const TailCells& cells, const CutoffFitOptions& opt) {
    const double n = cells.n();
    if (!(n > 0)) throw std::invalid_argument("fit_cutoff_power_law: empty tail");
    const double lmin = std::log(cells.xmin), lmax = std::log(std::max(cells.max_x, cells.xmin));
    Bounds bounds{lmin - 3, lmax + 7};
    const double sum_log = weighted_log_sum(cells);

    CutoffModel start;
    if (opt.start) {
        start = *opt.start;
    } else {
        // The continuous pure-power-law MLE (with CSN's −½ shift for integers) starts a.
        double denom = sum_log - n * (cells.discrete ? std::log(cells.xmin - 0.5) : lmin);
        start.exponent = std::clamp(1 + n / std::max(denom, 1e-300), 1.05, 6.0);
        start.log_cutoff = lmax;
        start.shape = 1;
    }
    if (!opt.free_shape) start.shape = 1;
    if (opt.fixed_exponent) start.exponent = *opt.fixed_exponent;
    start.log_cutoff = std::clamp(start.log_cutoff, bounds.v_lo + 1e-6, bounds.v_hi - 1e-6);
    start.shape = std::clamp(start.shape, 0.1 + 1e-6, 5.0 - 1e-6);

    const auto K = static_cast<Eigen::Index>(cells.log_x.size());
    Eigen::Map<const Eigen::ArrayXd> u(cells.log_x.data(), K), w(cells.weight.data(), K);
    // With the exponent fixed (a profile) the optimiser sees only the cutoff coordinates.
    auto full = [&](const Eigen::VectorXd& p) {
        if (!opt.fixed_exponent) return p;
        Eigen::VectorXd f(p.size() + 1);
        f[0] = *opt.fixed_exponent;
        f.tail(p.size()) = p;
        return f;
    };
    auto nll = [&](const Eigen::VectorXd& p) {
        CutoffModel m = bounds.model(full(p), opt.free_shape);
        if (std::abs(m.exponent) > 20) return std::numeric_limits<double>::infinity();
        // Σ w (x/x*)^c, vectorised: the only per-cell work of an evaluation.
        const double cut = (w * (m.shape * (u - m.log_cutoff)).exp()).sum();
        double ll = -m.exponent * sum_log - cut - n * cutoff_log_normaliser(m, cells.xmin, cells.discrete);
        return -ll / n;  // per point, so tolerances mean the same for every sample size
    };
    NelderMeadOptions nm;
    nm.initial_step = opt.initial_step;
    nm.f_tolerance = 1e-12;
    nm.x_tolerance = opt.x_tolerance;
    nm.max_evaluations = 3000;
    Eigen::VectorXd x0 = bounds.coords(start, opt.free_shape);
    if (opt.fixed_exponent) x0 = Eigen::VectorXd(x0.tail(x0.size() - 1));
    auto r = nelder_mead(nll, x0, nm);
    if (opt.restart) {
        // A restart from the optimum guards against a collapsed simplex (Nelder–Mead's known
        // failure mode) at little cost.
        auto r2 = nelder_mead(nll, r.x, nm);
        if (r2.value <= r.value) r = NelderMeadResult{r2.x, r2.value, r.evaluations + r2.evaluations, r2.converged};
    }

    CutoffFit fit;
    fit.model = bounds.model(full(r.x), opt.free_shape);
    fit.log_likelihood = -r.value * n;
    fit.converged = r.converged;
    fit.evaluations = r.evaluations;
    check_bound(fit.at_bound, "cutoff", fit.model.log_cutoff, bounds.v_lo, bounds.v_hi, 0.05, std::exp(bounds.v_lo),
                std::exp(bounds.v_hi));
    // One answer: the flag is the bound list's, at either end (a cutoff at its lower bound is
    // as unresolved as one at its upper bound).
    fit.cutoff_at_bound = hits_parameter(fit.at_bound, "cutoff");
    if (opt.free_shape)
        check_bound(fit.at_bound, "shape", std::log(fit.model.shape), bounds.lc_lo, bounds.lc_hi, 0.02, 0.1, 5.0);
    return fit;
}

namespace {

// ln L of the profile at exponent a: the best fit of the cutoff and shape with a held, from
// `start` (the neighbouring profile point, so the profile is followed continuously) and from
// four spread starts (x* near or far above the data, c = 0.5 or 2): with a held away from the
// optimum the likelihood over (x*, c) can have several maxima — a shallow stretched cutoff
// inside the range or a steep one beyond it — and one start can miss the higher one, which
// would make the interval too narrow.
CutoffFit profile_point(const TailCells& cells, double a, const CutoffModel& start) {
    const double lmin = std::log(cells.xmin), lmax = std::log(std::max(cells.max_x, cells.xmin));
    CutoffModel starts[] = {start, {a, 0.5 * (lmin + lmax), 0.5}, {a, 0.5 * (lmin + lmax), 2.0}, {a, lmax + 2, 0.5},
                            {a, lmax + 2, 2.0}};
    CutoffFit best;
    bool first = true;
    for (auto& s : starts) {
        s.exponent = a;
        CutoffFit f = fit_cutoff_power_law(cells, {.free_shape = true, .start = s, .fixed_exponent = a,
                                                   .x_tolerance = 1e-6, .initial_step = 0.1, .restart = true});
        if (first || f.log_likelihood > best.log_likelihood) best = std::move(f);
        first = false;
    }
    return best;
}

// One end of the interval: the a on `direction`'s side of the optimum where the profile has
// dropped by `drop`. Bracketed by doubling steps (from `step`), then found by the Illinois
// variant of regula falsi on √(deficit) − √drop, which is nearly linear in a where the
// profile is nearly quadratic. NaN when no bracket is found within kMaxReach of the optimum.
double profile_end(const TailCells& cells, const CutoffFit& best, double drop, double direction, double step) {
    constexpr double kMaxReach = 5, kTolerance = 1e-4;
    auto deficit = [&](double a, CutoffModel& warm) {
        CutoffFit f = profile_point(cells, a, warm);
        warm = f.model;
        // The profile cannot exceed the joint optimum; a tiny negative is the optimiser's noise.
        return std::sqrt(std::max(0.0, best.log_likelihood - f.log_likelihood)) - std::sqrt(drop);
    };
    CutoffModel warm = best.model;
    double a_in = best.model.exponent, g_in = -std::sqrt(drop);
    double a_out = NAN, g_out = NAN;
    // A bootstrap sd above the reach would skip the bracket; a collapsed one would cost ~30
    // doublings: the first step is kept to a sensible range of exponents.
    for (double d = std::clamp(step, 0.01, 1.0); d <= kMaxReach; d *= 2) {
        const double a = best.model.exponent + direction * d;
        const double g = deficit(a, warm);
        if (g >= 0) {
            a_out = a, g_out = g;
            break;
        }
        a_in = a, g_in = g;
    }
    if (!std::isfinite(a_out)) return NAN;
    CutoffModel warm_in = warm;
    int side = 0;
    for (int it = 0; it < 40 && std::abs(a_out - a_in) > kTolerance; ++it) {
        const double a = a_out - g_out * (a_out - a_in) / (g_out - g_in);
        const double g = deficit(a, warm_in);
        if (g >= 0) {
            a_out = a, g_out = g;
            if (side == +1) g_in *= 0.5;
            side = +1;
        } else {
            a_in = a, g_in = g;
            if (side == -1) g_out *= 0.5;
            side = -1;
        }
        if (std::abs(g) < 1e-6) return a;
    }
    return 0.5 * (a_in + a_out);
}

}  // namespace

double profile_log_likelihood(const TailCells& cells, double exponent, const CutoffModel& start) {
    return profile_point(cells, exponent, start).log_likelihood;
}

ProfileInterval profile_exponent_interval(const TailCells& cells, const CutoffFit& best, double drop, double step) {
    if (!(drop > 0)) throw std::invalid_argument("profile_exponent_interval: drop must be > 0");
    ProfileInterval p;
    p.drop = drop;
    const double h = std::isfinite(step) && step > 0 ? step : 0.05;
    p.lo = profile_end(cells, best, drop, -1, h);
    p.hi = profile_end(cells, best, drop, +1, h);
    return p;
}

}  // namespace rockdem::analysis
