// The scaling relations ⟨E⟩(Δ), ⟨T⟩(Δ) and the durations T = t_Δ − t_1 on synthetic catalogues
// whose exponents are known: recovered within the stated error, single breaks (T = 0) left out
// of the duration statistics, and the smallest bins not deciding the slope.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "analysis/bursts.hpp"
#include "analysis/scaling_relation.hpp"
#include "analysis/stats.hpp"
#include "analysis/stats_table.hpp"
#include "synthetic.hpp"

using namespace rockdem::analysis;
using nlohmann::json;
using rockdem::analysis::test::DiscreteSampler;

namespace {

struct Truth {
    double tau = 2.0;        ///< sizes p(Δ) ∝ Δ^-τ, Δ ≥ 1
    double nu_T = 0.8;       ///< T = c_T Δ^ν_T · noise_T
    double c_T = 6;
    double sigma_T = 0.3;    ///< log-normal scatter of T (0: exact)
    double nu_E = 1.15;      ///< E = Δ^ν_E · noise_E
    double sigma_E = 0.5;
};

// A catalogue of break events (continuous times, as an imported one): burst k has Δ breaks
// evenly spaced over its duration T (0 for Δ = 1), each break carrying E/Δ, and bursts are
// tc + an exponential gap apart. tc = 200 exceeds every gap inside a burst (T/(Δ − 1) ≤ 6·e^{5σ}·2^{-0.2}).
// The size table (2·10^6 entries) is built once per τ.
const DiscreteSampler& sizes_for(double tau) {
    static std::map<double, DiscreteSampler> table;
    auto it = table.find(tau);
    if (it == table.end()) it = table.emplace(tau, DiscreteSampler(tau, 1, 0, 1)).first;
    return it->second;
}

std::vector<EventPoint> catalogue(std::size_t n, const Truth& truth, uint64_t seed) {
    std::mt19937_64 rng(seed);
    const DiscreteSampler& sizes = sizes_for(truth.tau);
    std::normal_distribution<double> g(0, 1);
    std::exponential_distribution<double> gap(1 / 300.0);
    std::vector<EventPoint> ev;
    double t = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const auto size = static_cast<int64_t>(sizes(rng));
        const double T = size == 1 ? 0 : truth.c_T * std::pow(size, truth.nu_T) * std::exp(truth.sigma_T * g(rng));
        const double E = std::pow(size, truth.nu_E) * std::exp(truth.sigma_E * g(rng));
        for (int64_t j = 0; j < size; ++j)
            ev.push_back({t + (size == 1 ? 0 : T * static_cast<double>(j) / static_cast<double>(size - 1)), 0, 0, 0,
                          E / static_cast<double>(size)});
        t += T + 200 + gap(rng);
    }
    return ev;
}

RunBursts imported(std::size_t n, const Truth& truth, uint64_t seed) {
    RunBursts r;
    r.run_id = 1;
    r.tc = 200;
    r.bursts = find_bursts(catalogue(n, truth, seed), 200);
    return r;
}

json stats_of(const RunBursts& r) {
    StatsOptions opt;
    opt.bootstrap = 0;
    opt.phases = {"all"};
    return compute_stats(std::span<const RunBursts>(&r, 1), r.tc, opt);
}

}  // namespace

TEST_CASE("durations are t_last − t_first: single breaks have T = 0 and are left out, counted",
          "[analysis][scaling][duration]") {
    const auto run = imported(3000, Truth{}, 5);
    REQUIRE(run.bursts.size() == 3000);
    int64_t single = 0;
    for (const auto& b : run.bursts) {
        CHECK(b.duration == Approx(b.last_t - b.first_t));
        if (b.size == 1) {
            ++single;
            CHECK(b.duration == 0);
        }
    }
    REQUIRE(single > 1000);  // τ = 2: about 60 % single breaks
    const json all = stats_of(run)["phases"]["all"];
    // The duration distribution holds exactly the bursts with Δ ≥ 2 (here every one has T > 0).
    CHECK(all["duration"]["n"] == 3000 - single);
    CHECK(all["duration"]["excluded"] == single);
    CHECK(all["duration"]["single_break"] == single);
    CHECK(all["duration"]["fit"]["xmin"].get<double>() > 0);
    CHECK(all["size"]["excluded"] == 0);
    // ⟨T⟩(Δ) is defined only for Δ ≥ 2: no bin, no burst of Δ = 1 in it.
    const json& dvs = all["duration_vs_size"];
    CHECK(dvs["min_size"] == 2);
    CHECK(dvs["n"] == 3000 - single);
    for (const auto& b : dvs["bins"]) CHECK(b["x"].get<double>() >= 2);
    CHECK(dvs["range"][0].get<double>() == 2);
    // The Markdown table says so under its rows.
    const std::string md = stats_markdown(stats_of(run));
    CHECK(md.find("fitted over T > 0: " + std::to_string(single) + " of the 3000 bursts (phase all) have T = 0 and are left out (" +
                  std::to_string(single) + " single breaks)") != std::string::npos);
    // The energy relation keeps Δ = 1.
    CHECK(all["energy_vs_size"]["range"][0].get<double>() == 1);
    CHECK(all["energy_vs_size"]["n"] == 3000);
}

TEST_CASE("ν_T = 0.8 and ν_E = 1.15 of a synthetic catalogue are recovered within their stated errors",
          "[analysis][scaling][duration]") {
    SECTION("T = 6 Δ^0.8 exactly, many single breaks (τ = 2.5): the case the old fit got as 1.5") {
        Truth truth;
        truth.tau = 2.5;
        truth.sigma_T = 0;
        const json all = stats_of(imported(12000, truth, 7))["phases"]["all"];
        const json& d = all["duration_vs_size"];
        INFO(d.dump());
        CHECK(d["exponent"].get<double>() == Approx(0.8).margin(0.01));
        CHECK(d["bins_fitted"].get<int>() >= 8);
        CHECK(d["n_fitted"].get<int>() <= d["n"].get<int>());
        // The bins' means are those of 6 Δ^0.8: the prefactor is 6.
        CHECK(d["prefactor"].get<double>() == Approx(6).epsilon(0.03));
        const json& e = all["energy_vs_size"];
        CHECK(std::abs(e["exponent"].get<double>() - 1.15) <= 0.05);
        CHECK(std::abs(e["exponent"].get<double>() - 1.15) <= 2 * e["exponent_err"].get<double>());
        // β = (τ + ν_T − 1)/ν_T from the same answer: the check is built from the new ν_T.
        const json& beta = all["scaling_checks"]["beta"];
        REQUIRE(beta.is_object());
        const double tau = all["size"]["fit"]["exponent"].get<double>();
        CHECK(beta["predicted"].get<double>() == Approx((tau + d["exponent"].get<double>() - 1) / d["exponent"].get<double>()));
    }
    SECTION("with scatter (σ_T = 0.3, σ_E = 0.5), τ = 2, 12000 bursts") {
        const json all = stats_of(imported(12000, Truth{}, 11))["phases"]["all"];
        for (auto [key, truth] : {std::pair{"duration_vs_size", 0.8}, std::pair{"energy_vs_size", 1.15}}) {
            const json& r = all[key];
            INFO(key << ": " << r.dump());
            const double nu = r["exponent"].get<double>(), err = r["exponent_err"].get<double>();
            CHECK(std::abs(nu - truth) <= 0.05);
            CHECK(std::abs(nu - truth) <= 2 * err);
            CHECK(err < 0.05);
            CHECK(err >= r["exponent_err_sampling"].get<double>());
            CHECK(err >= r["exponent_err_residual"].get<double>());
        }
    }
}

TEST_CASE("the stated error of ν covers the truth at about its nominal rate", "[analysis][scaling]") {
    // 120 catalogues of 3000 bursts: |ν − truth| ≤ err in ≥ 68 % − 3σ of them (the error is the
    // larger of two standard errors, so it may over-cover) and ≤ 2 err in ≥ 90 %.
    const int reps = 120;
    int within1 = 0, within2 = 0;
    for (int r = 0; r < reps; ++r) {
        const auto ev = catalogue(3000, Truth{}, 1000 + r);
        const auto bursts = find_bursts(ev, 200);
        std::vector<double> size, T;
        for (const auto& b : bursts) size.push_back(static_cast<double>(b.size)), T.push_back(b.duration);
        const json j = scaling_relation(size, T, {.min_size = 2});
        const double d = std::abs(j["exponent"].get<double>() - 0.8), err = j["exponent_err"].get<double>();
        within1 += d <= err;
        within2 += d <= 2 * err;
    }
    const double sd = std::sqrt(0.683 * 0.317 / reps);
    CHECK(static_cast<double>(within1) / reps >= 0.683 - 3 * sd);
    CHECK(static_cast<double>(within2) / reps >= 0.90);
}

TEST_CASE("a crowded first bin off the scaling does not decide the slope", "[analysis][scaling]") {
    // y = 2 Δ^1.15 for Δ ≥ 2 and 80 % of the bursts at Δ = 1 with y = 0.5 (off the line by a
    // factor 4). Count weights let that one bin pull the slope; one point per bin does not.
    std::mt19937_64 rng(9);
    DiscreteSampler sizes(1.6, 2, 0, 1);
    std::lognormal_distribution<double> noise(0, 0.2);
    std::vector<double> size, y;
    for (int k = 0; k < 40000; ++k) {
        size.push_back(1), y.push_back(0.5 * noise(rng));
        if (k % 4 == 0) {
            const double s = sizes(rng);
            size.push_back(s), y.push_back(2 * std::pow(s, 1.15) * noise(rng));
        }
    }
    const json j = scaling_relation(size, y);
    INFO(j.dump());
    CHECK(j["bins"][0]["count"] == 40000);
    CHECK(j["exponent"].get<double>() == Approx(1.15).margin(0.05));
    // The same bins with count weights (the former fit): far off.
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& b : j["bins"]) {
        if (b["count"].get<int>() < j["min_count"].get<int>()) continue;
        const double w = b["count"].get<double>(), x = std::log10(b["x"].get<double>()), v = std::log10(b["mean"].get<double>());
        sw += w, sx += w * x, sy += w * v, sxx += w * x * x, sxy += w * x * v;
    }
    const double weighted = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
    CHECK(std::abs(weighted - 1.15) > 0.2);
    // Leaving Δ = 1 out (as for durations) removes it altogether.
    CHECK(scaling_relation(size, y, {.min_size = 2})["exponent"].get<double>() == Approx(1.15).margin(0.02));
}

TEST_CASE("bursts of Δ ≥ 2 within one instant (T = 0) count towards ⟨T⟩", "[analysis][scaling][duration]") {
    // Δ = 2: T ∈ {0, 0, 4, 4} → ⟨T⟩ = 2; Δ = 3: T = 6 ×4 → 6. Zeros lower the mean, they are not dropped.
    std::vector<double> size = {2, 2, 2, 2, 3, 3, 3, 3, 1, 1}, T = {0, 0, 4, 4, 6, 6, 6, 6, 0, 0};
    const json j = scaling_relation(size, T, {.min_count = 4, .min_size = 2});
    REQUIRE(j["bins"].size() == 2);
    CHECK(j["bins"][0]["mean"].get<double>() == 2);
    CHECK(j["bins"][1]["mean"].get<double>() == 6);
    CHECK(j["n"] == 8);
    CHECK(j["exponent"].get<double>() == Approx(std::log(3.0) / std::log(1.5)));
}
