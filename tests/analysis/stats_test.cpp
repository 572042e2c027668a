// Binning, ratio tests, scaling relations, spatial statistics, bootstrap coverage and the
// assembled stats answer, on synthetic catalogues whose truth is known.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/distribution_fit.hpp"
#include "analysis/likelihood_ratio.hpp"
#include "analysis/log_bins.hpp"
#include "analysis/scaling_relation.hpp"
#include "analysis/spatial.hpp"
#include "analysis/stats.hpp"
#include "analysis/stats_table.hpp"
#include "synthetic.hpp"

using namespace rockdem::analysis;
using rockdem::analysis::test::DiscreteSampler;
using rockdem::analysis::test::draw_continuous;

TEST_CASE("integer-aware log bins: a uniform integer sample has flat density 1/100", "[analysis][bins]") {
    std::vector<double> v;
    for (int rep = 0; rep < 50; ++rep)
        for (int x = 1; x <= 100; ++x) v.push_back(x);
    auto d = log_density(v, true, 10);
    REQUIRE(d.size() >= 15);
    int64_t total = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        // Every bin holds whole integers only, so each has p = 1/100 exactly — except the last,
        // which reaches past the largest value (100) where the density is zero.
        if (k + 1 < d.size()) CHECK(d[k].p == Approx(0.01).epsilon(1e-12));
        total += d[k].count;
    }
    CHECK(d.back().p < 0.01);
    CHECK(total == 5000);
}

TEST_CASE("continuous log bins reproduce a Pareto density", "[analysis][bins]") {
    std::mt19937_64 rng(5);
    auto v = draw_continuous(200000, 2.5, 1.0, 0, 1, rng);
    auto d = log_density(v, false, 10);
    // p(x) = 1.5 x^-2.5; the bin average of p over [lo, hi) differs from p at the geometric
    // centre by < 1 % for 10 bins per decade. Check the bins with ≥ 1000 counts to 4 %.
    int checked = 0;
    for (const auto& b : d) {
        if (b.count < 1000) continue;
        CHECK(b.p == Approx(1.5 * std::pow(b.x, -2.5)).epsilon(0.04));
        ++checked;
    }
    CHECK(checked >= 10);
}

TEST_CASE("likelihood ratio: a constant pointwise difference gives R = n·d and χ² p-values", "[analysis][ratio]") {
    std::vector<double> l1(10, -1.0), l2(10, -1.1), w(10, 3.0);
    auto r = likelihood_ratio(l1, l2, w, true, 1);
    CHECK(r.R == Approx(30 * 0.1));
    CHECK(r.p == Approx(std::erfc(std::sqrt(3.0))));  // P(χ²₁ > 2R) = erfc(√R)
    auto r2 = likelihood_ratio(l1, l2, w, true, 2);
    CHECK(r2.p == Approx(std::exp(-3.0)));             // P(χ²₂ > 2R) = e^{−R}
    // Vuong (non-nested): differences ±1 with mean 0.2 → R = 0.2n, σ² = 0.96.
    std::vector<double> a = {1, 1, 1, 0, 0}, b = {0, 0, 0, 1, 1}, ones(5, 1.0);
    auto v = likelihood_ratio(a, b, ones, false);
    CHECK(v.R == Approx(1.0));
    CHECK(v.R_normalized == Approx(1.0 / std::sqrt(5 * 0.96)));
    CHECK(v.p == Approx(std::erfc(1.0 / std::sqrt(2 * 5 * 0.96))));
}

TEST_CASE("scaling relation: ⟨E⟩ ∝ Δ^1.15 with log-normal scatter", "[analysis][scaling]") {
    std::mt19937_64 rng(3);
    DiscreteSampler d(2.0, 1, 0, 1);
    std::lognormal_distribution<double> noise(0.0, 0.3);
    std::vector<double> size, e;
    for (int k = 0; k < 50000; ++k) {
        double s = d(rng);
        size.push_back(s);
        e.push_back(2.0 * std::pow(s, 1.15) * noise(rng));
    }
    auto j = scaling_relation(size, e);
    CHECK(j["exponent"].get<double>() == Approx(1.15).margin(0.02));
    CHECK(j["burst_exponent"].get<double>() == Approx(1.15).margin(0.02));
    CHECK(j["exponent_err"].get<double>() < 0.02);
    CHECK(j["range"][0].get<double>() == 1.0);
    // The first bin holds only Δ = 1: its mean is 2·E[noise] = 2·e^{0.045}.
    CHECK(j["bins"][0]["mean"].get<double>() == Approx(2 * std::exp(0.045)).epsilon(0.01));
}

namespace {
Burst at(double x, double y, double z, int64_t index) {
    Burst b;
    b.index = index;
    b.first_t = b.last_t = static_cast<double>(index) * 100;
    b.size = 1;
    b.x = x, b.y = y, b.z = z;
    b.strain = 1e-6 * index;
    return b;
}
}  // namespace

TEST_CASE("consecutive distance: alternating between two points gives rms = their distance", "[analysis][spatial]") {
    std::vector<Burst> b;
    for (int k = 0; k < 201; ++k) b.push_back(k % 2 ? at(0, 0, 0, k) : at(30, 40, 0, k));
    auto j = consecutive_distance(b, SampleGeometry{100, 250}, 50);
    REQUIRE(j["points"].size() == 4);
    for (const auto& p : j["points"]) {
        CHECK(p["rms"].get<double>() == Approx(50));
        CHECK(p["over_D0"].get<double>() == Approx(0.5));
        CHECK(p["over_H0"].get<double>() == Approx(0.2));
    }
    // Random pairs of the set: half the pairs are 0 apart, half 50 → rms² ≈ 2 Var = 50²/2.
    CHECK(j["baseline_rms"].get<double>() == Approx(50 / std::sqrt(2.0)).epsilon(0.01));
}

TEST_CASE("correlation integral: D2 ≈ 1 on a line, ≈ 2 in a plane, ≈ 3 in a volume", "[analysis][spatial]") {
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(0, 1000);
    for (int dim : {1, 2, 3}) {
        std::vector<Burst> b;
        for (int k = 0; k < 800; ++k) b.push_back(at(u(rng), dim > 1 ? u(rng) : 0, dim > 2 ? u(rng) : 0, k));
        auto cw = correlation_windows(b, SampleGeometry{1000, 1000}, 200, 24);
        REQUIRE(cw.windows.size() == 4);
        auto j = correlation_integral_json(cw, std::nullopt);
        // Pooled over four windows, the small-r slope has an edge bias of a few per cent.
        CHECK(j["last_windows"]["slope"].get<double>() == Approx(dim).margin(0.2 * dim));
        for (const auto& w : j["windows"]) {
            auto C = w["C"].get<std::vector<double>>();
            CHECK(C.back() == Approx(1.0));  // r_max = 2·H0 exceeds every distance
            for (std::size_t k = 1; k < C.size(); ++k) CHECK(C[k] >= C[k - 1]);
        }
    }
}

// Coverage: over independent samples the bootstrap 68 % intervals must contain the truth in
// about 68 % of cases. With R replications the observed rate has σ = √(0.68·0.32/R); the
// accepted band is ±3σ.
TEST_CASE("bootstrap intervals cover the true exponent at about their nominal rate", "[analysis][bootstrap]") {
    std::mt19937_64 rng(4242);
    SECTION("pure power law, continuous α = 2.5, n = 2000, B = 100, 120 samples: α ± err") {
        const int reps = 120;
        int covered = 0;
        DistributionOptions opt;
        opt.bootstrap = 100;
        for (int r = 0; r < reps; ++r) {
            auto v = draw_continuous(2000, 2.5, 1.0, 0, 1, rng);
            opt.seed = 100 + r;
            auto j = analyse_distribution(v, {}, 1, opt);
            double a = j["power_law"]["alpha"].get<double>(), e = j["power_law"]["alpha_err_bootstrap"].get<double>();
            covered += std::abs(a - 2.5) <= e;
        }
        const double rate = static_cast<double>(covered) / reps, sd = std::sqrt(0.683 * 0.317 / reps);
        CHECK(rate >= 0.683 - 3 * sd);
        CHECK(rate <= 0.683 + 3 * sd);
    }
    SECTION("paper's form, integer sizes τ = 1.8, Δ* = 100, c = 1.5, n = 3000, B = 60, 80 samples: ci68") {
        const int reps = 80;
        int covered = 0;
        DiscreteSampler d(1.8, 1, 100, 1.5);
        DistributionOptions opt;
        opt.discrete = true;
        opt.bootstrap = 60;
        for (int r = 0; r < reps; ++r) {
            auto v = d.draw(3000, rng);
            opt.seed = 900 + r;
            auto j = analyse_distribution(v, {}, 1, opt);
            auto ci = j["fit"]["exponent_ci68"];
            covered += ci[0].get<double>() <= 1.8 && 1.8 <= ci[1].get<double>();
        }
        const double rate = static_cast<double>(covered) / reps, sd = std::sqrt(0.683 * 0.317 / reps);
        CHECK(rate >= 0.683 - 3 * sd);
        CHECK(rate <= 0.683 + 3 * sd);
    }
}

namespace {
// A run with planted bursts: sizes from the paper's form, breaks 0..tc−1 steps apart inside a
// burst, tc + geometric gaps between bursts, event energies uniform in [0.5, 1.5] (so
// ⟨E⟩ = Δ exactly in expectation: ν_E = 1 and α = τ by the scaling relation).
RunBursts planted_run(int64_t id, std::size_t n_bursts, uint64_t seed, double tau) {
    std::mt19937_64 rng(seed);
    DiscreteSampler sizes(tau, 1, 1200, 1.5);
    std::uniform_real_distribution<double> u(0, 1);
    const int64_t tc = 25;
    std::vector<EventPoint> ev;
    double t = 0;
    for (std::size_t b = 0; b < n_bursts; ++b) {
        int64_t s = static_cast<int64_t>(sizes(rng));
        for (int64_t k = 0; k < s; ++k) {
            if (k > 0) t += std::floor(u(rng) * tc);
            ev.push_back({t, 400 * u(rng), 400 * u(rng), 1000 * u(rng), 0.5 + u(rng), t * 1e-7});
        }
        t += tc + std::floor(-200 * std::log(1 - u(rng)));
    }
    RunBursts r;
    r.run_id = id;
    r.tc = 25;
    r.peak = Peak{static_cast<int64_t>(0.9 * t), 0.9 * t * 1e-7, 1.0};
    r.bursts = find_bursts(ev, 25, r.peak);
    r.geometry = SampleGeometry{438.57, 1008.71};
    return r;
}
}  // namespace

TEST_CASE("stats answer of a planted run: structure, exponents and the scaling check", "[analysis][stats]") {
    auto run = planted_run(7, 20000, 31, 2.22);
    REQUIRE(run.bursts.size() == 20000);
    StatsOptions opt;
    opt.bootstrap = 40;
    auto s = compute_stats(std::span<const RunBursts>(&run, 1), 25, opt);
    CHECK(s["tc"] == 25);
    CHECK(s["bootstrap_unit"] == "burst");
    CHECK(s["peak_strain"].get<double>() == Approx(run.peak->strain));
    for (auto phase : {"all", "pre", "post"}) REQUIRE(s["phases"][phase].is_object());
    const auto& all = s["phases"]["all"];
    CHECK(all["bursts"] == 20000);
    CHECK(s["phases"]["pre"]["bursts"].get<int>() + s["phases"]["post"]["bursts"].get<int>() == 20000);
    for (auto q : {"size", "energy", "duration", "waiting"}) {
        INFO(q);
        for (auto key : {"bins", "fit", "power_law", "truncated_power_law", "comparisons", "exponent_vs_xmin"})
            CHECK(all[q].contains(key));
        for (auto key : {"exponent", "exponent_err", "cutoff", "cutoff_err", "shape", "shape_err", "xmin", "n", "discrete"})
            CHECK(all[q]["fit"].contains(key));
        for (auto key : {"alpha", "sigma", "xmin", "D"}) CHECK(all[q]["power_law"].contains(key));
    }
    CHECK(all["size"]["fit"]["discrete"] == true);
    CHECK(all["energy"]["fit"]["discrete"] == false);
    // τ = 2.22 from 20000 sizes: within 0.06 (≈ 4 bootstrap σ); the stated error is that σ
    // to within a factor 2 of the Cramér–Rao value ≈ 0.015.
    CHECK(std::abs(all["size"]["fit"]["exponent"].get<double>() - 2.22) <= 0.06);
    CHECK(all["size"]["fit"]["exponent_err"].get<double>() > 0.005);
    CHECK(all["size"]["fit"]["exponent_err"].get<double>() < 0.06);
    // E = Σ of Δ uniform energies: ν_E = 1 exactly in the mean.
    CHECK(all["energy_vs_size"]["exponent"].get<double>() == Approx(1.0).margin(0.03));
    // The check α = (τ + ν_E − 1)/ν_E holds by construction.
    CHECK(all["scaling_checks"]["alpha"]["agree_within_2_sigma"] == true);
    CHECK(all["correlation_integral"]["windows"].size() == 100);
    CHECK(all["consecutive_distance_vs_strain"]["points"].size() == 399);
    // Pre/post windows of C(r) split the run's windows.
    CHECK(s["phases"]["pre"]["correlation_integral"]["windows"].size() +
              s["phases"]["post"]["correlation_integral"]["windows"].size() ==
          100);
}

TEST_CASE("pooled stats over an ensemble bootstrap whole runs", "[analysis][stats]") {
    std::vector<RunBursts> runs;
    for (int k = 0; k < 5; ++k) runs.push_back(planted_run(k + 1, 3000, 100 + k, 2.22));
    StatsOptions opt;
    opt.bootstrap = 30;
    opt.phases = {"all"};
    auto s = compute_stats(runs, 25, opt);
    CHECK(s["bootstrap_unit"] == "run");
    CHECK(s["runs"].size() == 5);
    const auto& all = s["phases"]["all"];
    CHECK(all["bursts"] == 15000);
    CHECK(all["size"]["fit"]["bootstrap_unit"] == "run");
    CHECK(std::abs(all["size"]["fit"]["exponent"].get<double>() - 2.22) <= 0.07);
    CHECK(all["correlation_integral"].is_array());
    CHECK(all["correlation_integral"].size() == 5);
    CHECK(all["correlation_integral"][2]["run"] == 3);
}

TEST_CASE("stats of an imported run (no curve) have no pre/post phases", "[analysis][stats]") {
    auto run = planted_run(1, 500, 9, 2.0);
    run.peak.reset();
    for (auto& b : run.bursts) b.phase.reset();
    run.geometry.reset();
    StatsOptions opt;
    opt.bootstrap = 5;
    auto s = compute_stats(std::span<const RunBursts>(&run, 1), 25, opt);
    CHECK(s["phases"]["pre"].is_null());
    CHECK(s["phases"]["post"].is_null());
    CHECK(s["phases"]["all"]["bursts"] == 500);
    CHECK(s["peak_strain"].is_null());
    CHECK_THROWS_AS(compute_stats(std::span<const RunBursts>(&run, 1), 25, {.phases = {"middle"}}), std::invalid_argument);
}

TEST_CASE("a sample of one repeated value gets bins but no fit, with a note", "[analysis][stats]") {
    std::vector<double> v(300, 4.0);
    auto j = analyse_distribution(v, {}, 1, DistributionOptions{.discrete = true, .bootstrap = 5});
    CHECK(j["fit"].is_null());
    CHECK(j["power_law"].is_null());
    CHECK(j["note"].get<std::string>().find("all values are equal") != std::string::npos);
    CHECK(j["bins"].size() == 1);
    // Two values: the tail at the smaller one is fittable.
    v.resize(600, 9.0);
    CHECK_FALSE(analyse_distribution(v, {}, 1, DistributionOptions{.discrete = true, .bootstrap = 5})["fit"].is_null());
}

namespace {
bool lists_cutoff(const nlohmann::json& fit) {
    for (const auto& h : fit["at_bound"])
        if (h["parameter"] == "cutoff") return true;
    return false;
}
}  // namespace

TEST_CASE("a fit's bound flags agree, and a fit with too few points or too little range is flagged unreliable",
          "[analysis][stats][fits]") {
    using rockdem::analysis::test::DiscreteSampler;
    DistributionOptions opt;
    opt.discrete = true;
    opt.bootstrap = 0;
    // A clean, large sample of the paper's form: reliable, no reasons.
    std::mt19937_64 rng(11);
    auto big = DiscreteSampler(2.2, 1, 1200, 1.5).draw(20000, rng);
    auto good = analyse_distribution(big, {}, 1, opt);
    REQUIRE(good["fit"].is_object());
    CHECK(good["fit"]["reliable"] == true);
    CHECK(good["fit"]["unreliable"].empty());
    CHECK(good["fit"]["cutoff_at_bound"].get<bool>() == lists_cutoff(good["fit"]));

    // Small runs give a handful of sizes 1–5: every such fit spans less than a decade, is
    // flagged with its reasons, and its cutoff flag says what its bound list says.
    int flagged = 0;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        std::mt19937_64 r(seed);
        auto small = DiscreteSampler(1.5, 1, 2, 2).draw(60 + 10 * seed, r);
        auto j = analyse_distribution(small, {}, 1, opt);
        REQUIRE(j["fit"].is_object());
        const auto& fit = j["fit"];
        INFO("seed " << seed << ": " << fit.dump());
        CHECK(fit["cutoff_at_bound"].get<bool>() == lists_cutoff(fit));
        CHECK(fit["reliable"] == false);
        bool short_range = false;
        for (const auto& reason : fit["unreliable"])
            short_range |= reason.get<std::string>().find("less than a decade") != std::string::npos;
        CHECK(short_range);
        flagged += fit["reliable"] == false;
    }
    CHECK(flagged == 8);
}

TEST_CASE("the unreliable-fit criteria: tail size, range, and a cutoff below xmin or at its lower bound",
          "[analysis][stats][fits]") {
    PowerLawFit pl;
    pl.xmin = 2;
    pl.n = 500;
    TailCells cells;
    cells.max_x = 400;
    CutoffFit fit;
    fit.model.log_cutoff = std::log(100.0);
    CHECK(unreliable_reasons(pl, cells, fit).empty());
    pl.n = 49;
    CHECK(unreliable_reasons(pl, cells, fit).size() == 1);
    CHECK(unreliable_reasons(pl, cells, fit)[0].get<std::string>().find("only 49 values") != std::string::npos);
    pl.n = 50;
    cells.max_x = 19.9;
    CHECK(unreliable_reasons(pl, cells, fit)[0].get<std::string>().find("less than a decade (max/xmin = 9.95)") !=
          std::string::npos);
    cells.max_x = 400;
    fit.model.log_cutoff = std::log(1.5);
    CHECK(unreliable_reasons(pl, cells, fit)[0].get<std::string>().find("cutoff (1.5) lies below xmin (2)") !=
          std::string::npos);
    // A cutoff at its upper bound only means none is resolved: the exponent stands.
    fit.model.log_cutoff = std::log(1e6);
    fit.at_bound = {{"cutoff", true, 1e6}};
    CHECK(unreliable_reasons(pl, cells, fit).empty());
    fit.model.log_cutoff = std::log(3.0);
    fit.at_bound = {{"cutoff", false, 3.0}};
    CHECK(unreliable_reasons(pl, cells, fit).size() == 1);
}

TEST_CASE("the Markdown table keeps an unreliable fit out of its rows and says why, and --phase post fills its rows",
          "[analysis][stats][table]") {
    // One quantity per phase, as analyse_distribution builds it.
    DistributionOptions opt;
    opt.discrete = true;
    opt.bootstrap = 0;
    std::mt19937_64 rng(5);
    auto big = rockdem::analysis::test::DiscreteSampler(2.2, 1, 1200, 1.5).draw(20000, rng);
    auto small = rockdem::analysis::test::DiscreteSampler(1.5, 1, 2, 2).draw(80, rng);
    nlohmann::json reliable = analyse_distribution(big, {}, 1, opt);
    nlohmann::json unreliable = analyse_distribution(small, {}, 1, opt);
    REQUIRE(unreliable["fit"]["reliable"] == false);
    auto answer = [&](const char* phase, const nlohmann::json& size) {
        nlohmann::json p = {{"bursts", 100}, {"breaks", 300}, {"size", size}};
        return nlohmann::json{{"tc", 25}, {"runs", {{{"run", 1}}}}, {"bootstrap", 0}, {"bootstrap_unit", "burst"},
                              {"phases", {{phase, p}}}};
    };
    // --phase post: the table's rows are the post-peak phase's, not "—".
    const std::string post = stats_markdown(answer("post", reliable));
    CHECK(post.find("phase post unless stated") != std::string::npos);
    char tau[32];
    std::snprintf(tau, sizeof tau, "%.4g", reliable["fit"]["exponent"].get<double>());
    CHECK(post.find("| size exponent τ | " + std::string(tau) + " |") != std::string::npos);
    // An unreliable τ: no number in its row, the reason under the table, and no prediction
    // built on it.
    const std::string pre = stats_markdown(answer("pre", unreliable));
    std::snprintf(tau, sizeof tau, "%.4g", unreliable["fit"]["exponent"].get<double>());
    CHECK(pre.find("| size exponent τ | — (unreliable fit) |") != std::string::npos);
    CHECK(pre.find("| size exponent τ | " + std::string(tau)) == std::string::npos);
    CHECK(pre.find("Unreliable fits") != std::string::npos);
    CHECK(pre.find(unreliable["fit"]["unreliable"][0].get<std::string>()) != std::string::npos);
    CHECK(pre.find("α predicted (τ + ν_E − 1)/ν_E | — (τ unreliable)") != std::string::npos);
}
