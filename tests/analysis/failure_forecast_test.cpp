// The failure forecast method on event times whose inverse rate falls linearly to zero at a
// known failure time: exact on the deterministic series, within its stated error on Poisson
// draws, forecasts replayed from the past only, and the naive parabola of the stress curve.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "analysis/failure_forecast.hpp"
#include "precursor_catalogues.hpp"

using namespace rockdem::analysis;

TEST_CASE("the inverse rate of the deterministic series is linear and forecasts its failure time exactly", "[analysis][ffm]") {
    std::mt19937_64 rng(31);
    const auto t = test::draw_failure_times(1000, 0.002, 990, rng, true);
    const auto pts = inverse_rates(t, {}, 20);
    REQUIRE(pts.size() > 20);
    CHECK(std::isnan(pts[0].inverse_rate * pts[0].inverse_energy_rate));
    const auto f = forecast_failure(std::span(pts).first(5));
    REQUIRE(f);
    CHECK(f->failure == Approx(1000).epsilon(1e-9));
    CHECK(f->failure_err < 1e-6);
    CHECK(f->x_now == pts[4].x_last);
    for (const auto& r : replay_forecasts(pts, 1000, 4)) {
        REQUIRE(r.error);
        CHECK(std::abs(*r.error) < 1e-6);
        CHECK(r.lead == Approx(1000 - r.x_now));
    }
}

TEST_CASE("forecasts of Poisson draws fall within their stated errors", "[analysis][ffm]") {
    std::mt19937_64 rng(32);
    int within2 = 0, made = 0;
    const int trials = 60;
    for (int k = 0; k < trials; ++k) {
        const auto t = test::draw_failure_times(1000, 0.002, 999, rng);
        const auto pts = inverse_rates(t, {}, 20);
        // The forecast made from the ten points known when 80 % of the time has passed.
        std::size_t j = 0;
        while (j + 1 < pts.size() && pts[j + 1].x_last < 800) ++j;
        REQUIRE(j >= 9);
        const auto f = forecast_failure(std::span(pts).subspan(j - 9, 10));
        if (!f) continue;
        ++made;
        within2 += std::abs(f->failure - 1000) <= 2 * f->failure_err;
    }
    INFO(within2 << " of " << made);
    CHECK(made >= 0.9 * trials);   // a noisy fit may rise: no zero ahead, no forecast
    CHECK(within2 >= 0.8 * made);
}

TEST_CASE("replayed forecasts use only the past and sharpen towards failure", "[analysis][ffm]") {
    std::mt19937_64 rng(33);
    const auto t = test::draw_failure_times(1000, 0.001, 999.9, rng);
    const auto pts = inverse_rates(t, std::vector<double>(t.size(), 2.0), 20);
    CHECK(pts[3].inverse_energy_rate == Approx(pts[3].inverse_rate / 2));
    const auto replay = replay_forecasts(pts, 1000, 10);
    REQUIRE(replay.size() + 9 == pts.size());
    double early = 0, late = 0;
    int ne = 0, nl = 0;
    for (const auto& r : replay) {
        if (!r.error) continue;
        if (r.lead > 300) early += std::abs(*r.error), ++ne;
        if (r.lead < 50) late += std::abs(*r.error), ++nl;
    }
    REQUIRE(ne > 3);
    REQUIRE(nl > 3);
    CHECK(late / nl < early / ne);
    // A forecast depends on nothing after its moment: changing the later points leaves it.
    auto changed = pts;
    for (std::size_t k = 30; k < changed.size(); ++k) changed[k].inverse_rate *= 5;
    const auto replay2 = replay_forecasts(changed, 1000, 10);
    for (std::size_t k = 0; k + 9 < 30 && k < replay.size(); ++k)
        if (replay[k].forecast) CHECK(replay2[k].forecast->failure == replay[k].forecast->failure);
    // A rising inverse rate forecasts nothing.
    std::vector<InverseRatePoint> rising;
    for (int k = 0; k < 5; ++k) rising.push_back({double(k), double(k), double(k), 1.0 + k, NAN});
    CHECK_FALSE(forecast_failure(rising));
    CHECK_THROWS_AS(inverse_rates(std::vector<double>{2, 1}, {}, 1), std::invalid_argument);
}

TEST_CASE("the naive forecast is the vertex of a parabola through the stress curve", "[analysis][ffm]") {
    std::vector<CurveRow> curve;
    for (int k = 0; k <= 150; ++k) {
        const double e = k / 100.0;
        curve.push_back({k, e, 1 - (e - 2) * (e - 2)});
    }
    const auto f = naive_peak_forecast(curve, 0.5, 1.5);
    REQUIRE(f);
    CHECK(*f == Approx(2.0).epsilon(1e-9));
    // A straight, rising curve has no maximum ahead; a falling one's vertex lies far behind.
    std::vector<CurveRow> line;
    for (int k = 0; k < 10; ++k) line.push_back({k, k * 0.1, 1.0 + k});
    CHECK_FALSE(naive_peak_forecast(line, 0, 1));
    std::vector<CurveRow> falling;
    for (int k = 100; k <= 150; ++k) falling.push_back({k, k / 100.0, 1 - (k / 100.0) * (k / 100.0)});
    CHECK_FALSE(naive_peak_forecast(falling, 1.0, 1.5));   // vertex at 0, a whole span behind
    CHECK(naive_peak_forecast(falling, 0.4, 1.5));         // vertex at 0, within a span of the data
}

TEST_CASE("the reliable lead is where the forecast enters its tolerance for good", "[analysis][ffm]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // Leads in any order; errors within 0.1 from lead 0.3 on towards failure, one miss at 0.4,
    // a moment without a forecast (NaN) at 0.2 that does not break the span.
    const std::vector<LeadError> f{{0.5, 0.02}, {0.05, 0.01}, {0.3, -0.09}, {0.4, 0.15}, {0.2, nan}, {0.1, 0.05}};
    CHECK(reliable_lead(f, 0.1) == Approx(0.3));
    CHECK(reliable_lead(f, 0.2) == Approx(0.5));     // every forecast within 0.2
    CHECK(reliable_lead(f, 0.06) == Approx(0.1));    // −0.09 at 0.3 misses
    CHECK(reliable_lead(f, 0.001) == Approx(0.0));   // the latest forecast already misses
    CHECK_FALSE(reliable_lead(std::vector<LeadError>{{0.1, nan}}, 0.1).has_value());
}
