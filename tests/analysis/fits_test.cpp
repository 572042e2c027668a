// Optimiser, normalisers and maximum-likelihood fits against closed forms and samples whose
// truth is known.
#include <catch2/catch.hpp>

#include <cmath>
#include <unsupported/Eigen/SpecialFunctions>

#include "analysis/cutoff_power_law.hpp"
#include "analysis/nelder_mead.hpp"
#include "analysis/power_law.hpp"
#include "synthetic.hpp"

using namespace rockdem::analysis;
using rockdem::analysis::test::DiscreteSampler;
using rockdem::analysis::test::draw_continuous;

TEST_CASE("Nelder–Mead finds the Rosenbrock minimum and a shifted quadratic's", "[analysis][optimiser]") {
    auto rosen = [](const Eigen::VectorXd& p) { return 100 * std::pow(p[1] - p[0] * p[0], 2) + std::pow(1 - p[0], 2); };
    Eigen::VectorXd x0(2);
    x0 << -1.2, 1.0;
    NelderMeadOptions o;
    o.f_tolerance = 1e-14;
    o.x_tolerance = 1e-9;
    auto r = nelder_mead(rosen, x0, o);
    CHECK(r.converged);
    CHECK(r.x[0] == Approx(1).margin(1e-5));
    CHECK(r.x[1] == Approx(1).margin(1e-5));
    auto quad = [](const Eigen::VectorXd& p) { return std::pow(p[0] - 3, 2) + 2 * std::pow(p[1] + 1, 2) + std::pow(p[2], 2); };
    auto q = nelder_mead(quad, Eigen::VectorXd::Zero(3), o);
    CHECK(q.x[0] == Approx(3).margin(1e-5));
    CHECK(q.x[1] == Approx(-1).margin(1e-5));
    CHECK(q.x[2] == Approx(0).margin(1e-5));
}

TEST_CASE("continuous normaliser matches closed forms", "[analysis][normaliser]") {
    // c = 1, a < 1: Z = x*^{1−a} Γ(1−a, xmin/x*).
    for (double a : {-0.5, 0.3, 0.8}) {
        for (double xs : {0.5, 10.0, 1e4}) {
            double xmin = 1.0;
            double s = 1 - a;
            double exact = std::log(xs) * s + std::lgamma(s) + std::log(Eigen::numext::igammac(s, xmin / xs));
            CHECK(cutoff_log_normaliser({a, std::log(xs), 1.0}, xmin, false) == Approx(exact).epsilon(1e-10));
        }
    }
    // a = 0, c = 2: Z = x* √π/2 erfc(xmin/x*).
    for (double xs : {0.3, 3.0, 300.0}) {
        double exact = std::log(xs * std::sqrt(M_PI) / 2 * std::erfc(2.0 / xs));
        CHECK(cutoff_log_normaliser({0.0, std::log(xs), 2.0}, 2.0, false) == Approx(exact).epsilon(1e-10));
    }
    // No effective cutoff: Z → xmin^{1−a}/(a−1).
    CHECK(cutoff_log_normaliser({2.5, std::log(1e30), 1.0}, 3.0, false) ==
          Approx(std::log(std::pow(3.0, -1.5) / 1.5)).epsilon(1e-10));
    // c = 5 (steep cutoff), a = 2: compare with a brute-force midpoint sum in ln x.
    {
        double a = 2, xs = 50, c = 5, xmin = 1, sum = 0, h = 1e-5;
        for (double u = 0.5 * h; u < std::log(xs) + 2; u += h) sum += std::exp((1 - a) * u - std::pow(std::exp(u) / xs, c)) * h;
        CHECK(cutoff_log_normaliser({a, std::log(xs), c}, xmin, false) == Approx(std::log(sum)).epsilon(1e-8));
    }
}

TEST_CASE("discrete normaliser matches the Hurwitz zeta and brute-force sums", "[analysis][normaliser]") {
    for (double a : {1.5, 2.22, 3.5})
        for (double xmin : {1.0, 4.0, 30.0})
            CHECK(cutoff_log_normaliser({a, std::log(1e40), 1.0}, xmin, true) ==
                  Approx(std::log(hurwitz_zeta(a, xmin))).margin(1e-9));
    for (double c : {0.5, 1.0, 1.5, 3.0}) {
        double a = 2.22, xs = 120, sum = 0;
        for (int x = 2; x < 3'000'000; ++x) sum += std::pow(x, -a) * std::exp(-std::pow(x / xs, c));
        CHECK(cutoff_log_normaliser({a, std::log(xs), c}, 2.0, true) == Approx(std::log(sum)).epsilon(1e-9));
    }
}

// Tolerances below are 4σ of the estimator for the stated n, so a correct estimator fails
// with probability < 1e-4 per check; the seeds are fixed, so the tests are deterministic.
TEST_CASE("pure power law: α recovered for continuous and integer samples", "[analysis][powerlaw]") {
    std::mt19937_64 rng(2024);
    const std::size_t n = 20000;
    SECTION("continuous, α = 2.02, xmin = 1: |α̂ − α| ≤ 4σ = 0.029") {
        SortedSample s(draw_continuous(n, 2.02, 1.0, 0, 1, rng), false);
        auto f = fit_power_law(s, 1.0);
        CHECK(f.sigma == Approx(1.02 / std::sqrt(n)).epsilon(0.02));
        CHECK(std::abs(f.alpha - 2.02) <= 4 * 1.02 / std::sqrt(n));
    }
    SECTION("integer, α = 2.5, xmin = 1: |α̂ − α| ≤ 0.04 (4 × the Fisher σ 0.0097)") {
        DiscreteSampler d(2.5, 1, 0, 1);
        SortedSample s(d.draw(n, rng), true);
        auto f = fit_power_law(s, 1.0);
        CHECK(std::abs(f.alpha - 2.5) <= 0.04);
        CHECK(f.D < 0.015);
    }
}

TEST_CASE("KS choice of xmin finds where the power law starts", "[analysis][powerlaw]") {
    // 10000 points uniform on [1, 10) below a Pareto tail of 10000 points (α = 2.5) from 10.
    std::mt19937_64 rng(7);
    auto v = draw_continuous(10000, 2.5, 10.0, 0, 1, rng);
    std::uniform_real_distribution<double> body(1, 10);
    for (int k = 0; k < 10000; ++k) v.push_back(body(rng));
    SortedSample s(v, false);
    auto scan = scan_xmin(s);
    // KS resolves the start only to the scatter of D between neighbouring candidates.
    CHECK(scan.best.xmin >= 8.5);
    CHECK(scan.best.xmin <= 13);
    CHECK(std::abs(scan.best.alpha - 2.5) <= 0.08);
    CHECK(scan.candidates.size() >= 50);
    CHECK(scan.candidates.front().xmin < scan.candidates.back().xmin);
}

TEST_CASE("seed form: exponents recovered for integer sizes and continuous energies", "[analysis][cutoff]") {
    std::mt19937_64 rng(99);
    SECTION("integer sizes, τ = 2.22, Δ* = 1200, c = 1.5, n = 20000: |τ̂ − τ| ≤ 0.05") {
        DiscreteSampler d(2.22, 1, 1200, 1.5);
        SortedSample s(d.draw(20000, rng), true);
        auto fit = fit_cutoff_power_law(make_tail_cells(s, 1.0));
        CHECK(fit.converged);
        CHECK(std::abs(fit.model.exponent - 2.22) <= 0.05);
    }
    SECTION("integer sizes with a resolved cutoff, τ = 1.8, Δ* = 100, c = 1.5, n = 20000") {
        DiscreteSampler d(1.8, 1, 100, 1.5);
        SortedSample s(d.draw(20000, rng), true);
        auto fit = fit_cutoff_power_law(make_tail_cells(s, 1.0));
        CHECK(std::abs(fit.model.exponent - 1.8) <= 0.04);
        CHECK(std::exp(fit.model.log_cutoff) == Approx(100).epsilon(0.35));
        CHECK(fit.model.shape == Approx(1.5).epsilon(0.35));
        CHECK_FALSE(fit.cutoff_at_bound);
    }
    SECTION("continuous energies, α = 2.02, E* = 1e3, c = 1, n = 20000 (grouped cells): |α̂ − α| ≤ 0.05") {
        auto v = draw_continuous(20000, 2.02, 1.0, 1e3, 1.0, rng);
        SortedSample s(v, false);
        auto cells = make_tail_cells(s, 1.0, 1024);
        CHECK(cells.log_x.size() <= 1024);
        auto fit = fit_cutoff_power_law(cells);
        CHECK(std::abs(fit.model.exponent - 2.02) <= 0.05);
        // Grouping changes the likelihood by far less than its statistical resolution (~1).
        auto exact = fit_cutoff_power_law(make_tail_cells(s, 1.0, 1 << 20));
        CHECK(std::abs(exact.model.exponent - fit.model.exponent) < 0.002);
        auto trunc = fit_cutoff_power_law(cells, {.free_shape = false});
        CHECK(trunc.model.shape == 1.0);
        CHECK(std::abs(trunc.model.exponent - 2.02) <= 0.04);
        CHECK(std::exp(trunc.model.log_cutoff) == Approx(1e3).epsilon(0.5));
    }
}
