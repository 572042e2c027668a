#include "analysis/two_sample_ks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace rockdem::analysis {

double kolmogorov_survival(double lambda) {
    if (lambda < 1e-3) return 1;
    const double a = -2 * lambda * lambda;
    double sum = 0, sign = 1, previous = 0;
    for (int k = 1; k <= 200; ++k) {
        const double term = sign * 2 * std::exp(a * k * k);
        sum += term;
        if (std::fabs(term) <= 1e-12 * std::fabs(sum) || std::fabs(term) <= 1e-16 * previous) return std::clamp(sum, 0.0, 1.0);
        previous = std::fabs(term);
        sign = -sign;
    }
    return 1;  // the series did not converge: only for λ → 0, where Q → 1
}

TwoSampleKs two_sample_ks(std::span<const double> a, std::span<const double> b) {
    if (a.empty() || b.empty()) throw std::invalid_argument("two_sample_ks: both samples must be non-empty");
    std::vector<double> x(a.begin(), a.end()), y(b.begin(), b.end());
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    const double na = static_cast<double>(x.size()), nb = static_cast<double>(y.size());
    std::size_t i = 0, j = 0;
    double d = 0;
    while (i < x.size() && j < y.size()) {
        const double v = std::min(x[i], y[j]);
        while (i < x.size() && x[i] == v) ++i;
        while (j < y.size() && y[j] == v) ++j;
        d = std::max(d, std::fabs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
    }
    TwoSampleKs r;
    r.D = d;
    r.n_a = static_cast<long>(x.size());
    r.n_b = static_cast<long>(y.size());
    const double ne = std::sqrt(na * nb / (na + nb));
    r.p = kolmogorov_survival((ne + 0.12 + 0.11 / ne) * d);
    return r;
}

}  // namespace rockdem::analysis
