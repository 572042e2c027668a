#pragma once
// Samplers with known truth for the analysis tests: the paper's form p(x) ∝ x^-a e^{−(x/x*)^c}
// on x ≥ xmin, continuous (exact rejection from a Pareto proposal) and discrete (exact inverse
// CDF over the tabulated probabilities).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace rockdem::analysis::test {

/// Continuous: x = xmin U^{−1/(a−1)} accepted with probability e^{−((x/x*)^c − (xmin/x*)^c)} ≤ 1.
/// cutoff ≤ 0 means none (pure power law). Needs a > 1.
inline std::vector<double> draw_continuous(std::size_t n, double a, double xmin, double cutoff, double shape,
                                           std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> out;
    out.reserve(n);
    while (out.size() < n) {
        double x = xmin * std::pow(1 - u(rng), -1 / (a - 1));
        if (cutoff <= 0 || u(rng) < std::exp(-(std::pow(x / cutoff, shape) - std::pow(xmin / cutoff, shape))))
            out.push_back(x);
    }
    return out;
}

/// Discrete on {xmin, xmin+1, …}: tabulates p up to where its tail is negligible (≤ 1e-13 of
/// the total; the pure case is tabulated to 2·10^6, beyond which lies < 1e-8 for a ≥ 2.2).
class DiscreteSampler {
public:
    DiscreteSampler(double a, int64_t xmin, double cutoff, double shape) : xmin_(xmin) {
        double total = 0;
        const int64_t limit = 2'000'000;
        for (int64_t x = xmin; x < xmin + limit; ++x) {
            double p = std::pow(static_cast<double>(x), -a);
            if (cutoff > 0) p *= std::exp(-std::pow(x / cutoff, shape));
            total += p;
            cdf_.push_back(total);
            if (cutoff > 0 && p < 1e-13 * total && x > cutoff) break;
        }
        for (double& c : cdf_) c /= total;
    }
    double operator()(std::mt19937_64& rng) const {
        double v = std::uniform_real_distribution<double>(0, 1)(rng);
        auto it = std::lower_bound(cdf_.begin(), cdf_.end(), v);
        if (it == cdf_.end()) --it;
        return static_cast<double>(xmin_ + (it - cdf_.begin()));
    }
    std::vector<double> draw(std::size_t n, std::mt19937_64& rng) const {
        std::vector<double> out(n);
        for (auto& v : out) v = (*this)(rng);
        return out;
    }

private:
    int64_t xmin_;
    std::vector<double> cdf_;
};

/// Log-normal ln x ~ N(μ, σ²) truncated to x ≥ xmin (exact: rejection of the draws below).
inline std::vector<double> draw_log_normal(std::size_t n, double mu, double sigma, double xmin, std::mt19937_64& rng) {
    std::lognormal_distribution<double> d(mu, sigma);
    std::vector<double> out;
    out.reserve(n);
    while (out.size() < n)
        if (double x = d(rng); x >= xmin) out.push_back(x);
    return out;
}

/// Integers k ≥ xmin with p(k) ∝ (1/k) e^{−(ln k − μ)²/(2σ²)}: a log-normal discretised the way
/// the fit treats integer data (exact inverse CDF; tabulated until the rest is < 1e-13).
inline std::vector<double> draw_discrete_log_normal(std::size_t n, double mu, double sigma, int64_t xmin,
                                                    std::mt19937_64& rng) {
    std::vector<double> cdf;
    double total = 0;
    for (int64_t k = xmin; k < xmin + 2'000'000; ++k) {
        const double u = std::log(static_cast<double>(k));
        const double p = std::exp(-u - (u - mu) * (u - mu) / (2 * sigma * sigma));
        cdf.push_back(total += p);
        if (u > mu && p < 1e-13 * total) break;
    }
    std::uniform_real_distribution<double> uni(0, 1);
    std::vector<double> out(n);
    for (auto& v : out) {
        auto it = std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total);
        if (it == cdf.end()) --it;
        v = static_cast<double>(xmin + (it - cdf.begin()));
    }
    return out;
}

}  // namespace rockdem::analysis::test
