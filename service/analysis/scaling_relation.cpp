#include "analysis/scaling_relation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "analysis/log_bins.hpp"

namespace rockdem::analysis {

nlohmann::json scaling_relation(std::span<const double> size, std::span<const double> y, const ScalingOptions& opt) {
    if (size.size() != y.size()) throw std::invalid_argument("scaling_relation: size and y differ in length");
    using nlohmann::json;
    json out{{"bins", json::array()}, {"exponent", nullptr}, {"exponent_err", nullptr}, {"range", nullptr},
             {"bins_fitted", 0}, {"burst_exponent", nullptr}, {"n", 0}};
    std::vector<double> xs, ys;
    for (std::size_t k = 0; k < size.size(); ++k)
        if (size[k] > 0 && y[k] > 0 && std::isfinite(y[k])) xs.push_back(size[k]), ys.push_back(y[k]);
    out["n"] = xs.size();
    if (xs.empty()) return out;
    auto [mn, mx] = std::minmax_element(xs.begin(), xs.end());
    auto bins = log_bins(*mn, *mx, true, opt.bins_per_decade);
    std::vector<std::vector<double>> members(bins.size());
    for (std::size_t k = 0; k < xs.size(); ++k) members[bin_index(bins, xs[k])].push_back(ys[k]);

    std::vector<double> fx, fy, fw;
    for (std::size_t b = 0; b < bins.size(); ++b) {
        auto& m = members[b];
        if (m.empty()) continue;
        double mean = 0;
        for (double v : m) mean += v;
        mean /= static_cast<double>(m.size());
        auto mid = m.begin() + static_cast<std::ptrdiff_t>(m.size() / 2);
        std::nth_element(m.begin(), mid, m.end());
        double median = *mid;
        if (m.size() % 2 == 0) median = 0.5 * (median + *std::max_element(m.begin(), mid));
        out["bins"].push_back({{"x", bins[b].x}, {"mean", mean}, {"median", median}, {"count", m.size()}});
        if (static_cast<int>(m.size()) >= opt.min_count) {
            fx.push_back(std::log10(bins[b].x));
            fy.push_back(std::log10(mean));
            fw.push_back(static_cast<double>(m.size()));
        }
    }
    out["bins_fitted"] = fx.size();
    if (fx.size() < 2) return out;

    // Weighted least squares: minimise Σ w (y − c0 − ν x)².
    const int m = static_cast<int>(fx.size());
    Eigen::MatrixXd X(m, 2);
    Eigen::VectorXd Y(m), W(m);
    for (int k = 0; k < m; ++k) X(k, 0) = 1, X(k, 1) = fx[k], Y[k] = fy[k], W[k] = fw[k];
    Eigen::MatrixXd XtW = X.transpose() * W.asDiagonal();
    Eigen::Matrix2d A = XtW * X;
    Eigen::Vector2d beta = A.ldlt().solve(XtW * Y);
    out["exponent"] = beta[1];
    if (m > 2) {
        Eigen::VectorXd r = Y - X * beta;
        // Weights are relative (counts), so the residual scatter sets the scale: cov = s² A⁻¹.
        double s2 = (W.array() * r.array().square()).sum() / (m - 2);
        Eigen::Matrix2d cov = A.inverse() * s2;
        out["exponent_err"] = std::sqrt(std::max(0.0, cov(1, 1)));
    }
    const double lo = std::pow(10.0, fx.front()), hi = std::pow(10.0, fx.back());
    out["range"] = {lo, hi};

    // Individual bursts in the fitted range (bin centres bound it; take whole bins).
    double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
    const std::size_t b_lo = bin_index(bins, lo), b_hi = bin_index(bins, hi);
    for (std::size_t k = 0; k < xs.size(); ++k) {
        std::size_t b = bin_index(bins, xs[k]);
        if (b < b_lo || b > b_hi) continue;
        double lx = std::log(xs[k]), ly = std::log(ys[k]);
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, n += 1;
    }
    const double det = n * sxx - sx * sx;
    if (n >= 2 && det > 0) out["burst_exponent"] = (n * sxy - sx * sy) / det;
    return out;
}

}  // namespace rockdem::analysis
