// measure_sample: the figures of §2.1/§2.2 computed from the sample itself.
#include <algorithm>
#include <cmath>

#include "neighbor/hierarchical_grid.hpp"
#include "rockdem/prepare.hpp"
#include "sample/radius_distribution.hpp"

namespace rockdem {

namespace {

constexpr int kRadiusBins = 20;

/// Least-squares slope of ln p(n) over n > 3 (bins with at least one particle): the decay rate
/// λ of the paper's exponential tail p(n_c) ∝ e^{−λ n_c}.
double tail_rate(const std::vector<int64_t>& histogram) {
    double sn = 0, sy = 0, snn = 0, sny = 0;
    int m = 0;
    for (std::size_t n = 4; n < histogram.size(); ++n) {
        if (histogram[n] <= 0) continue;
        const double y = std::log(double(histogram[n]));
        sn += n;
        sy += y;
        snn += double(n) * n;
        sny += n * y;
        ++m;
    }
    if (m < 2) return 0;
    const double slope = (m * sny - sn * sy) / (m * snn - sn * sn);
    return -slope;
}

}  // namespace

void measure_sample(Sample& sample, const SampleParams& params) {
    SampleFigures& f = sample.figures;
    const std::size_t n = sample.size();
    f.particles = static_cast<int64_t>(n);
    f.beams = static_cast<int64_t>(sample.bonds.size());

    double solid = 0, top = 0;
    for (std::size_t i = 0; i < n; ++i) {
        solid += 4.0 / 3.0 * M_PI * std::pow(sample.radius[i], 3);
        top = std::max(top, sample.position[i].z + sample.radius[i]);
    }
    const double v_cyl = M_PI * 0.25 * sample.diameter * sample.diameter * sample.height;
    f.porosity = v_cyl > 0 ? 1.0 - solid / v_cyl : 0.0;
    f.final_height = top;

    std::vector<int64_t> degree(n, 0);
    for (const auto& b : sample.bonds) {
        ++degree[b.i];
        ++degree[b.j];
    }
    const int64_t max_degree = n ? *std::max_element(degree.begin(), degree.end()) : 0;
    f.contact_histogram.assign(max_degree + 1, 0);
    for (int64_t d : degree) ++f.contact_histogram[d];
    f.mean_contacts = n ? 2.0 * double(sample.bonds.size()) / double(n) : 0.0;
    f.contact_tail_rate = tail_rate(f.contact_histogram);

    // p(R) on log bins against the paper's density integrated over each bin.
    const RadiusDistribution target(params);
    double r_hi = target.r_max();
    for (double r : sample.radius) r_hi = std::max(r_hi, r);
    f.radius_bin_edges.resize(kRadiusBins + 1);
    for (int k = 0; k <= kRadiusBins; ++k) f.radius_bin_edges[k] = std::pow(r_hi, double(k) / kRadiusBins);
    f.radius_bin_edges.back() = r_hi;
    std::vector<int64_t> counts(kRadiusBins, 0);
    for (double r : sample.radius) {
        const auto it = std::upper_bound(f.radius_bin_edges.begin(), f.radius_bin_edges.end(), r);
        const int k = std::clamp(int(it - f.radius_bin_edges.begin()) - 1, 0, kRadiusBins - 1);
        ++counts[k];
    }
    f.radius_density.assign(kRadiusBins, 0);
    f.radius_target.assign(kRadiusBins, 0);
    for (int k = 0; k < kRadiusBins; ++k) {
        const double a = f.radius_bin_edges[k], b = f.radius_bin_edges[k + 1];
        f.radius_density[k] = n ? double(counts[k]) / (double(n) * (b - a)) : 0.0;
        f.radius_target[k] = (target.cdf(b) - target.cdf(a)) / (b - a);
    }

    // Largest overlap, relative to the smaller sphere of the pair.
    std::vector<CandidatePair> overlapping;
    HierarchicalGrid grid;
    grid.find(sample.position, sample.radius, 0.0, {}, overlapping);
    f.max_overlap = 0;
    for (const auto& p : overlapping) {
        const double xi = sample.radius[p.i] + sample.radius[p.j] - norm(sample.position[p.j] - sample.position[p.i]);
        f.max_overlap = std::max(f.max_overlap, xi / std::min(sample.radius[p.i], sample.radius[p.j]));
    }
}

}  // namespace rockdem
