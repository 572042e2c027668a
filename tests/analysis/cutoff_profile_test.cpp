// The paper's form's profile-likelihood interval of the exponent, and the fits it flags: on
// catalogues drawn from p(Δ) ∝ Δ^-τ exp(−(Δ/Δ*)^c) with known τ, Δ*, c.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "analysis/cutoff_power_law.hpp"
#include "analysis/distribution_fit.hpp"
#include "synthetic.hpp"

using namespace rockdem::analysis;
using nlohmann::json;
using rockdem::analysis::test::DiscreteSampler;

namespace {
bool has_reason(const json& fit, const std::string& words) {
    for (const auto& r : fit["unreliable"])
        if (r.get<std::string>().find(words) != std::string::npos) return true;
    return false;
}
}  // namespace

TEST_CASE("profile interval of τ: ends 1.92 below the optimum, covering the truth", "[analysis][cutoff][profile]") {
    // τ = 1.8, Δ* = 100, c = 1.5 on Δ ≥ 1; n = 5000.
    std::mt19937_64 rng(23);
    const DiscreteSampler d(1.8, 1, 100, 1.5);
    SortedSample s(d.draw(5000, rng), true);
    const TailCells cells = make_tail_cells(s, 1);
    const CutoffFit best = fit_cutoff_power_law(cells);
    const ProfileInterval p = profile_exponent_interval(cells, best);
    INFO("tau " << best.model.exponent << " [" << p.lo << ", " << p.hi << "]");
    REQUIRE(std::isfinite(p.lo));
    REQUIRE(std::isfinite(p.hi));
    CHECK(p.drop == 1.92);
    CHECK(p.lo < 1.8);
    CHECK(1.8 < p.hi);
    CHECK(p.lo < best.model.exponent);
    CHECK(best.model.exponent < p.hi);
    CHECK(p.hi - p.lo < 0.3);
    // The ends are where the profile has dropped by 1.92, and inside it has dropped by less.
    CHECK(best.log_likelihood - profile_log_likelihood(cells, p.lo, best.model) == Approx(1.92).margin(0.01));
    CHECK(best.log_likelihood - profile_log_likelihood(cells, p.hi, best.model) == Approx(1.92).margin(0.01));
    const double mid = 0.5 * (best.model.exponent + p.hi);
    CHECK(best.log_likelihood - profile_log_likelihood(cells, mid, best.model) < 1.92);
    // The 1σ interval (drop 0.5) lies inside, about half as wide (a nearly quadratic profile).
    const ProfileInterval q = profile_exponent_interval(cells, best, 0.5);
    CHECK(p.lo < q.lo);
    CHECK(q.hi < p.hi);
    CHECK((q.hi - q.lo) / (p.hi - p.lo) == Approx(1 / 1.96).epsilon(0.2));
}

TEST_CASE("profile 95 % intervals of τ cover the truth at about their rate", "[analysis][cutoff][profile]") {
    // 40 catalogues of 2000 sizes (τ = 2.2, Δ* = 300, c = 1.5): covered in ≥ 95 % − 3σ.
    std::mt19937_64 rng(77);
    const DiscreteSampler d(2.2, 1, 300, 1.5);
    const int reps = 40;
    int covered = 0;
    for (int r = 0; r < reps; ++r) {
        SortedSample s(d.draw(2000, rng), true);
        const TailCells cells = make_tail_cells(s, 1);
        const CutoffFit best = fit_cutoff_power_law(cells);
        const ProfileInterval p = profile_exponent_interval(cells, best);
        covered += p.lo <= 2.2 && 2.2 <= p.hi;
    }
    CHECK(static_cast<double>(covered) / reps >= 0.95 - 3 * std::sqrt(0.95 * 0.05 / reps));
}

TEST_CASE("the answer's fit carries the profile interval, and degenerate cutoffs are flagged unreliable",
          "[analysis][cutoff][profile][fits]") {
    DistributionOptions opt;
    opt.discrete = true;
    opt.bootstrap = 20;
    SECTION("drawn from the form with its cutoff resolved: reliable, interval around the truth beside the bootstrap error") {
        // τ = 1.8, Δ* = 100, c = 1.5: a few hundred sizes beyond Δ*, so c is measured.
        std::mt19937_64 rng(3);
        auto v = DiscreteSampler(1.8, 1, 100, 1.5).draw(20000, rng);
        const json fit = analyse_distribution(v, {}, 1, opt)["fit"];
        INFO(fit.dump());
        CHECK(fit["reliable"] == true);
        CHECK(fit["shape_at_bound"] == false);
        CHECK(fit["profile_drop"] == 1.92);
        const double lo = fit["exponent_profile_ci95"][0].get<double>(), hi = fit["exponent_profile_ci95"][1].get<double>();
        CHECK(lo < 1.8);
        CHECK(1.8 < hi);
        // Profile half-width ≈ 1.96 σ; the bootstrap σ agrees within a factor 2.
        CHECK((hi - lo) / (2 * 1.96) == Approx(fit["exponent_err"].get<double>()).epsilon(0.5));
    }
    SECTION("a hard edge (c = 12, beyond the box's 5): the shape is marked at its bound, τ stands") {
        std::mt19937_64 rng(5);
        auto v = DiscreteSampler(1.6, 1, 300, 12).draw(8000, rng);
        const json fit = analyse_distribution(v, {}, 1, opt)["fit"];
        INFO(fit.dump());
        CHECK(fit["shape_at_bound"] == true);
        CHECK(fit["reliable"] == true);
        CHECK(fit["exponent_profile_ci95"][0].get<double>() < 1.6);
        CHECK(1.6 < fit["exponent_profile_ci95"][1].get<double>());
    }
    SECTION("a cutoff less than a decade above xmin: no power-law regime, flagged") {
        std::mt19937_64 rng(8);
        auto v = DiscreteSampler(1.2, 1, 4, 1.0).draw(8000, rng);
        const json j = analyse_distribution(v, {}, 1, opt);
        const json& fit = j["fit"];
        INFO(fit.dump());
        REQUIRE(fit["cutoff"].get<double>() < 10 * fit["xmin"].get<double>());
        CHECK(fit["reliable"] == false);
        CHECK(has_reason(fit, "no power-law regime"));
    }
}

TEST_CASE("a shape at the lower bound of its box makes the fit unreliable, with the reason", "[analysis][cutoff][fits]") {
    // The rule on a fit as the optimiser reports it: c at 0.1 (lower bound), cutoff inside the
    // range well above xmin, a tail of 1000 values over three decades.
    std::mt19937_64 rng(2);
    SortedSample s(DiscreteSampler(2.0, 1, 0, 1).draw(1000, rng), true);
    const TailCells cells = make_tail_cells(s, 1);
    PowerLawFit pl;
    pl.xmin = 1, pl.n = 1000, pl.alpha = 2;
    CutoffFit fit;
    fit.model = {1.9, std::log(50.0), 0.1};
    REQUIRE(cells.max_x > 50);
    CHECK(unreliable_reasons(pl, cells, fit).empty());
    fit.at_bound.push_back({"shape", false, 0.1});
    const json lower = unreliable_reasons(pl, cells, fit);
    REQUIRE(lower.size() == 1);
    CHECK(lower[0].get<std::string>().find("lower bound of its search box") != std::string::npos);
    // The same at the upper bound (c = 5) is marked by at_bound only.
    fit.model.shape = 5;
    fit.at_bound = {{"shape", true, 5.0}};
    CHECK(unreliable_reasons(pl, cells, fit).empty());
}
