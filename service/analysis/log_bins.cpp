#include "analysis/log_bins.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rockdem::analysis {

std::vector<LogBin> log_bins(double min, double max, bool discrete, int bins_per_decade) {
    if (!(min > 0) || !(max >= min) || bins_per_decade < 1)
        throw std::invalid_argument("log_bins: need 0 < min ≤ max and bins_per_decade ≥ 1, got min = " +
                                    std::to_string(min) + ", max = " + std::to_string(max));
    std::vector<LogBin> bins;
    if (discrete) {
        std::vector<double> starts;
        for (int k = 0;; ++k) {
            double s = std::round(std::pow(10.0, static_cast<double>(k) / bins_per_decade));
            if (starts.empty() || s > starts.back()) starts.push_back(s);
            if (s > max) break;
        }
        for (std::size_t k = 0; k + 1 < starts.size(); ++k) {
            double lo = starts[k], hi = starts[k + 1] - 1;
            if (hi < std::floor(min)) continue;
            bins.push_back({lo, hi, std::sqrt(lo * hi), hi - lo + 1, true});
        }
        return bins;
    }
    const int k0 = static_cast<int>(std::floor(std::log10(min) * bins_per_decade));
    const int k1 = static_cast<int>(std::floor(std::log10(max) * bins_per_decade));
    for (int k = k0; k <= k1; ++k) {
        double lo = std::pow(10.0, static_cast<double>(k) / bins_per_decade);
        double hi = std::pow(10.0, static_cast<double>(k + 1) / bins_per_decade);
        bins.push_back({lo, hi, std::sqrt(lo * hi), hi - lo, false});
    }
    return bins;
}

std::size_t bin_index(std::span<const LogBin> bins, double x) {
    // First bin whose upper end is above x (integer bins: hi inclusive).
    auto it = std::partition_point(bins.begin(), bins.end(), [&](const LogBin& b) {
        return b.integer ? b.hi < x : b.hi <= x;
    });
    if (it == bins.end()) --it;
    return static_cast<std::size_t>(it - bins.begin());
}

std::vector<DensityPoint> log_density(std::span<const double> values, bool discrete, int bins_per_decade) {
    std::vector<DensityPoint> out;
    if (values.empty()) return out;
    auto [mn, mx] = std::minmax_element(values.begin(), values.end());
    auto bins = log_bins(*mn, *mx, discrete, bins_per_decade);
    std::vector<int64_t> counts(bins.size(), 0);
    for (double v : values) ++counts[bin_index(bins, v)];
    const double n = static_cast<double>(values.size());
    for (std::size_t k = 0; k < bins.size(); ++k)
        if (counts[k] > 0) out.push_back({bins[k].x, static_cast<double>(counts[k]) / (n * bins[k].width), counts[k]});
    return out;
}

}  // namespace rockdem::analysis
