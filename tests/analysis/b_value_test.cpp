// Gutenberg–Richter b-values on synthetic catalogues with a known b: the Aki–Utsu estimate with
// the binning correction and its Shi–Bolt error, the completeness magnitude under a detection
// ramp, and b in windows along a catalogue whose b falls.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "analysis/b_value.hpp"
#include "precursor_catalogues.hpp"

using namespace rockdem::analysis;

TEST_CASE("magnitudes follow m = 2/3 log10 E plus the offset", "[analysis][bvalue]") {
    CHECK(magnitude_from_energy(1000.0) == Approx(2.0));
    CHECK(magnitude_from_energy(1e-3, 1.0) == Approx(-1.0));
    CHECK(std::isnan(magnitude_from_energy(0.0)));
    CHECK(bin_magnitude(1.2499, 0.1) == Approx(1.2));
    CHECK(bin_magnitude(-0.26, 0.1) == Approx(-0.3));
}

TEST_CASE("Aki-Utsu b of binned exponential magnitudes is recovered only with the binning correction", "[analysis][bvalue]") {
    std::mt19937_64 rng(11);
    const auto m = test::draw_magnitudes(20000, 1.0, 1.0, 0.1, rng);
    const auto b = aki_utsu_b(m, 1.0, 0.1);
    INFO("b = " << b.b << " ± " << b.b_err);
    CHECK(b.n == 20000);
    CHECK(std::abs(b.b - 1.0) < 3 * b.b_err);
    CHECK(b.b_err == Approx(b.b / std::sqrt(20000.0)).epsilon(0.05));  // Shi–Bolt ≈ b/√n for exponential m
    // Without Utsu's −bin/2 the estimate is 13 % high: far outside the stated error.
    const double uncorrected = 0.4342944819 / (b.mean - 1.0);
    CHECK(std::abs(uncorrected - 1.0) > 10 * b.b_err);
    // Continuous magnitudes need no correction.
    const auto mc = test::draw_magnitudes(20000, 1.4, 0.0, 0.0, rng);
    const auto bc = aki_utsu_b(mc, 0.0, 0.0);
    CHECK(std::abs(bc.b - 1.4) < 3 * bc.b_err);
}

TEST_CASE("the Shi-Bolt error covers b at its nominal rate over many small catalogues", "[analysis][bvalue]") {
    std::mt19937_64 rng(12);
    int inside = 0;
    const int trials = 200;
    for (int k = 0; k < trials; ++k) {
        const auto b = aki_utsu_b(test::draw_magnitudes(300, 1.2, 0.5, 0.1, rng), 0.5, 0.1);
        inside += std::abs(b.b - 1.2) <= b.b_err;
    }
    // 68.3 % expected; ±3σ of a binomial of 200 is ±10 %.
    CHECK(inside >= 0.58 * trials);
    CHECK(inside <= 0.79 * trials);
}

TEST_CASE("the completeness magnitude under a detection ramp gives back b, the lowest bin does not", "[analysis][bvalue]") {
    std::mt19937_64 rng(13);
    // b = 1.2 from m = 0.5, detected with probability Φ((m − 1.5)/0.12).
    const auto m = test::draw_magnitudes(30000, 1.2, 0.5, 0.1, rng, 1.5, 0.12);
    const auto c = completeness_magnitude(m, 0.1);
    INFO("maxc " << c.mc_maxc << " mc " << c.mc);
    CHECK(c.mc_maxc >= 1.5 - 1e-9);
    CHECK(c.mc_maxc <= 1.7 + 1e-9);
    CHECK(c.mc == Approx(c.mc_maxc + 0.2));
    const auto b = aki_utsu_b(m, c.mc, 0.1);
    INFO("b at Mc = " << b.b << " ± " << b.b_err);
    CHECK(std::abs(b.b - 1.2) < 3 * b.b_err);
    REQUIRE(c.gft_r);
    CHECK(*c.gft_r > 95);
    REQUIRE(c.mc_gft95);
    CHECK(*c.mc_gft95 >= c.mc_maxc - 1e-9);
    // Below the ramp the same estimator is far off.
    const auto low = aki_utsu_b(m, 1.2, 0.1);
    CHECK(std::abs(low.b - 1.2) > 5 * low.b_err);
    CHECK(*gft_residual(m, 1.2, 0.1) < *c.gft_r);
    // Complete catalogue: maximum curvature is the first bin.
    const auto complete = completeness_magnitude(test::draw_magnitudes(5000, 1.0, 0.3, 0.1, rng), 0.1, 0.0);
    CHECK(complete.mc_maxc == Approx(0.3));
}

TEST_CASE("b in windows of consecutive events follows a b that falls with strain", "[analysis][bvalue]") {
    std::mt19937_64 rng(14);
    std::uniform_real_distribution<double> u(0, 1);
    // b(ε) = 1.5 − 0.7 ε over ε ∈ [0, 1], 40 000 events equally spaced in strain.
    std::vector<MagnitudeEvent> ev;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
        const double eps = (i + 0.5) / n;
        const double b = 1.5 - 0.7 * eps;
        const double m = 0.0 - 0.05 - std::log(1 - u(rng)) / (b * std::log(10.0));
        ev.push_back({100.0 * i, eps, bin_magnitude(m, 0.1)});
    }
    const auto w = b_windows(ev, 0.0, 0.1, 1000, 1000);
    REQUIRE(w.size() == 40);
    CHECK(w.front().b.b > 1.35);
    CHECK(w.back().b.b < 0.95);
    CHECK(w[3].strain_mean == Approx(0.0875).epsilon(0.01));
    const auto t = b_trend(w, false);
    REQUIRE(t);
    INFO("slope " << t->slope << " ± " << t->slope_err);
    CHECK(std::abs(t->slope + 0.7) < 3 * t->slope_err + 0.02);  // window b is biased by ≈ b/n
    const auto tt = b_trend(w, true);
    REQUIRE(tt);
    CHECK(tt->slope == Approx(t->slope / (100.0 * n)).epsilon(0.01));
    // Overlapping windows (step half the window); a remainder is dropped at the start, not the end.
    CHECK(b_windows(ev, 0.0, 0.1, 1000, 500).size() == 79);
    const auto shifted = b_windows(std::span(ev).subspan(300), 0.0, 0.1, 1000, 1000);
    REQUIRE(shifted.size() == 39);
    CHECK(shifted.back().last == 40000 - 300 - 1);
    CHECK(shifted.front().first == 700);
    CHECK_THROWS_AS(b_windows(ev, 0.0, 0.1, 1, 1), std::invalid_argument);
}

TEST_CASE("b in bins of strain gives each bin's planted b and refuses bins without enough bursts", "[analysis][bvalue]") {
    // Three bins of x with b = 1.5, 1.0 and 0.7 (continuous magnitudes from 0: no binning
    // correction to approximate); the last bin is open and holds 15 bursts only.
    std::mt19937_64 rng(13);
    std::vector<double> x, m;
    auto add = [&](double x0, double x1, std::size_t n, double b) {
        const auto mm = test::draw_magnitudes(n, b, 0.0, 0.0, rng);
        for (std::size_t i = 0; i < n; ++i) {
            x.push_back(x0 + (x1 - x0) * (static_cast<double>(i) + 0.5) / static_cast<double>(n));
            m.push_back(mm[i]);
        }
    };
    add(0.0, 0.5, 8000, 1.5);
    add(0.5, 1.0, 8000, 1.0);
    add(1.0, 2.0, 15, 0.7);
    x.push_back(-0.1), m.push_back(3.0);   // below the first edge: in no bin
    const double edges[] = {0.0, 0.5, 1.0, std::numeric_limits<double>::infinity()};
    const auto bins = b_in_bins(x, m, edges, 0.0, 0.0, 20);
    REQUIRE(bins.size() == 3);
    CHECK(bins[0].b.n == 8000);
    CHECK(std::abs(bins[0].b.b - 1.5) < 3 * bins[0].b.b_err);
    CHECK(std::abs(bins[1].b.b - 1.0) < 3 * bins[1].b.b_err);
    CHECK(bins[1].lo == 0.5);
    CHECK(bins[2].b.n == 15);
    CHECK(std::isnan(bins[2].b.b));
    CHECK(std::isinf(bins[2].hi));
    // With a lower minimum the 15 bursts give an estimate.
    CHECK(std::isfinite(b_in_bins(x, m, edges, 0.0, 0.0, 10)[2].b.b));
    const double bad[] = {0.0, 0.0, 1.0};
    CHECK_THROWS_AS(b_in_bins(x, m, bad, 0.0, 0.0, 20), std::invalid_argument);
}
