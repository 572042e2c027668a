#include "analysis/scaling_relation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "analysis/log_bins.hpp"

namespace rockdem::analysis {

namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// One bin's summary of its members' y (and sizes).
struct BinSummary {
    double centre = 0, x_fit = 0, mean = 0, median = 0, log_mean_err = NAN;
    std::size_t count = 0;
};

BinSummary summarise(double centre, std::vector<double>& y, const std::vector<double>& sizes) {
    BinSummary s;
    s.centre = centre;
    s.count = y.size();
    double sum = 0, log_size = 0;
    for (double v : y) sum += v;
    for (double x : sizes) log_size += std::log10(x);
    s.mean = sum / static_cast<double>(y.size());
    s.x_fit = std::pow(10.0, log_size / static_cast<double>(sizes.size()));
    if (y.size() >= 2 && s.mean > 0) {
        double ss = 0;
        for (double v : y) ss += (v - s.mean) * (v - s.mean);
        const double sd = std::sqrt(ss / static_cast<double>(y.size() - 1));
        s.log_mean_err = sd / (s.mean * std::sqrt(static_cast<double>(y.size())) * std::log(10.0));
    }
    auto mid = y.begin() + static_cast<std::ptrdiff_t>(y.size() / 2);
    std::nth_element(y.begin(), mid, y.end());
    s.median = *mid;
    if (y.size() % 2 == 0) s.median = 0.5 * (s.median + *std::max_element(y.begin(), mid));
    return s;
}

}  // namespace

nlohmann::json scaling_relation(std::span<const double> size, std::span<const double> y, const ScalingOptions& opt) {
    if (size.size() != y.size()) throw std::invalid_argument("scaling_relation: size and y differ in length");
    json out{{"bins", json::array()},   {"exponent", nullptr},        {"exponent_err", nullptr},
             {"exponent_err_residual", nullptr}, {"exponent_err_sampling", nullptr}, {"prefactor", nullptr},
             {"range", nullptr},        {"bins_fitted", 0},           {"min_count", opt.min_count},
             {"min_size", opt.min_size}, {"method", "unweighted least squares of log10 mean on log10 size over the bins"},
             {"n", 0},                  {"n_fitted", 0},              {"burst_exponent", nullptr}};
    std::vector<double> xs, ys;
    for (std::size_t k = 0; k < size.size(); ++k)
        if (size[k] > 0 && size[k] >= opt.min_size && y[k] >= 0 && std::isfinite(y[k]))
            xs.push_back(size[k]), ys.push_back(y[k]);
    out["n"] = xs.size();
    if (xs.empty()) return out;
    auto [mn, mx] = std::minmax_element(xs.begin(), xs.end());
    auto bins = log_bins(*mn, *mx, true, opt.bins_per_decade);
    std::vector<std::vector<double>> members(bins.size()), member_sizes(bins.size());
    for (std::size_t k = 0; k < xs.size(); ++k) {
        const std::size_t b = bin_index(bins, xs[k]);
        members[b].push_back(ys[k]);
        member_sizes[b].push_back(xs[k]);
    }

    // The qualifying bins: ≥ min_count bursts and a mean with a logarithm.
    std::vector<BinSummary> fitted;
    std::size_t n_fitted = 0;
    std::size_t b_lo = bins.size(), b_hi = 0;
    for (std::size_t b = 0; b < bins.size(); ++b) {
        if (members[b].empty()) continue;
        const BinSummary s = summarise(bins[b].x, members[b], member_sizes[b]);
        out["bins"].push_back({{"x", s.centre}, {"x_fit", s.x_fit}, {"mean", s.mean}, {"median", s.median},
                               {"count", s.count}, {"log_mean_err", finite_or_null(s.log_mean_err)}});
        if (static_cast<int>(s.count) >= opt.min_count && s.mean > 0) {
            fitted.push_back(s);
            n_fitted += s.count;
            b_lo = std::min(b_lo, b), b_hi = std::max(b_hi, b);
        }
    }
    out["bins_fitted"] = fitted.size();
    out["n_fitted"] = n_fitted;
    if (fitted.size() < 2) return out;

    // Ordinary least squares of Y = log10⟨y⟩ on X = log10 x_fit, one point per bin.
    const auto m = static_cast<double>(fitted.size());
    double mx_ = 0, my = 0;
    for (const auto& s : fitted) mx_ += std::log10(s.x_fit), my += std::log10(s.mean);
    mx_ /= m, my /= m;
    double sxx = 0, sxy = 0;
    for (const auto& s : fitted) {
        const double dx = std::log10(s.x_fit) - mx_;
        sxx += dx * dx, sxy += dx * (std::log10(s.mean) - my);
    }
    if (!(sxx > 0)) return out;
    const double slope = sxy / sxx, intercept = my - slope * mx_;
    double rss = 0, sampling = 0;
    bool sampling_known = true;
    for (const auto& s : fitted) {
        const double dx = std::log10(s.x_fit) - mx_;
        const double r = std::log10(s.mean) - intercept - slope * std::log10(s.x_fit);
        rss += r * r;
        if (std::isfinite(s.log_mean_err)) sampling += dx * dx * s.log_mean_err * s.log_mean_err;
        else sampling_known = false;
    }
    const double err_res = fitted.size() > 2 ? std::sqrt(rss / (m - 2) / sxx) : NAN;
    const double err_samp = sampling_known ? std::sqrt(sampling) / sxx : NAN;
    out["exponent"] = slope;
    out["prefactor"] = std::pow(10.0, intercept);
    out["exponent_err_residual"] = finite_or_null(err_res);
    out["exponent_err_sampling"] = finite_or_null(err_samp);
    out["exponent_err"] = finite_or_null(std::isfinite(err_res) && std::isfinite(err_samp) ? std::max(err_res, err_samp)
                                         : std::isfinite(err_res)                         ? err_res
                                                                                          : err_samp);
    out["range"] = {bins[b_lo].lo, bins[b_hi].hi};

    // Individual bursts (y > 0, for a logarithm) in the fitted range.
    double sx = 0, sy = 0, sxx_b = 0, sxy_b = 0, n = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
        const std::size_t b = bin_index(bins, xs[k]);
        if (b < b_lo || b > b_hi || !(ys[k] > 0)) continue;
        const double lx = std::log(xs[k]), ly = std::log(ys[k]);
        sx += lx, sy += ly, sxx_b += lx * lx, sxy_b += lx * ly, n += 1;
    }
    const double det = n * sxx_b - sx * sx;
    if (n >= 2 && det > 0) out["burst_exponent"] = (n * sxy_b - sx * sy) / det;
    return out;
}

}  // namespace rockdem::analysis
