// Are two runs' catalogues the same statistically (another loading rate, another time mode, a
// faster engine)? And how does one catalogue depend on the t_c it is cut with? docs/calibration.md.
//
//   bench_catalogues A.events.csv B.events.csv [--tc T] [--curves A.curve.csv B.curve.csv]
//       reads two break catalogues written by `bench_failure --events` (header line
//       "# peak_step P tc T ..." then t,beam,strain), cuts both into bursts at the same t_c
//       (A's unless --tc), and prints the break counts, the pre-peak burst counts, and the
//       two-sample Kolmogorov–Smirnov D and p of the pre-peak burst sizes and waiting times.
//       With --curves (bench_failure --curve files) also the largest difference of the
//       smoothed σ(ε) curves over their common strain range, relative to A's σ_c.
//   bench_catalogues A.events.csv --tc-scan
//       one catalogue cut at 0.5, 0.75, 1, 1.5 and 2 times its own t_c: bursts, pre-peak bursts,
//       their mean and largest size, and the pure power-law exponent of the pre-peak sizes
//       above the KS xmin (the robustness of τ in t_c).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/power_law.hpp"
#include "analysis/two_sample_ks.hpp"

namespace {

struct Catalogue {
    double peak_step = 0, tc = 0, sigma_c = 0;
    std::vector<double> t;
};

Catalogue read_catalogue(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    Catalogue c;
    std::string line, key;
    std::getline(in, line);
    std::istringstream head(line.substr(line.find('#') + 1));
    double value;
    while (head >> key >> value) {
        if (key == "peak_step") c.peak_step = value;
        else if (key == "tc") c.tc = value;
        else if (key == "sigma_c") c.sigma_c = value;
    }
    std::getline(in, line);  // column names
    while (std::getline(in, line))
        if (!line.empty()) c.t.push_back(std::stod(line.substr(0, line.find(','))));
    if (c.tc <= 0) throw std::runtime_error(path + ": no tc in the header line");
    return c;
}

struct PrePeak {
    std::vector<double> sizes, waits;
    long bursts = 0;
};

PrePeak pre_peak_bursts(const Catalogue& c, double tc) {
    PrePeak out;
    double size = 0, first = 0, last = 0, previous_last = -1;
    auto close = [&]() {
        if (size == 0) return;
        ++out.bursts;
        if (first <= c.peak_step) {
            out.sizes.push_back(size);
            if (previous_last >= 0) out.waits.push_back(first - previous_last);
        }
        previous_last = last;
    };
    for (std::size_t k = 0; k < c.t.size(); ++k) {
        if (k == 0 || c.t[k] - c.t[k - 1] >= tc) {
            close();
            size = 0;
            first = c.t[k];
        }
        ++size;
        last = c.t[k];
    }
    close();
    return out;
}

struct Curve {
    std::vector<double> strain, stress;
};

/// σ(ε) from a bench_failure --curve file, smoothed with a centred moving average of `half`
/// points on each side (the stress carries the sample's vibrations).
Curve read_curve(const std::string& path, int half) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::string line;
    std::getline(in, line);
    Curve raw;
    while (std::getline(in, line)) {
        std::istringstream row(line);
        std::string step, strain, stress;
        std::getline(row, step, ',');
        std::getline(row, strain, ',');
        std::getline(row, stress, ',');
        raw.strain.push_back(std::stod(strain));
        raw.stress.push_back(std::stod(stress));
    }
    Curve out;
    const int n = static_cast<int>(raw.strain.size());
    for (int k = half; k + half < n; ++k) {
        double s = 0;
        for (int m = k - half; m <= k + half; ++m) s += raw.stress[m];
        out.strain.push_back(raw.strain[k]);
        out.stress.push_back(s / (2 * half + 1));
    }
    return out;
}

double interpolate(const Curve& c, double strain) {
    const auto it = std::lower_bound(c.strain.begin(), c.strain.end(), strain);
    if (it == c.strain.begin()) return c.stress.front();
    if (it == c.strain.end()) return c.stress.back();
    const std::size_t k = static_cast<std::size_t>(it - c.strain.begin());
    const double w = (strain - c.strain[k - 1]) / (c.strain[k] - c.strain[k - 1]);
    return c.stress[k - 1] + w * (c.stress[k] - c.stress[k - 1]);
}

}  // namespace

int main(int argc, char** argv) try {
    std::vector<std::string> files, curves;
    double tc = 0;
    bool scan = false;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--tc" && k + 1 < argc) tc = std::stod(argv[++k]);
        else if (a == "--tc-scan") scan = true;
        else if (a == "--curves" && k + 2 < argc) {
            curves.push_back(argv[++k]);
            curves.push_back(argv[++k]);
        } else files.push_back(a);
    }
    if (scan && files.size() == 1) {
        const Catalogue a = read_catalogue(files[0]);
        std::printf("t_c/own  t_c  bursts  pre-peak  mean size  largest  tau (xmin, n)\n");
        for (double f : {0.5, 0.75, 1.0, 1.5, 2.0}) {
            const PrePeak p = pre_peak_bursts(a, f * a.tc);
            double mean = 0, largest = 0;
            for (double x : p.sizes) {
                mean += x;
                largest = std::max(largest, x);
            }
            mean /= std::max<std::size_t>(1, p.sizes.size());
            std::string tau = "—";
            try {
                const auto fit = rockdem::analysis::scan_xmin(rockdem::analysis::SortedSample(p.sizes, true), {20, 120});
                char text[96];
                std::snprintf(text, sizeof text, "%.2f ± %.2f (%.0f, %lld)", fit.best.alpha, fit.best.sigma, fit.best.xmin,
                              static_cast<long long>(fit.best.n));
                tau = text;
            } catch (const std::invalid_argument&) {
            }
            std::printf("%5.2f  %6.0f  %6ld  %8zu  %9.2f  %7.0f  %s\n", f, f * a.tc, p.bursts, p.sizes.size(), mean,
                        largest, tau.c_str());
        }
        return 0;
    }
    if (files.size() != 2) throw std::invalid_argument("usage: bench_catalogues A.events.csv B.events.csv [--tc T] [--curves A B]");
    const Catalogue a = read_catalogue(files[0]), b = read_catalogue(files[1]);
    if (tc <= 0) tc = a.tc;
    const PrePeak pa = pre_peak_bursts(a, tc), pb = pre_peak_bursts(b, tc);
    std::printf("t_c %.0f steps\n", tc);
    std::printf("breaks: %zu vs %zu (%+.1f %%)\n", a.t.size(), b.t.size(),
                100.0 * (static_cast<double>(b.t.size()) / static_cast<double>(a.t.size()) - 1));
    std::printf("bursts: %ld vs %ld; pre-peak %zu vs %zu\n", pa.bursts, pb.bursts, pa.sizes.size(), pb.sizes.size());
    using rockdem::analysis::two_sample_ks;
    if (!pa.sizes.empty() && !pb.sizes.empty()) {
        const auto ks = two_sample_ks(pa.sizes, pb.sizes);
        std::printf("KS pre-peak burst sizes: D %.4f, p %.3f\n", ks.D, ks.p);
    }
    if (!pa.waits.empty() && !pb.waits.empty()) {
        const auto ks = two_sample_ks(pa.waits, pb.waits);
        std::printf("KS pre-peak waiting times: D %.4f, p %.3f\n", ks.D, ks.p);
    }
    if (curves.size() == 2) {
        const Curve ca = read_curve(curves[0], 25), cb = read_curve(curves[1], 25);
        const double lo = std::max(ca.strain.front(), cb.strain.front());
        const double hi = std::min(ca.strain.back(), cb.strain.back());
        const double sigma_c = *std::max_element(ca.stress.begin(), ca.stress.end());
        double worst = 0, at = 0;
        for (int k = 0; k <= 2000; ++k) {
            const double e = lo + (hi - lo) * k / 2000.0;
            const double d = std::fabs(interpolate(ca, e) - interpolate(cb, e));
            if (d > worst) {
                worst = d;
                at = e;
            }
        }
        std::printf("sigma(eps): largest difference %.2f %% of sigma_c (at strain %.5f) over %.5f..%.5f\n",
                    100 * worst / sigma_c, at, lo, hi);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_catalogues: %s\n", e.what());
    return 1;
}
