#include "analysis/spatial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockdem::analysis {

namespace {
using nlohmann::json;
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double dist2(const Burst& a, const Burst& b) {
    double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
}

// The first radius² above a squared distance, by a table over the float's exponent and top 8
// mantissa bits (buckets 0.4 % wide, far finer than the radius grid) and one exact fix-up:
// the pair loop of C(r) is the only O(n·window) work of the statistics.
class RadiusTable {
public:
    explicit RadiusTable(const std::vector<double>& r2) : r2_(r2), start_(1 << 16) {
        for (uint32_t key = 0; key < start_.size(); ++key) {
            uint32_t bits = key << 15;
            float lo;
            std::memcpy(&lo, &bits, sizeof lo);
            // Smallest float of the bucket (non-negative keys only matter): first r² above it.
            start_[key] = static_cast<uint8_t>(std::upper_bound(r2_.begin(), r2_.end(), double(lo)) - r2_.begin());
        }
    }
    std::size_t first_above(double d2) const {
        float f = static_cast<float>(d2);
        uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        std::size_t k = start_[(bits >> 15) & 0xFFFF];
        // The bucket's start may sit below d2 by < 0.4 % and float rounding by 6e-8: step on.
        while (k > 0 && r2_[k - 1] > d2) --k;
        while (k < r2_.size() && r2_[k] <= d2) ++k;
        return k;
    }

private:
    const std::vector<double>& r2_;
    std::vector<uint8_t> start_;
};

// Slope of ln C on ln r over the radii where 0.005 ≤ C ≤ 0.5 (NaN with fewer than 3).
double d2_slope(const std::vector<double>& r, const std::vector<double>& C) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
        if (C[k] < 0.005 || C[k] > 0.5) continue;
        double x = std::log(r[k]), y = std::log(C[k]);
        sx += x, sy += y, sxx += x * x, sxy += x * y, n += 1;
    }
    double det = n * sxx - sx * sx;
    return n >= 3 && det > 0 ? (n * sxy - sx * sy) / det : NAN;
}
}  // namespace

json consecutive_distance(std::span<const Burst> bursts, const std::optional<SampleGeometry>& g, int window) {
    json out{{"window", window}, {"points", json::array()}, {"baseline_rms", nullptr}};
    if (bursts.size() < 2) return out;
    // Shuffled baseline: E|r_a − r_b|² = 2 Σ_axes Var for independent draws from the set.
    double mx = 0, my = 0, mz = 0;
    for (const auto& b : bursts) mx += b.x, my += b.y, mz += b.z;
    const double n = static_cast<double>(bursts.size());
    mx /= n, my /= n, mz /= n;
    double var = 0;
    for (const auto& b : bursts) var += (b.x - mx) * (b.x - mx) + (b.y - my) * (b.y - my) + (b.z - mz) * (b.z - mz);
    var /= n;
    const double baseline = std::sqrt(2 * var);
    out["baseline_rms"] = baseline;
    if (g) out["baseline_over_D0"] = baseline / g->diameter, out["baseline_over_H0"] = baseline / g->height;

    const std::size_t pairs = bursts.size() - 1;
    for (std::size_t start = 0; start + window <= pairs; start += window) {
        double s2 = 0, strain = 0;
        for (std::size_t k = start; k < start + window; ++k) {
            s2 += dist2(bursts[k], bursts[k + 1]);
            strain += bursts[k + 1].strain;
        }
        const double rms = std::sqrt(s2 / window);
        json p{{"index", bursts[start].index}, {"t", bursts[start].first_t}, {"strain", finite_or_null(strain / window)},
               {"rms", rms}, {"pairs", window}};
        p["over_D0"] = g ? json(rms / g->diameter) : json(nullptr);
        p["over_H0"] = g ? json(rms / g->height) : json(nullptr);
        out["points"].push_back(p);
    }
    return out;
}

CorrelationWindows correlation_windows(std::span<const Burst> bursts, const std::optional<SampleGeometry>& g,
                                       int window, int points) {
    if (points < 2 || points > 250)
        throw std::invalid_argument("correlation_windows: points = " + std::to_string(points) + " outside [2, 250]");
    CorrelationWindows out;
    out.window = window;
    if (static_cast<int>(bursts.size()) < window || window < 2) return out;
    double r_lo = 1, r_hi = 2 * (g ? g->height : 0);
    if (!g) {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (const auto& b : bursts) {
            double p[3] = {b.x, b.y, b.z};
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
        }
        double diag = std::sqrt(std::pow(hi[0] - lo[0], 2) + std::pow(hi[1] - lo[1], 2) + std::pow(hi[2] - lo[2], 2));
        if (!(diag > 0)) return out;
        r_lo = 1e-3 * diag, r_hi = 2 * diag;
    }
    std::vector<double> r2(points);
    out.r.resize(points);
    for (int k = 0; k < points; ++k) {
        out.r[k] = r_lo * std::pow(r_hi / r_lo, static_cast<double>(k) / (points - 1));
        r2[k] = out.r[k] * out.r[k];
    }
    const RadiusTable table(r2);
    std::vector<double> hist(points + 1);
    for (std::size_t start = 0; start + window <= bursts.size(); start += window) {
        std::fill(hist.begin(), hist.end(), 0.0);
        for (std::size_t a = start; a < start + window; ++a)
            for (std::size_t b = a + 1; b < start + window; ++b)
                // First radius strictly above the distance: the pair counts for it and beyond.
                hist[table.first_above(dist2(bursts[a], bursts[b]))] += 1;
        CorrelationWindows::Window w{bursts[start].index, bursts[start].first_t, bursts[start].strain,
                                     bursts[start].phase, std::vector<double>(points)};
        double acc = 0;
        for (int k = 0; k < points; ++k) acc += hist[k], w.pairs_within[k] = acc;
        out.windows.push_back(std::move(w));
    }
    return out;
}

json correlation_integral_json(const CorrelationWindows& cw, std::optional<BurstPhase> phase) {
    json out{{"window", cw.window}, {"r", cw.r}, {"windows", json::array()}, {"last_windows", nullptr}};
    const double pairs = 0.5 * cw.window * (cw.window - 1.0);
    std::vector<const CorrelationWindows::Window*> chosen;
    for (const auto& w : cw.windows)
        if (!phase || w.phase == phase) chosen.push_back(&w);
    for (const auto* w : chosen) {
        std::vector<double> C(w->pairs_within.size());
        for (std::size_t k = 0; k < C.size(); ++k) C[k] = w->pairs_within[k] / pairs;
        out["windows"].push_back({{"index", w->index}, {"t", w->t}, {"strain", finite_or_null(w->strain)},
                                  {"C", C}, {"slope", finite_or_null(d2_slope(cw.r, C))}});
    }
    if (chosen.empty()) return out;
    const std::size_t last = std::min<std::size_t>(4, chosen.size());
    std::vector<double> C(cw.r.size(), 0.0);
    for (std::size_t w = chosen.size() - last; w < chosen.size(); ++w)
        for (std::size_t k = 0; k < C.size(); ++k) C[k] += chosen[w]->pairs_within[k];
    for (auto& c : C) c /= pairs * static_cast<double>(last);
    out["last_windows"] = {{"count", last}, {"C", C}, {"slope", finite_or_null(d2_slope(cw.r, C))}};
    return out;
}

}  // namespace rockdem::analysis
