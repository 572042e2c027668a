#include "analysis/power_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/SpecialFunctions>

#include "analysis/nelder_mead.hpp"

namespace rockdem::analysis {

double hurwitz_zeta(double s, double q) { return Eigen::numext::zeta(s, q); }

SortedSample::SortedSample(std::vector<double> values, bool discrete) : x_(std::move(values)), discrete_(discrete) {
    std::sort(x_.begin(), x_.end());
    for (double v : x_) {
        if (!(v > 0) || !std::isfinite(v))
            throw std::invalid_argument("SortedSample: value " + std::to_string(v) + " is not finite and > 0");
        if (discrete && v != std::floor(v))
            throw std::invalid_argument("SortedSample: discrete value " + std::to_string(v) + " is not an integer");
    }
    log_x_.resize(x_.size());
    for (std::size_t k = 0; k < x_.size(); ++k) log_x_[k] = std::log(x_[k]);
    suffix_log_.assign(x_.size() + 1, 0.0);
    for (std::size_t k = x_.size(); k-- > 0;) suffix_log_[k] = suffix_log_[k + 1] + log_x_[k];
}

std::size_t SortedSample::lower(double xmin) const {
    return static_cast<std::size_t>(std::lower_bound(x_.begin(), x_.end(), xmin) - x_.begin());
}

namespace {

// Discrete MLE: maximise ℓ(α) = −n ln ζ(α, xmin) − α Σ ln x over α = 1 + e^s (keeps α > 1).
double discrete_alpha(double n, double log_sum, double xmin) {
    double start = 1 + n / std::max(1e-300, log_sum - n * std::log(xmin - 0.5));  // CSN eq. 3.7
    start = std::clamp(start, 1.05, 10.0);
    auto nll = [&](const Eigen::VectorXd& p) {
        double a = 1 + std::exp(p[0]);
        return n * std::log(hurwitz_zeta(a, xmin)) + a * log_sum;
    };
    Eigen::VectorXd x0(1);
    x0[0] = std::log(start - 1);
    NelderMeadOptions opt;
    opt.initial_step = 0.05;
    opt.x_tolerance = 1e-9;
    opt.f_tolerance = 1e-14;
    return 1 + std::exp(nelder_mead(nll, x0, opt).x[0]);
}

}  // namespace

double power_law_alpha(double n, double log_sum, double xmin, bool discrete) {
    return discrete ? discrete_alpha(n, log_sum, xmin) : 1 + n / std::max(1e-300, log_sum - n * std::log(xmin));
}

double power_law_log_normaliser(double alpha, double xmin, bool discrete) {
    if (discrete) return std::log(hurwitz_zeta(alpha, xmin));
    return (1 - alpha) * std::log(xmin) - std::log(alpha - 1);
}

namespace {
double log_likelihood(const SortedSample& s, std::size_t from, double xmin, double alpha) {
    const double n = static_cast<double>(s.size() - from);
    return -n * power_law_log_normaliser(alpha, xmin, s.discrete()) - alpha * s.log_sum_from(from);
}
}  // namespace

double ks_distance(const SortedSample& s, double xmin, double alpha) {
    const std::size_t from = s.lower(xmin);
    const std::size_t n_tail = s.size() - from;
    if (n_tail == 0) return 0;
    const double n = static_cast<double>(n_tail);
    auto x = s.values();
    double D = 0;
    if (s.discrete()) {
        // Both CDFs are step functions on the integers: compare at every distinct value and
        // just before the next one, where the model has grown but the data has not.
        const double z0 = hurwitz_zeta(alpha, xmin);
        auto model_cdf = [&](double v) { return 1 - hurwitz_zeta(alpha, v + 1) / z0; };
        std::size_t k = from;
        while (k < x.size()) {
            std::size_t j = k;
            while (j < x.size() && x[j] == x[k]) ++j;
            const double below = static_cast<double>(k - from) / n;  // S just below x[k]
            const double at = static_cast<double>(j - from) / n;     // S at x[k]
            D = std::max(D, std::abs(at - model_cdf(x[k])));
            if (x[k] - 1 >= xmin) D = std::max(D, std::abs(below - model_cdf(x[k] - 1)));
            k = j;
        }
    } else {
        auto lx = s.logs();
        const double lmin = std::log(xmin);
        for (std::size_t k = from; k < x.size(); ++k) {
            const double p = 1 - std::exp((1 - alpha) * (lx[k] - lmin));
            const double i = static_cast<double>(k - from);
            D = std::max(D, std::max(std::abs((i + 1) / n - p), std::abs(p - i / n)));
        }
    }
    return D;
}

PowerLawFit fit_power_law(const SortedSample& s, double xmin) {
    if (!(xmin > 0)) throw std::invalid_argument("fit_power_law: xmin = " + std::to_string(xmin) + " must be > 0");
    const std::size_t from = s.lower(xmin);
    const std::size_t n_tail = s.size() - from;
    if (n_tail < 2)
        throw std::invalid_argument("fit_power_law: only " + std::to_string(n_tail) + " points ≥ xmin = " +
                                    std::to_string(xmin));
    const double n = static_cast<double>(n_tail);
    const double log_sum = s.log_sum_from(from);
    PowerLawFit f;
    f.discrete = s.discrete();
    f.xmin = xmin;
    f.n = static_cast<int64_t>(n_tail);
    f.alpha = power_law_alpha(n, log_sum, xmin, s.discrete());
    f.sigma = (f.alpha - 1) / std::sqrt(n);
    f.D = ks_distance(s, xmin, f.alpha);
    f.log_likelihood = log_likelihood(s, from, xmin, f.alpha);
    return f;
}

XminScan scan_xmin(const SortedSample& s, const XminScanOptions& opt) {
    const int64_t need = std::max<int64_t>(2, opt.min_tail);
    if (static_cast<int64_t>(s.size()) < need)
        throw std::invalid_argument("scan_xmin: " + std::to_string(s.size()) + " values, at least " +
                                    std::to_string(need) + " needed");
    auto x = s.values();
    // Distinct values that still leave `need` points at or above them.
    const double top = x[x.size() - static_cast<std::size_t>(need)];
    std::vector<double> distinct;
    // A tail of one repeated value has no exponent: candidates stay below the largest value.
    for (std::size_t k = 0; k < x.size() && x[k] <= top && x[k] < x.back(); ++k)
        if (distinct.empty() || x[k] != distinct.back()) distinct.push_back(x[k]);
    if (distinct.empty())
        throw std::invalid_argument("scan_xmin: no candidate xmin leaves two distinct values in the tail");
    std::vector<double> candidates;
    const int m = std::max(2, opt.max_candidates);
    if (static_cast<int>(distinct.size()) <= m) {
        candidates = distinct;
    } else {
        const double l0 = std::log(distinct.front()), l1 = std::log(distinct.back());
        for (int k = 0; k < m; ++k) {
            double target = std::exp(l0 + (l1 - l0) * k / (m - 1));
            auto it = std::lower_bound(distinct.begin(), distinct.end(), target * (1 - 1e-12));
            if (it == distinct.end()) it = std::prev(distinct.end());
            if (candidates.empty() || *it != candidates.back()) candidates.push_back(*it);
        }
    }
    XminScan scan;
    for (double c : candidates) scan.candidates.push_back(fit_power_law(s, c));
    scan.best = *std::min_element(scan.candidates.begin(), scan.candidates.end(),
                                  [](auto& a, auto& b) { return a.D < b.D; });
    return scan;
}

}  // namespace rockdem::analysis
