// The finite-size-scaling collapse against catalogues drawn with a known cutoff scaling:
// sizes from Δ^−τ exp(−Δ/(c·N^D)), τ = 1.8, D = 0.9, at N = 2000, 5000, 10000, 20000.
#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/finite_size_scaling.hpp"
#include "scaling_catalogues.hpp"

using namespace rockdem::analysis;
using rockdem::analysis::test::ScalingTruth;

namespace {
std::vector<ScalingRun> planted_runs(const ScalingTruth& truth, std::size_t runs_per_n, std::size_t bursts, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<ScalingRun> runs;
    int64_t id = 1;
    for (int64_t n : {2000, 5000, 10000, 20000}) {
        for (std::size_t r = 0; r < runs_per_n; ++r) {
            ScalingRun run;
            run.run_id = id++;
            run.group_n = n;
            run.particles = static_cast<double>(n) * (1 + 0.01 * static_cast<double>(r));  // actual N varies a little
            run.pre_sizes = rockdem::analysis::test::draw_sizes(truth, run.particles, bursts, rng);
            run.bursts = static_cast<int64_t>(bursts) + 10;
            run.post_bursts = 10;
            for (double s : run.pre_sizes) run.breaks += static_cast<int64_t>(s);
            run.post_breaks = run.breaks / 9;
            run.breaks += run.post_breaks;
            run.onset_strain = 0.001;
            run.peak_strain = 0.006;
            run.peak_stress = 0.02;
            runs.push_back(std::move(run));
        }
    }
    return runs;
}
}  // namespace

TEST_CASE("the collapse of planted catalogues recovers tau and D within its bootstrap error", "[analysis][scaling]") {
    const ScalingTruth truth;  // τ = 1.8, D = 0.9, cutoffs 47 … 371
    const auto runs = planted_runs(truth, 4, 2500, 21);
    const auto out = finite_size_scaling(runs, {.bootstrap = 40});
    INFO(out.dump(1).substr(0, 600));
    const double tau = out["tau"], tau_err = out["tau_err"], d = out["D"], d_err = out["D_err"];
    CHECK(out["bootstrap_unit"] == "run");
    CHECK(out["bootstrap_used"].get<int>() >= 35);
    // The errors are informative (a collapse that does not see the cutoff could not give these) …
    CHECK(tau_err > 0);
    CHECK(tau_err < 0.05);
    CHECK(d_err > 0);
    CHECK(d_err < 0.3);
    // … and the truth lies within three of them. τ carries a known bias of ≈ +0.03 here: the
    // densities are normalised, and Z_N = Σ Δ^−τ e^{−Δ/Δ*} grows by 13 % from Δ* = 47 to 371
    // (Z ≈ ζ(τ) − Δ*^{1−τ} Γ(2−τ)/(τ−1)), a vertical shift between the N the collapse form does
    // not have (ten catalogues: τ = 1.830 ± 0.026 between them, D = 0.91 ± 0.14).
    CHECK(std::abs(tau - truth.tau) < 3 * tau_err + 0.03);
    CHECK(std::abs(d - truth.d) < 3 * d_err);
    // Curves that agree within their counting noise: Q of order one at the optimum, far larger
    // away from it (D = 0.3 misplaces the cutoffs of the four N; most points lie in the power-law
    // part, where any D collapses, so the rise is a factor of two, not more).
    const double q = out["quality"];
    CHECK(q < 3);
    REQUIRE(out["groups"].size() == 4);
    std::vector<CollapseCurve> curves;
    for (const auto& g : out["groups"]) {
        CollapseCurve c;
        c.n = g["particles"];
        for (const auto& p : g["collapse"]) {
            c.log_size.push_back(std::log(p["size"].get<double>()));
            c.log_p.push_back(std::log(p["p"].get<double>()));
            c.count.push_back(p["count"].get<double>());
        }
        curves.push_back(c);
    }
    CHECK(collapse_quality(curves, tau, d) == Approx(q).epsilon(1e-9));
    CHECK(collapse_quality(curves, tau, 0.3) > 2 * q);
    CHECK(collapse_quality(curves, 2.3, d) > 5 * q);

    // Per N: counts, shares, the pure power law from xmin 2, 3, 5 and the paper's form.
    const auto& g0 = out["groups"][0];
    CHECK(g0["n"] == 2000);
    CHECK(g0["runs"].size() == 4);
    CHECK(g0["bursts"]["mean"] == 2510);
    CHECK(g0["pre_bursts"]["mean"] == 2500);
    CHECK(g0["post_burst_share"].get<double>() == Approx(10.0 / 2510));
    CHECK(g0["peak_strain"]["mean"] == Approx(0.006));
    REQUIRE(g0["power_law"].size() == 3);
    CHECK(g0["power_law"][2]["xmin"] == 5);
    CHECK(g0["fit"]["exponent"].is_number());
    // The paper's form's cutoffs follow the planted c·N^D.
    CHECK(out["cutoff_vs_n"]["points"] == 4);
    CHECK(out["cutoff_vs_n"]["exponent"].get<double>() == Approx(truth.d).margin(0.15));
    // The burst counts were planted flat in N.
    CHECK(out["burst_count_vs_n"]["pre"]["exponent"].get<double>() == Approx(0).margin(1e-9));
    // The rescaled points: x = Δ / N^D, y = Δ^τ p.
    const auto& p = out["groups"][3]["collapse"][0];
    CHECK(p["x"].get<double>() == Approx(p["size"].get<double>() / std::pow(out["groups"][3]["particles"].get<double>(), d)));
    CHECK(p["y"].get<double>() == Approx(std::pow(p["size"].get<double>(), tau) * p["p"].get<double>()));
}

TEST_CASE("a scaling of one N group, or of a group without sizes, is refused with a clear error", "[analysis][scaling]") {
    const ScalingTruth truth;
    auto runs = planted_runs(truth, 2, 500, 3);
    std::vector<ScalingRun> one_n(runs.begin(), runs.begin() + 2);
    try {
        finite_size_scaling(one_n, {.bootstrap = 0});
        FAIL("a single N group was accepted");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("at least two different N") != std::string::npos);
    }
    CHECK_THROWS_AS(finite_size_scaling(std::span<const ScalingRun>{}, {}), std::invalid_argument);
    runs[0].pre_sizes.assign(500, 1.0);  // only Δ = 1 below xmin = 2 in one group
    runs[1].pre_sizes.assign(500, 1.0);
    try {
        finite_size_scaling(runs, {.bootstrap = 0});
        FAIL("a group without sizes ≥ xmin was accepted");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("N = 2000") != std::string::npos);
    }
}

TEST_CASE("with one run per N the bootstrap draws bursts instead of runs", "[analysis][scaling]") {
    const ScalingTruth truth;
    const auto runs = planted_runs(truth, 1, 8000, 8);
    const auto out = finite_size_scaling(runs, {.bootstrap = 20});
    CHECK(out["bootstrap_unit"] == "burst");
    CHECK(out["tau_err"].get<double>() > 0);
    CHECK(std::abs(out["tau"].get<double>() - truth.tau) < 4 * out["tau_err"].get<double>());
}
