#include "analysis/sample_spread.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rockdem::analysis {
namespace {
std::vector<double> finite(std::span<const double> values) {
    std::vector<double> v;
    for (double x : values)
        if (std::isfinite(x)) v.push_back(x);
    std::sort(v.begin(), v.end());
    return v;
}

double median_of_sorted(const std::vector<double>& v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    const auto n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}
}  // namespace

double finite_median(std::span<const double> values) { return median_of_sorted(finite(values)); }

SampleSpread sample_spread(std::span<const double> values) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto v = finite(values);
    SampleSpread s{nan, nan, nan, nan, nan, static_cast<int64_t>(v.size())};
    if (v.empty()) return s;
    double sum = 0;
    for (double x : v) sum += x;
    s.mean = sum / static_cast<double>(v.size());
    s.median = median_of_sorted(v);
    s.min = v.front();
    s.max = v.back();
    if (v.size() >= 2) {
        double ss = 0;
        for (double x : v) ss += (x - s.mean) * (x - s.mean);
        s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    }
    return s;
}

}  // namespace rockdem::analysis
