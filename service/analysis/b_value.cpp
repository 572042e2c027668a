#include "analysis/b_value.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace rockdem::analysis {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kLog10E = 0.43429448190325182;
// Bins are multiples of `bin`; comparisons allow for the rounding of m/bin.
int64_t bin_index(double binned, double bin) { return static_cast<int64_t>(std::llround(binned / bin)); }
}  // namespace

double magnitude_from_energy(double energy, double offset) {
    if (!(energy > 0) || !std::isfinite(energy)) return kNaN;
    return 2.0 / 3.0 * std::log10(energy) + offset;
}

double bin_magnitude(double m, double bin) { return std::round(m / bin) * bin; }

BValue aki_utsu_b(std::span<const double> m, double mc, double bin) {
    BValue out;
    out.mc = mc;
    out.bin = bin;
    const double floor = mc - (bin > 0 ? bin / 1000 : 0);
    double sum = 0;
    for (double v : m)
        if (v >= floor) {
            sum += v;
            ++out.n;
        }
    if (out.n < 2) {
        out.b = out.b_err = out.mean = kNaN;
        return out;
    }
    out.mean = sum / static_cast<double>(out.n);
    double ss = 0;
    for (double v : m)
        if (v >= floor) ss += (v - out.mean) * (v - out.mean);
    out.b = kLog10E / (out.mean - (mc - bin / 2));
    const double n = static_cast<double>(out.n);
    out.b_err = 2.30 * out.b * out.b * std::sqrt(ss / (n * (n - 1)));
    return out;
}

std::vector<MagnitudeBin> magnitude_bins(std::span<const double> binned, double bin) {
    std::map<int64_t, int64_t> counts;
    for (double v : binned)
        if (std::isfinite(v)) ++counts[bin_index(v, bin)];
    std::vector<MagnitudeBin> out;
    if (counts.empty()) return out;
    const int64_t lo = counts.begin()->first, hi = counts.rbegin()->first;
    for (int64_t k = lo; k <= hi; ++k) {
        auto it = counts.find(k);
        out.push_back({static_cast<double>(k) * bin, it == counts.end() ? 0 : it->second, 0});
    }
    int64_t above = 0;
    for (auto it = out.rbegin(); it != out.rend(); ++it) it->cumulative = (above += it->count);
    return out;
}

std::optional<double> gft_residual(std::span<const double> binned, double mc, double bin) {
    const auto b = aki_utsu_b(binned, mc, bin);
    if (!std::isfinite(b.b)) return std::nullopt;
    double diff = 0, total = 0;
    for (const auto& row : magnitude_bins(binned, bin)) {
        if (row.m < mc - bin / 1000) continue;
        const double synthetic = static_cast<double>(b.n) * std::pow(10.0, -b.b * (row.m - mc));
        diff += std::abs(static_cast<double>(row.cumulative) - synthetic);
        total += static_cast<double>(row.cumulative);
    }
    return 100 - 100 * diff / total;
}

Completeness completeness_magnitude(std::span<const double> binned, double bin, double correction, int64_t min_events) {
    if (!(bin > 0)) throw std::invalid_argument("magnitude bin must be > 0");
    const auto rows = magnitude_bins(binned, bin);
    if (rows.empty()) throw std::invalid_argument("no finite magnitudes");
    Completeness out;
    out.bin = bin;
    out.correction = correction;
    // The first bin of the largest count: on ties the lower magnitude (the roll-off's start).
    const auto peak = std::max_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.count < b.count; });
    out.mc_maxc = peak->m;
    out.mc = bin_magnitude(out.mc_maxc + correction, bin);
    out.gft_r = gft_residual(binned, out.mc, bin);
    for (const auto& row : rows) {
        if (row.cumulative < min_events) break;
        const auto r = gft_residual(binned, row.m, bin);
        if (!r) continue;
        if (!out.mc_gft90 && *r >= 90) out.mc_gft90 = row.m;
        if (!out.mc_gft95 && *r >= 95) out.mc_gft95 = row.m;
    }
    return out;
}

std::vector<BWindow> b_windows(std::span<const MagnitudeEvent> events, double mc, double bin, int64_t n, int64_t step) {
    if (n < 2) throw std::invalid_argument("b window must hold at least 2 events");
    if (step < 1) throw std::invalid_argument("b window step must be at least 1");
    std::vector<const MagnitudeEvent*> complete;
    for (const auto& e : events)
        if (e.m >= mc - bin / 1000) complete.push_back(&e);
    // Windows are cut back from the last event, so the latest events (those nearest the peak or
    // the failure) are always in a window and a short remainder is the earliest one, dropped.
    std::vector<BWindow> out;
    std::vector<double> m;
    const auto total = static_cast<int64_t>(complete.size());
    for (int64_t last = total - 1; last - n + 1 >= 0; last -= step) {
        BWindow w;
        w.first = last - n + 1;
        w.last = last;
        m.clear();
        double strain = 0, t = 0;
        for (int64_t k = w.first; k <= w.last; ++k) {
            m.push_back(complete[k]->m);
            strain += complete[k]->strain;
            t += complete[k]->t;
        }
        w.t_first = complete[w.first]->t;
        w.t_last = complete[w.last]->t;
        w.strain_first = complete[w.first]->strain;
        w.strain_last = complete[w.last]->strain;
        w.strain_mean = strain / static_cast<double>(n);
        w.t_mean = t / static_cast<double>(n);
        w.b = aki_utsu_b(m, mc, bin);
        out.push_back(w);
    }
    std::reverse(out.begin(), out.end());
    return out;
}

std::optional<BTrend> b_trend(std::span<const BWindow> windows, bool use_time) {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int64_t k = 0;
    for (const auto& w : windows) {
        const double x = use_time ? w.t_mean : w.strain_mean;
        if (!std::isfinite(x) || !std::isfinite(w.b.b) || !(w.b.b_err > 0)) continue;
        const double wt = 1 / (w.b.b_err * w.b.b_err);
        sw += wt;
        sx += wt * x;
        sy += wt * w.b.b;
        sxx += wt * x * x;
        sxy += wt * x * w.b.b;
        ++k;
    }
    if (k < 3) return std::nullopt;
    const double det = sw * sxx - sx * sx;
    if (!(det > 0)) return std::nullopt;
    BTrend t;
    t.slope = (sw * sxy - sx * sy) / det;
    t.intercept = (sxx * sy - sx * sxy) / det;
    t.slope_err = std::sqrt(sw / det);
    t.windows = k;
    return t;
}

std::vector<BBin> b_in_bins(std::span<const double> x, std::span<const double> m, std::span<const double> edges, double mc,
                            double bin, int64_t min_events) {
    if (edges.size() < 2) throw std::invalid_argument("b_in_bins: fewer than 2 edges");
    if (!std::is_sorted(edges.begin(), edges.end()) || std::adjacent_find(edges.begin(), edges.end()) != edges.end())
        throw std::invalid_argument("b_in_bins: edges not increasing");
    if (x.size() != m.size()) throw std::invalid_argument("b_in_bins: x and m differ in size");
    if (min_events < 2) throw std::invalid_argument("b_in_bins: min_events < 2");
    std::vector<std::vector<double>> in(edges.size() - 1);
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!std::isfinite(x[i]) || x[i] < edges.front() || !(x[i] < edges.back())) continue;
        const auto k = static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), x[i]) - edges.begin()) - 1;
        in[k].push_back(m[i]);
    }
    std::vector<BBin> out;
    for (std::size_t k = 0; k < in.size(); ++k) {
        BBin b{edges[k], edges[k + 1], aki_utsu_b(in[k], mc, bin)};
        if (b.b.n < min_events) b.b.b = b.b.b_err = kNaN;
        out.push_back(b);
    }
    return out;
}

}  // namespace rockdem::analysis
