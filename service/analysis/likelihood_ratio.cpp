#include "analysis/likelihood_ratio.hpp"

#include <cmath>
#include <stdexcept>

namespace rockdem::analysis {

LikelihoodRatio likelihood_ratio(std::span<const double> l1, std::span<const double> l2, std::span<const double> w,
                                 bool nested, int extra) {
    if (l1.size() != l2.size() || l1.size() != w.size())
        throw std::invalid_argument("likelihood_ratio: arrays of different lengths");
    LikelihoodRatio r;
    r.nested = nested;
    double n = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        n += w[k];
        r.R += w[k] * (l1[k] - l2[k]);
    }
    if (!(n > 0)) return r;
    const double mean = r.R / n;
    double var = 0;
    for (std::size_t k = 0; k < w.size(); ++k) var += w[k] * std::pow(l1[k] - l2[k] - mean, 2);
    var /= n;
    r.R_normalized = var > 0 ? r.R / std::sqrt(n * var) : 0;
    if (nested) {
        // Survival of χ² with 1 or 2 degrees of freedom at 2|R|.
        const double x = 2 * std::abs(r.R);
        r.p = extra == 2 ? std::exp(-x / 2) : std::erfc(std::sqrt(x / 2));
    } else {
        r.p = var > 0 ? std::erfc(std::abs(r.R) / std::sqrt(2 * n * var)) : 1.0;
    }
    return r;
}

}  // namespace rockdem::analysis
