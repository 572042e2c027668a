#include "analysis/omori.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "analysis/nelder_mead.hpp"

namespace rockdem::analysis {
namespace {
constexpr double kPMin = 0.05, kPMax = 5;

double logistic(double u) { return 1 / (1 + std::exp(-u)); }
double to_range(double u, double lo, double hi) { return lo + (hi - lo) * logistic(u); }
double from_range(double x, double lo, double hi) {
    const double f = std::clamp((x - lo) / (hi - lo), 1e-9, 1 - 1e-9);
    return std::log(f / (1 - f));
}

struct Stacked {
    std::vector<double> tau;
    std::vector<double> windows;
};

// ln L with K profiled out: n ln K − p Σ ln(τ_i + c) − K Σ I_j, K = n / Σ I_j.
double profile_log_likelihood(const Stacked& s, double p, double c) {
    double integral = 0;
    for (double T : s.windows) integral += omori_integral(T, c, p);
    double sum_log = 0;
    for (double t : s.tau) sum_log += std::log(t + c);
    const double n = static_cast<double>(s.tau.size());
    return n * std::log(n / integral) - p * sum_log - n;
}

double full_log_likelihood(const Stacked& s, double K, double p, double c) {
    if (!(K > 0) || !(c > 0)) return -INFINITY;
    double integral = 0;
    for (double T : s.windows) integral += omori_integral(T, c, p);
    double sum_log = 0;
    for (double t : s.tau) sum_log += std::log(t + c);
    return static_cast<double>(s.tau.size()) * std::log(K) - p * sum_log - K * integral;
}
}  // namespace

double omori_integral(double T, double c, double p) {
    const double u = std::log1p(T / c);
    const double q = 1 - p;
    const double scale = std::pow(c, q);
    if (std::abs(q * u) < 1e-10) return scale * u;
    return scale * std::expm1(q * u) / q;
}

std::optional<OmoriFit> fit_omori(std::span<const OmoriSequence> sequences, double c_min, double c_max) {
    Stacked s;
    for (const auto& q : sequences) {
        if (!(q.window > 0)) continue;
        s.windows.push_back(q.window);
        for (double t : q.tau)
            if (t > 0 && t <= q.window) s.tau.push_back(t);
    }
    if (s.tau.size() < 10) return std::nullopt;
    const double lc_lo = std::log(c_min), lc_hi = std::log(c_max);
    auto objective = [&](const Eigen::VectorXd& u) {
        return -profile_log_likelihood(s, to_range(u[0], kPMin, kPMax), std::exp(to_range(u[1], lc_lo, lc_hi)));
    };
    // Starts over a coarse grid in (p, ln c): the surface is flat along c when c is small
    // against the data, and a single start can stall there.
    Eigen::VectorXd best(2);
    double best_value = INFINITY;
    for (double p0 : {0.7, 1.0, 1.4})
        for (double f : {0.1, 0.4, 0.7}) {
            Eigen::VectorXd x0(2);
            x0 << from_range(p0, kPMin, kPMax), from_range(lc_lo + f * (lc_hi - lc_lo), lc_lo, lc_hi);
            if (double v = objective(x0); v < best_value) best_value = v, best = x0;
        }
    NelderMeadOptions opt;
    opt.initial_step = 0.5;
    opt.x_tolerance = 1e-9;
    auto r = nelder_mead(objective, best, opt);
    r = nelder_mead(objective, r.x, opt);  // restart: guard against a collapsed simplex
    OmoriFit out;
    out.p = to_range(r.x[0], kPMin, kPMax);
    out.p_at_bound = out.p - kPMin < 0.01 * (kPMax - kPMin) || kPMax - out.p < 0.01 * (kPMax - kPMin);
    const double lc = to_range(r.x[1], lc_lo, lc_hi);
    out.c = std::exp(lc);
    out.c_at_bound = lc - lc_lo < 0.01 * (lc_hi - lc_lo) || lc_hi - lc < 0.01 * (lc_hi - lc_lo);
    out.converged = r.converged;
    out.events = static_cast<int64_t>(s.tau.size());
    out.sequences = static_cast<int64_t>(s.windows.size());
    double integral = 0;
    for (double T : s.windows) integral += omori_integral(T, out.c, out.p);
    out.K = static_cast<double>(out.events) / integral;
    out.log_likelihood = full_log_likelihood(s, out.K, out.p, out.c);

    // Observed information in (K, p, c) by central differences with relative steps.
    const Eigen::Vector3d theta(out.K, out.p, out.c);
    const Eigen::Vector3d h(1e-4 * out.K, 1e-4 * std::max(out.p, 0.1), 1e-4 * out.c);
    auto f = [&](Eigen::Vector3d x) { return full_log_likelihood(s, x[0], x[1], x[2]); };
    Eigen::Matrix3d H;
    for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j) {
            Eigen::Vector3d a = theta, b = theta, c = theta, d = theta;
            a[i] += h[i], a[j] += h[j];
            b[i] += h[i], b[j] -= h[j];
            c[i] -= h[i], c[j] += h[j];
            d[i] -= h[i], d[j] -= h[j];
            H(i, j) = H(j, i) = (f(a) - f(b) - f(c) + f(d)) / (4 * h[i] * h[j]);
        }
    const Eigen::Matrix3d cov = (-H).inverse();
    auto err = [&](int i) { return cov(i, i) > 0 && std::isfinite(cov(i, i)) ? std::sqrt(cov(i, i)) : NAN; };
    out.K_err = err(0);
    out.p_err = err(1);
    out.c_err = err(2);
    return out;
}

std::vector<RateBin> stacked_rate(std::span<const OmoriSequence> sequences, double tau_min, int bins_per_decade) {
    double longest = 0;
    for (const auto& q : sequences) longest = std::max(longest, q.window);
    std::vector<RateBin> out;
    if (!(tau_min > 0) || longest <= tau_min) return out;
    const double step = std::pow(10.0, 1.0 / bins_per_decade);
    for (double lo = tau_min; lo < longest; lo *= step) {
        RateBin b;
        b.lo = lo;
        b.hi = lo * step;
        b.tau = std::sqrt(b.lo * b.hi);
        for (const auto& q : sequences) {
            b.exposure += std::max(0.0, std::min(q.window, b.hi) - b.lo);
            for (double t : q.tau)
                if (t >= b.lo && t < b.hi && t <= q.window) ++b.count;
        }
        if (b.exposure <= 0) continue;
        b.rate = static_cast<double>(b.count) / b.exposure;
        b.rate_err = std::sqrt(static_cast<double>(b.count)) / b.exposure;
        out.push_back(b);
    }
    return out;
}

std::vector<OmoriSequence> aftershock_sequences(std::span<const SequenceEvent> events, double window) {
    std::vector<OmoriSequence> out;
    for (std::size_t i = 0; i < events.size(); ++i) {
        if (!events[i].main) continue;
        const double t0 = events[i].t_last;
        double end = t0 + window;
        for (std::size_t j = i + 1; j < events.size(); ++j)
            if (events[j].main) {
                end = std::min(end, events[j].t_first);
                break;
            }
        OmoriSequence q;
        q.main = i;
        q.window = end - t0;
        if (!(q.window > 0)) continue;
        for (std::size_t j = i + 1; j < events.size() && events[j].t_first <= end; ++j)
            if (!events[j].main && events[j].counted && events[j].t_first > t0) q.tau.push_back(events[j].t_first - t0);
        out.push_back(std::move(q));
    }
    return out;
}

std::vector<OmoriSequence> foreshock_sequences(std::span<const SequenceEvent> events, double window) {
    std::vector<OmoriSequence> out;
    for (std::size_t i = 0; i < events.size(); ++i) {
        if (!events[i].main) continue;
        const double t0 = events[i].t_first;
        double start = t0 - window;
        for (std::size_t j = i; j-- > 0;)
            if (events[j].main) {
                start = std::max(start, events[j].t_last);
                break;
            }
        OmoriSequence q;
        q.main = i;
        q.window = t0 - start;
        if (!(q.window > 0)) continue;
        for (std::size_t j = i; j-- > 0 && events[j].t_last >= start;)
            if (!events[j].main && events[j].counted && events[j].t_last < t0) q.tau.push_back(t0 - events[j].t_last);
        out.push_back(std::move(q));
    }
    return out;
}

}  // namespace rockdem::analysis
