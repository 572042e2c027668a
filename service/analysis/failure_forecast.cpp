#include "analysis/failure_forecast.hpp"

#include <algorithm>
#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rockdem::analysis {

std::vector<InverseRatePoint> inverse_rates(std::span<const double> x, std::span<const double> energy, int64_t k) {
    if (k < 1) throw std::invalid_argument("inverse-rate window must hold at least 1 interval");
    for (std::size_t i = 1; i < x.size(); ++i)
        if (x[i] < x[i - 1]) throw std::invalid_argument("inverse rates need ascending times or strains");
    const bool with_energy = energy.size() == x.size();
    std::vector<InverseRatePoint> out;
    const auto n = static_cast<int64_t>(x.size());
    for (int64_t i = 0; i + k < n; i += k) {
        InverseRatePoint p;
        p.x_first = x[i];
        p.x_last = x[i + k];
        p.x = (p.x_first + p.x_last) / 2;
        const double span = p.x_last - p.x_first;
        p.inverse_rate = span / static_cast<double>(k);
        p.inverse_energy_rate = std::numeric_limits<double>::quiet_NaN();
        if (with_energy) {
            double e = 0;
            for (int64_t j = i + 1; j <= i + k; ++j) e += energy[j];
            if (e > 0) p.inverse_energy_rate = span / e;
        }
        out.push_back(p);
    }
    return out;
}

std::optional<FailureForecast> forecast_failure(std::span<const InverseRatePoint> points, bool energy) {
    double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int64_t n = 0;
    for (const auto& p : points) {
        const double y = energy ? p.inverse_energy_rate : p.inverse_rate;
        if (!std::isfinite(y)) continue;
        s1 += 1, sx += p.x, sy += y, sxx += p.x * p.x, sxy += p.x * y;
        ++n;
    }
    if (n < 3) return std::nullopt;
    const double det = s1 * sxx - sx * sx;
    if (!(det > 0)) return std::nullopt;
    FailureForecast f;
    f.slope = (s1 * sxy - sx * sy) / det;
    f.intercept = (sxx * sy - sx * sxy) / det;
    if (!(f.slope < 0)) return std::nullopt;
    double rss = 0;
    for (const auto& p : points) {
        const double y = energy ? p.inverse_energy_rate : p.inverse_rate;
        if (std::isfinite(y)) rss += std::pow(y - f.intercept - f.slope * p.x, 2);
    }
    const double s2 = n > 2 ? rss / static_cast<double>(n - 2) : 0;
    // Cov(a, b) = s² (XᵀX)⁻¹; x_f = −a/b: ∂/∂a = −1/b, ∂/∂b = a/b².
    const double va = s2 * sxx / det, vb = s2 * s1 / det, cab = -s2 * sx / det;
    const double ga = -1 / f.slope, gb = f.intercept / (f.slope * f.slope);
    f.failure = -f.intercept / f.slope;
    f.failure_err = std::sqrt(std::max(0.0, ga * ga * va + gb * gb * vb + 2 * ga * gb * cab));
    f.points = n;
    f.x_now = points.back().x_last;
    return f;
}

std::vector<ReplayedForecast> replay_forecasts(std::span<const InverseRatePoint> points, double actual, int64_t fit_points,
                                               bool energy) {
    std::vector<ReplayedForecast> out;
    const auto m = static_cast<int64_t>(points.size());
    for (int64_t j = fit_points - 1; j < m; ++j) {
        if (!(points[j].x_last < actual)) break;
        ReplayedForecast r;
        r.x_now = points[j].x_last;
        r.lead = actual - r.x_now;
        r.forecast = forecast_failure(points.subspan(j + 1 - fit_points, fit_points), energy);
        if (r.forecast) r.error = r.forecast->failure - actual;
        out.push_back(r);
    }
    return out;
}

std::optional<double> reliable_lead(std::span<const LeadError> forecasts, double tolerance) {
    std::vector<LeadError> made;
    for (const auto& f : forecasts)
        if (std::isfinite(f.error)) made.push_back(f);
    if (made.empty()) return std::nullopt;
    std::sort(made.begin(), made.end(), [](const LeadError& a, const LeadError& b) { return a.lead < b.lead; });
    double reached = 0;
    for (const auto& f : made) {   // from the failure backwards: the first miss ends the reliable span
        if (!(std::abs(f.error) <= tolerance)) break;
        reached = f.lead;
    }
    return reached;
}

std::optional<double> naive_peak_forecast(std::span<const CurveRow> curve, double from, double to) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int64_t n = 0;
    // Centred and scaled strain keeps the normal equations well conditioned.
    const double mid = (from + to) / 2, half = std::max((to - from) / 2, 1e-300);
    for (const auto& r : curve) {
        if (r.strain < from || r.strain > to) continue;
        const double u = (r.strain - mid) / half;
        const Eigen::Vector3d v(1, u, u * u);
        A += v * v.transpose();
        rhs += v * r.stress;
        ++n;
    }
    if (n < 3) return std::nullopt;
    const Eigen::Vector3d c = A.ldlt().solve(rhs);
    // A curvature at rounding level (a straight curve) has no vertex to speak of.
    if (!(c[2] < -1e-9 * (std::abs(c[0]) + std::abs(c[1])))) return std::nullopt;
    const double u = -c[1] / (2 * c[2]);
    if (u < -3 || !std::isfinite(u)) return std::nullopt;
    return mid + half * u;
}

}  // namespace rockdem::analysis
