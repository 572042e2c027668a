// The log-normal alternative (docs/model.md §8.2): its normaliser against brute-force sums, its ML
// fit against the truth, and the likelihood-ratio tests against the power-law forms on samples
// whose family is known; plus the per-fit flag of parameters that ended at a bound.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "analysis/cutoff_power_law.hpp"
#include "analysis/distribution_fit.hpp"
#include "analysis/log_normal.hpp"
#include "synthetic.hpp"

using namespace rockdem::analysis;
using nlohmann::json;
using rockdem::analysis::test::DiscreteSampler;
using rockdem::analysis::test::draw_continuous;
using rockdem::analysis::test::draw_discrete_log_normal;
using rockdem::analysis::test::draw_log_normal;

namespace {
const json& comparison(const json& q, const std::string& a, const std::string& b) {
    for (const auto& c : q["comparisons"])
        if (c["a"] == a && c["b"] == b) return c;
    FAIL("no comparison " << a << " vs " << b);
    static json none;
    return none;
}
// fixed_xmin: the tail must hold every value, so xmin is the sample's smallest (the truth's
// support starts there); otherwise the KS choice.
json analyse(const std::vector<double>& v, bool discrete, bool fixed_xmin = false) {
    DistributionOptions o;
    o.discrete = discrete;
    o.bootstrap = 0;
    if (fixed_xmin) o.scan.min_tail = static_cast<int64_t>(v.size());
    return analyse_distribution(v, {}, 1, o);
}
bool has_hit(const json& fit, const std::string& parameter, const std::string& bound) {
    for (const auto& h : fit["at_bound"])
        if (h["parameter"] == parameter && h["bound"] == bound) return true;
    return false;
}
}  // namespace

TEST_CASE("ln(½ erfc z) is continuous across the switch to the asymptotic series", "[analysis][lognormal]") {
    for (double z : {-3.0, 0.0, 1.0, 5.0, 19.99, 20.01, 25.0})
        CHECK(log_half_erfc(z) == Approx(std::log(0.5 * std::erfc(z))).epsilon(1e-11));
    // Far beyond double's erfc: the leading terms −z² − ln(2z√π) (the series adds −1/(2z²)).
    CHECK(log_half_erfc(1000.0) == Approx(-1e6 - std::log(2000 * std::sqrt(M_PI))).margin(1e-6));
}

TEST_CASE("log-normal normaliser: continuous closed form and integer sums by brute force", "[analysis][lognormal]") {
    // Continuous: ∫_xmin^∞ (1/x) e^{−(ln x − μ)²/2σ²} dx by the trapezoid rule in u = ln x.
    for (auto [mu, sigma, xmin] : {std::tuple{1.0, 1.0, 1.0}, std::tuple{3.0, 0.5, 2.0}, std::tuple{-40.0, 6.0, 1.0}}) {
        const LogNormalModel m{mu, sigma};
        double sum = 0;
        const double h = 1e-3, u0 = std::log(xmin);
        for (int k = 0; k < 200000; ++k) {
            const double u = u0 + k * h, d = u - mu;
            sum += (k == 0 ? 0.5 : 1.0) * std::exp(-d * d / (2 * sigma * sigma)) * h;
        }
        INFO("mu " << mu << " sigma " << sigma);
        CHECK(log_normal_log_normaliser(m, xmin, false) == Approx(std::log(sum)).epsilon(1e-6));
    }
    // Integers: the explicit sum to 10^6 (the rest is < 1e-12 of it here).
    for (auto [mu, sigma, xmin] : {std::tuple{1.0, 1.0, 1}, std::tuple{2.5, 1.2, 5}, std::tuple{0.0, 0.7, 3}}) {
        const LogNormalModel m{mu, sigma};
        double sum = 0;
        for (int k = xmin; k < 1000000; ++k) {
            const double u = std::log(k), d = u - mu;
            sum += std::exp(-u - d * d / (2 * sigma * sigma));
        }
        INFO("mu " << mu << " sigma " << sigma << " xmin " << xmin);
        CHECK(log_normal_log_normaliser(m, xmin, true) == Approx(std::log(sum)).epsilon(1e-9));
    }
}

TEST_CASE("log-normal ML fit recovers μ and σ of truncated samples", "[analysis][lognormal]") {
    std::mt19937_64 rng(5);
    SECTION("continuous, μ = 1, σ = 1, xmin = 1, n = 20000 (grouped cells)") {
        SortedSample s(draw_log_normal(20000, 1.0, 1.0, 1.0, rng), false);
        auto fit = fit_log_normal(make_tail_cells(s, 1.0));
        CHECK(fit.model.mu == Approx(1.0).margin(0.05));
        CHECK(fit.model.sigma == Approx(1.0).margin(0.04));
        CHECK(fit.at_bound.empty());
    }
    SECTION("integers, μ = 2, σ = 1, xmin = 1, n = 20000") {
        SortedSample s(draw_discrete_log_normal(20000, 2.0, 1.0, 1, rng), true);
        auto fit = fit_log_normal(make_tail_cells(s, 1.0));
        CHECK(fit.model.mu == Approx(2.0).margin(0.05));
        CHECK(fit.model.sigma == Approx(1.0).margin(0.04));
    }
}

TEST_CASE("likelihood ratio against the log-normal picks the true family", "[analysis][lognormal][ratio]") {
    // xmin held at the support's start (1) for the log-normal truths: above a KS-chosen xmin a
    // log-normal's far tail looks like a power law and the test is then rightly inconclusive
    // (R ≈ 0, p ≈ 0.3 for μ = 2, σ = 1.5, n = 20000: 500–2300 points above xmin ≈ 50–160).
    std::mt19937_64 rng(11);
    SECTION("truth log-normal (μ = 2, σ = 1.5, continuous, n = 2000): R(power law, lognormal) < 0, p < 0.01") {
        auto q = analyse(draw_log_normal(2000, 2.0, 1.5, 1.0, rng), false, true);
        const auto& c = comparison(q, "power_law", "lognormal");
        CHECK(c["nested"] == false);
        CHECK(c["R"].get<double>() < 0);
        CHECK(c["p"].get<double>() < 0.01);
        const auto& t = comparison(q, "truncated_power_law", "lognormal");
        CHECK(t["R"].get<double>() < 0);
        CHECK(t["p"].get<double>() < 0.01);
        CHECK(q["lognormal"]["mu"].get<double>() == Approx(2.0).margin(0.15));
    }
    SECTION("truth log-normal on integers (μ = 2, σ = 1, n = 2000): R(power law, lognormal) < 0, p < 0.01") {
        auto q = analyse(draw_discrete_log_normal(2000, 2.0, 1.0, 1, rng), true, true);
        const auto& c = comparison(q, "power_law", "lognormal");
        CHECK(c["R"].get<double>() < 0);
        CHECK(c["p"].get<double>() < 0.01);
        CHECK(comparison(q, "truncated_power_law", "lognormal")["R"].get<double>() < 0);
    }
    SECTION("truth the paper's form (τ = 1.8, Δ* = 100, c = 1.5, integers, n = 20000, KS xmin): R(stretched, lognormal) > 0, p < 0.01") {
        DiscreteSampler d(1.8, 1, 100, 1.5);
        auto q = analyse(d.draw(20000, rng), true);
        const auto& c = comparison(q, "stretched_cutoff", "lognormal");
        CHECK(c["R"].get<double>() > 0);
        CHECK(c["p"].get<double>() < 0.01);
    }
    SECTION("truth a pure power law (α = 2.5, continuous, n = 20000): the log-normal is not preferred") {
        // The log-normal contains the power law as its limit σ → ∞, so it can tie but must not
        // win significantly: R_normalized > −2 (one-sided 2.3 %).
        auto q = analyse(draw_continuous(20000, 2.5, 1.0, 0, 1, rng), false, true);
        const auto& c = comparison(q, "power_law", "lognormal");
        CHECK(c["R_normalized"].get<double>() > -2);
        CHECK(c["p"].get<double>() > 0.05);
    }
}

TEST_CASE("a fitted parameter at its optimiser bound is flagged per fit", "[analysis][bounds]") {
    std::mt19937_64 rng(3);
    SECTION("a tail bending upwards (power laws α = 2.5 and 1.8 mixed 4:1): x*, c and σ at their upper bounds") {
        // A pure power law puts the MLE of 1/x* on its boundary 0 only about half of the time
        // (the nested model's boundary); a tail heavier than any power law does so always. The
        // paper's form then has the cutoff at its bound or, equivalently, a hard edge c = 5 beyond
        // the data; the truncated form (c = 1) has only x*; the log-normal needs σ² < 0.
        auto v = draw_continuous(4000, 2.5, 1.0, 0, 1, rng);
        auto w = draw_continuous(1000, 1.8, 1.0, 0, 1, rng);
        v.insert(v.end(), w.begin(), w.end());
        auto q = analyse(v, false, true);
        CHECK((has_hit(q["fit"], "cutoff", "upper") || has_hit(q["fit"], "shape", "upper")));
        CHECK(q["fit"]["shape_at_bound"] == has_hit(q["fit"], "shape", "upper"));
        CHECK(has_hit(q["truncated_power_law"], "cutoff", "upper"));
        CHECK(q["truncated_power_law"]["cutoff_at_bound"] == true);
        CHECK(has_hit(q["lognormal"], "sigma", "upper"));
        // The limit reported is the bound itself: max_x · e^7 for x*.
        double max_x = *std::max_element(v.begin(), v.end());
        CHECK(q["truncated_power_law"]["at_bound"][0]["limit"].get<double>() == Approx(max_x * std::exp(7.0)));
    }
    SECTION("a power law with a hard end at x = 100: the shape c ends at its upper bound 5") {
        auto v = draw_continuous(200000, 1.5, 1.0, 0, 1, rng);
        std::vector<double> cut;
        for (double x : v)
            if (x < 100) cut.push_back(x);
        auto fit = fit_cutoff_power_law(make_tail_cells(SortedSample(cut, false), 1.0));
        REQUIRE(fit.at_bound.size() == 1);
        CHECK(fit.at_bound[0].parameter == "shape");
        CHECK(fit.at_bound[0].upper);
        CHECK(fit.at_bound[0].limit == 5.0);
    }
    SECTION("the paper's form with a resolved cutoff (τ = 1.8, Δ* = 100, c = 1.5): no parameter at a bound") {
        DiscreteSampler d(1.8, 1, 100, 1.5);
        auto q = analyse(d.draw(20000, rng), true);
        CHECK(q["fit"]["at_bound"].empty());
        CHECK(q["fit"]["shape_at_bound"] == false);
        CHECK(q["lognormal"]["at_bound"].empty());
    }
}
