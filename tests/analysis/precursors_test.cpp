// The assembled `precursors` answer on a planted run: Gutenberg–Richter magnitudes with b = 1
// before and 1.5 after the peak, event times whose inverse rate falls linearly to zero at the
// peak, and a parabolic stress curve.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "analysis/precursors.hpp"
#include "precursor_catalogues.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using nlohmann::json;

namespace {
constexpr double kFailureStep = 1e6, kStrainPerStep = 1e-8;

RunBursts planted_run(std::mt19937_64& rng) {
    RunBursts run;
    run.run_id = 7;
    run.tc = 1;
    run.peak = Peak{static_cast<int64_t>(kFailureStep), kFailureStep * kStrainPerStep, 1.0};
    const auto times = test::draw_failure_times(kFailureStep, 1.0 / 3000, 0.9995 * kFailureStep, rng);
    // Continuous magnitudes from −0.05: the bins of 0.1 are complete from the one at 0.
    const auto pre_m = test::draw_magnitudes(times.size(), 1.0, -0.05, 0.0, rng);
    const auto post_m = test::draw_magnitudes(3000, 1.5, -0.05, 0.0, rng);
    auto add = [&](double t, double m, BurstPhase phase) {
        Burst b;
        b.index = static_cast<int64_t>(run.bursts.size());
        b.first_t = b.last_t = t;
        b.size = 1;
        b.energy = std::pow(10.0, 1.5 * m);
        b.strain = t * kStrainPerStep;
        b.phase = phase;
        run.bursts.push_back(b);
    };
    for (std::size_t i = 0; i < times.size(); ++i) add(times[i], pre_m[i], BurstPhase::pre);
    for (std::size_t i = 0; i < post_m.size(); ++i) add(kFailureStep + 50.0 * (i + 1), post_m[i], BurstPhase::post);
    return run;
}

std::vector<CurveRow> parabola_curve() {
    std::vector<CurveRow> curve;
    for (int64_t s = 0; s <= 1'200'000; s += 1000) {
        const double e = s * kStrainPerStep, u = (e - 0.01) / 0.01;
        curve.push_back({s, e, 1 - u * u});
    }
    return curve;
}
}  // namespace

TEST_CASE("the precursors answer recovers b before and after the peak and forecasts the planted failure", "[analysis][precursors]") {
    std::mt19937_64 rng(41);
    const auto run = planted_run(rng);
    std::vector<PrecursorRun> runs{{&run, parabola_curve()}};
    const auto a = compute_precursors(runs);
    INFO(a["b"].dump() << "\n" << a["completeness"].dump());
    const auto& c = a["completeness"];
    CHECK(c["mc_maxc"].get<double>() == Approx(0.0).margin(1e-9));
    CHECK(c["mc"].get<double>() == Approx(0.2));
    for (auto [phase, b] : {std::pair{"pre", 1.0}, std::pair{"post", 1.5}}) {
        const auto& x = a["b"][phase];
        CHECK(std::abs(x["b"].get<double>() - b) < 3 * x["b_err"].get<double>());
    }
    // Windows of 100 bursts (a quarter of the run's ≈ 14 000 above Mc, capped), cut within each
    // phase; b is flat before the peak.
    const auto& w = a["b_windows"]["runs"][0];
    CHECK(w["window"] == 100);
    CHECK(a["b_windows"]["window"].is_null());
    CHECK(w["windows"].size() > 80);
    CHECK(w["trend_axis"] == "strain");
    CHECK(std::abs(w["trend"]["slope"].get<double>()) < 3 * w["trend"]["slope_err"].get<double>());
    // The forecast on the strain axis: failure at ε_c = 0.01.
    const auto& f = a["forecast"];
    CHECK(f["axis"] == "strain");
    CHECK(f["runs"][0]["actual"].get<double>() == Approx(0.01));
    CHECK(f["runs"][0]["actual_source"] == "peak");
    const auto& close = f["by_lead"][0];
    INFO(f["by_lead"].dump());
    REQUIRE(close["ffm_made"].get<int>() > 3);
    CHECK(close["ffm_abs_rel_error"].get<double>() < 0.01);
    // Within 2 % of ε_c the fitted span holds fewer than 3 curve rows: no naive forecast there;
    // further out the curve is an exact parabola and the naive forecast exact.
    CHECK(close["naive_made"] == 0);
    REQUIRE(f["by_lead"][2]["naive_made"].get<int>() > 3);
    CHECK(f["by_lead"][2]["naive_abs_rel_error"].get<double>() < 1e-6);
    const auto& far = f["by_lead"][4];
    CHECK(far["ffm_abs_rel_error"].get<double>() > close["ffm_abs_rel_error"].get<double>());
    // Main events m ≥ Mc + 1.5, one sequence each (none is empty: the rate never stops). There
    // is no triggering here, yet the stacked rate decays (p ≈ 0.6): the sequences near failure
    // are short and dense, the early ones long and sparse (README: a changing background rate).
    const auto& om = a["omori"];
    CHECK(om["main"]["magnitude"].get<double>() == Approx(1.7));
    CHECK(om["main_events"].get<int>() > 100);
    CHECK(om["aftershocks"]["sequences"] == om["main_events"]);
    REQUIRE(!om["aftershocks"]["fit"].is_null());
    CHECK(om["aftershocks"]["fit"]["p"].get<double>() < 1.0);
    // The control (as many main events at random) decays alike: the stack's p is no triggering.
    const auto& ctl = om["aftershocks_control"];
    CHECK(ctl["sequences"] == om["main_events"]);
    REQUIRE(!ctl["fit"].is_null());
    INFO("p " << om["aftershocks"]["fit"]["p"] << " ± " << om["aftershocks"]["fit"]["p_err"] << ", control " << ctl["fit"]["p"]
              << " ± " << ctl["fit"]["p_err"]);
    const double dp = om["aftershocks"]["fit"]["p"].get<double>() - ctl["fit"]["p"].get<double>();
    CHECK(std::abs(dp) < 3 * std::hypot(om["aftershocks"]["fit"]["p_err"].get<double>(), ctl["fit"]["p_err"].get<double>()));
    REQUIRE(!om["before_peak"].is_null());
    CHECK(om["before_peak"]["rate"].size() > 3);
    // The summaries name what they show.
    const auto text = precursors_text(a);
    CHECK(text.find("b pre: ") != std::string::npos);
    CHECK(precursors_markdown(a).find("| aftershocks |") != std::string::npos);
}

TEST_CASE("the precursors answer names the option it refuses", "[analysis][precursors]") {
    std::mt19937_64 rng(42);
    const auto run = planted_run(rng);
    std::vector<PrecursorRun> runs{{&run, {}}};
    auto refuses = [&](PrecursorOptions o, const std::string& name) {
        try {
            compute_precursors(runs, o);
            FAIL("accepted " << name);
        } catch (const std::invalid_argument& e) {
            CHECK(std::string(e.what()).rfind(name + ":", 0) == 0);
        }
    };
    PrecursorOptions o;
    o.b_window = 5;
    refuses(o, "b-window");
    o = {};
    o.axis = "energy";
    refuses(o, "axis");
    o = {};
    o.main_size = 3;
    o.main_magnitude = 2;
    refuses(o, "main-size");
    o = {};
    o.fit_points = 2;
    refuses(o, "fit-points");
    // The time axis works on the same run; the failure is then the peak step.
    o = {};
    o.axis = "time";
    const auto a = compute_precursors(runs, o);
    CHECK(a["forecast"]["runs"][0]["actual"].get<double>() == Approx(kFailureStep));
}
