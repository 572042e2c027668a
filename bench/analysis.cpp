// bench_analysis: bursts and the full statistics of a synthetic run with 10^6 break events
// (the budget is ≤ 2 s for both). The catalogue has the paper's statistics: burst
// sizes from p(Δ) ∝ Δ^-2.22 e^{−(Δ/1200)^1.5}, breaks within a burst 0..tc−1 steps apart,
// gaps between bursts tc + Pareto, energies Pareto(α = 2), positions uniform in the cylinder,
// a stress peak at 88 % of the loading.
// usage: bench_analysis [events = 1000000] [bootstrap = 100] [threads = 2]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include "analysis/bursts.hpp"
#include "analysis/curve_peak.hpp"
#include "analysis/stats.hpp"

using namespace rockdem::analysis;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// CPU seconds of the whole process (all threads): on a shared machine the honest cost.
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

std::vector<double> size_cdf() {
    std::vector<double> cdf;
    double total = 0;
    for (int x = 1; x < 20000; ++x) cdf.push_back(total += std::pow(x, -2.22) * std::exp(-std::pow(x / 1200.0, 1.5)));
    for (auto& c : cdf) c /= total;
    return cdf;
}
}  // namespace

int main(int argc, char** argv) {
    const std::size_t n_events = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1'000'000;
    StatsOptions opt;
    if (argc > 2) opt.bootstrap = std::atoi(argv[2]);
    if (argc > 3) opt.threads = std::atoi(argv[3]);
    const int64_t tc = 25;
    const double D0 = 438.57, H0 = 1008.71;

    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    auto cdf = size_cdf();
    std::vector<EventPoint> events;
    events.reserve(n_events);
    int64_t t = 0;
    while (events.size() < n_events) {
        int64_t size = 1 + (std::lower_bound(cdf.begin(), cdf.end(), u(rng)) - cdf.begin());
        for (int64_t k = 0; k < size && events.size() < n_events; ++k) {
            if (k > 0) t += std::uniform_int_distribution<int64_t>(0, tc - 1)(rng);
            double r = 0.5 * D0 * std::sqrt(u(rng)), phi = 2 * M_PI * u(rng);
            events.push_back({static_cast<double>(t), r * std::cos(phi), r * std::sin(phi), H0 * u(rng), std::pow(1 - u(rng), -1.0),
                              0.0});
        }
        t += tc + static_cast<int64_t>(tc * (std::pow(1 - u(rng), -1.0 / 1.2) - 1));
    }
    const double strain_per_step = 0.008 / static_cast<double>(t);  // t: the last event time
    for (auto& e : events) e.strain = e.t * strain_per_step;
    std::vector<CurveRow> curve;
    const int64_t peak_step = static_cast<int64_t>(0.88 * t);
    for (int64_t s = 0; s <= t; s += std::max<int64_t>(1, t / 20000))
        curve.push_back({s, s * strain_per_step, 1.0 - std::pow((s - peak_step) / double(t), 2)});

    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_seconds();
    auto peak = find_peak(curve);
    RunBursts run{1, static_cast<double>(tc), find_bursts(events, tc, peak), peak, SampleGeometry{D0, H0}};
    const double t_bursts = seconds_since(t0), c_bursts = cpu_seconds() - c0;

    t0 = std::chrono::steady_clock::now();
    c0 = cpu_seconds();
    auto stats = compute_stats(std::span<const RunBursts>(&run, 1), tc, opt);
    const double t_stats = seconds_since(t0), c_stats = cpu_seconds() - c0;
    const std::size_t json_bytes = stats.dump().size();

    auto& all = stats["phases"]["all"];
    std::printf("events %zu  bursts %zu  bootstrap %d  threads %d\n", events.size(), run.bursts.size(), opt.bootstrap,
                opt.threads);
    std::printf("wall: bursts %.3f s  stats %.3f s  total %.3f s   (budget 2 s)\n", t_bursts, t_stats,
                t_bursts + t_stats);
    std::printf("cpu:  bursts %.3f s  stats %.3f s  total %.3f s   (all threads)\n", c_bursts, c_stats,
                c_bursts + c_stats);
    for (const char* q : {"size", "energy", "duration", "waiting"}) {
        auto& f = all[q]["fit"];
        if (f.is_null()) continue;
        std::printf("  %-8s n=%-7lld xmin=%-8.3g exponent=%.3f ± %.3f  cutoff=%.3g  shape=%.2f  alpha_pl=%.3f\n", q,
                    f["n"].get<long long>(), f["xmin"].get<double>(), f["exponent"].get<double>(),
                    f["exponent_err"].is_null() ? NAN : f["exponent_err"].get<double>(), f["cutoff"].get<double>(),
                    f["shape"].get<double>(), all[q]["power_law"]["alpha"].get<double>());
    }
    std::printf("  stats JSON: %zu bytes\n", json_bytes);
    return 0;
}
