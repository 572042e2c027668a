// The assembled `precursors` answer on a planted run: Gutenberg–Richter magnitudes with b = 1
// before and 1.5 after the peak, event times whose inverse rate falls linearly to zero at the
// peak, and a parabolic stress curve.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numeric>
#include <random>

#include "analysis/precursors.hpp"
#include "precursor_catalogues.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using nlohmann::json;

namespace {
constexpr double kFailureStep = 1e6, kStrainPerStep = 1e-8;

// b before the peak as a function of t / t_f (default flat at 1), b after it, and the run's id.
RunBursts planted_run(std::mt19937_64& rng, const std::function<double(double)>& b_pre = {}, double b_post = 1.5,
                      int64_t run_id = 7) {
    RunBursts run;
    run.run_id = run_id;
    run.tc = 1;
    run.peak = Peak{static_cast<int64_t>(kFailureStep), kFailureStep * kStrainPerStep, 1.0};
    const auto times = test::draw_failure_times(kFailureStep, 1.0 / 3000, 0.9995 * kFailureStep, rng);
    // Continuous magnitudes from −0.05: the bins of 0.1 are complete from the one at 0.
    std::vector<double> pre_m;
    if (b_pre) {
        for (double t : times) pre_m.push_back(test::draw_magnitudes(1, b_pre(t / kFailureStep), -0.05, 0.0, rng)[0]);
    } else {
        pre_m = test::draw_magnitudes(times.size(), 1.0, -0.05, 0.0, rng);
    }
    const auto post_m = test::draw_magnitudes(3000, b_post, -0.05, 0.0, rng);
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

TEST_CASE("over several runs the precursors answer reports each run's b and its spread across the runs", "[analysis][precursors]") {
    // Three runs with b = 0.8, 1.0, 1.2 before the peak and b + 0.5 after it: across the runs
    // b_pre has mean 1.0 and sd 0.2, b_post − b_pre is 0.5 in every run.
    std::mt19937_64 rng(43);
    const double planted[] = {0.8, 1.0, 1.2};
    std::vector<RunBursts> bursts;
    for (int k = 0; k < 3; ++k)
        bursts.push_back(planted_run(rng, [b = planted[k]](double) { return b; }, planted[k] + 0.5, 10 + k));
    std::vector<PrecursorRun> runs;
    for (const auto& b : bursts) runs.push_back({&b, parabola_curve()});
    const auto a = compute_precursors(runs);
    const auto& sm = a["samples"];
    REQUIRE(sm["runs"].size() == 3);
    const auto& ac = sm["across"];
    INFO(ac["b_pre"].dump() << "\n" << ac["b_change"].dump());
    double var_sum = 0;
    for (int k = 0; k < 3; ++k) {
        const auto& r = sm["runs"][k];
        CHECK(r["run"] == 10 + k);
        CHECK(std::abs(r["b_pre"]["b"].get<double>() - planted[k]) < 3 * r["b_pre"]["b_err"].get<double>());
        CHECK(std::abs(r["b_post"]["b"].get<double>() - planted[k] - 0.5) < 3 * r["b_post"]["b_err"].get<double>());
        CHECK(std::abs(r["b_change"].get<double>() - 0.5) < 3 * r["b_change_err"].get<double>());
        var_sum += std::pow(r["b_pre"]["b_err"].get<double>(), 2);
        // b is flat before the peak: the relative slope is within 3σ of 0, and every b bin with
        // an estimate is within 3σ of the run's b.
        CHECK(std::abs(r["b_slope"]["slope"].get<double>()) < 3 * r["b_slope"]["slope_err"].get<double>());
        for (const auto& bin : r["b_bins"])
            if (!bin["b"].is_null() && bin["lo"].get<double>() < 1)
                CHECK(std::abs(bin["b"].get<double>() - planted[k]) < 3 * bin["b_err"].get<double>());
    }
    const double mean_err = std::sqrt(var_sum) / 3;   // the error of a mean of three estimates
    CHECK(ac["b_pre"]["runs"] == 3);
    CHECK(std::abs(ac["b_pre"]["mean"].get<double>() - 1.0) < 3 * mean_err);
    CHECK(std::abs(ac["b_pre"]["sd"].get<double>() - 0.2) < 0.03);   // the planted sd; the estimates' own scatter is ≈ 0.01
    CHECK(std::abs(ac["b_pre"]["min"].get<double>() - 0.8) < 0.03);
    CHECK(std::abs(ac["b_pre"]["max"].get<double>() - 1.2) < 0.04);
    CHECK(std::abs(ac["b_pre"]["median"].get<double>() - 1.0) < 0.03);
    CHECK(std::abs(ac["b_post"]["mean"].get<double>() - 1.5) < 0.05);
    CHECK(std::abs(ac["b_change"]["mean"].get<double>() - 0.5) < 0.05);
    CHECK(ac["b_change"]["sd"].get<double>() < 0.06);   // paired: the planted change is the same in every run
    CHECK(ac["b_slope"]["significant"] == 0);
    // The pooled bin holds every run's bursts; its b is that of the mixture (between 0.8 and 1.2).
    const auto& bin = ac["b_bins"][1];   // 0.5 ≤ ε/ε_c < 0.7
    CHECK(bin["lo"].get<double>() == Approx(0.5));
    CHECK(bin["n"].get<int64_t>() == sm["runs"][0]["b_bins"][1]["n"].get<int64_t>() + sm["runs"][1]["b_bins"][1]["n"].get<int64_t>() +
                                       sm["runs"][2]["b_bins"][1]["n"].get<int64_t>());
    CHECK(bin["b"]["runs"] == 3);
    CHECK(std::abs(bin["b"]["sd"].get<double>() - 0.2) < 0.06);
    // Omori p across the runs is the spread of the runs' own fits.
    for (const char* kind : {"aftershocks_pre", "foreshocks", "before_peak"}) {
        std::vector<double> p;
        for (const auto& r : sm["runs"])
            if (!r["omori"][kind].is_null() && !r["omori"][kind]["p_at_bound"].get<bool>()) p.push_back(r["omori"][kind]["p"]);
        INFO(kind);
        REQUIRE(ac["omori"][kind]["p"]["runs"].get<std::size_t>() == p.size());
        REQUIRE(!p.empty());
        CHECK(ac["omori"][kind]["p"]["mean"].get<double>() == Approx(std::accumulate(p.begin(), p.end(), 0.0) / static_cast<double>(p.size())));
    }
    // The aftershocks of the post-peak main events are cut apart from the pre-peak ones: the
    // two pooled stacks hold every aftershock sequence between them.
    const auto& om = a["omori"];
    CHECK(om["aftershocks_pre"]["sequences"].get<int64_t>() + om["aftershocks_post"]["sequences"].get<int64_t>() ==
          om["aftershocks"]["sequences"].get<int64_t>());
    CHECK(om["aftershocks_post"]["sequences"].get<int64_t>() > 0);
    // The forecast: every run's FFM within 1 % of ε_c at leads under 2 %; on the exact
    // parabola the naive forecast is better wherever both are made; the across-run mean of the
    // per-run medians is the by_lead figure.
    const auto& close = ac["forecast"]["by_lead"][0];
    CHECK(close["ffm"]["runs"] == 3);
    CHECK(close["ffm"]["max"].get<double>() < 0.01);
    CHECK(close["ffm"]["mean"].get<double>() == Approx(a["forecast"]["by_lead"][0]["ffm_abs_rel_error"].get<double>()));
    const auto& mid = ac["forecast"]["by_lead"][2];
    CHECK(mid["compared"] == 3);
    CHECK(mid["ffm_better"] == 0);
    // Exact wherever it is made, the naive forecast on the parabola stays within 2 % of ε_c from
    // its earliest forecasts on (lead > 0.5) in every run; the FFM, on Poisson events, only in
    // the last per cent or less; so the naive one is earlier in all three.
    const auto& within = ac["forecast"]["reliable_lead"][0];
    INFO(ac["forecast"]["reliable_lead"].dump());
    CHECK(within["tolerance"].get<double>() == Approx(0.02));
    CHECK(within["ffm"]["runs"] == 3);
    CHECK(within["naive"]["min"].get<double>() > 0.5);
    CHECK(within["ffm"]["max"].get<double>() < 0.02);
    CHECK(within["compared"] == 3);
    CHECK(within["ffm_earlier"] == 0);
    // The summaries carry the spread.
    CHECK(precursors_text(a).find("b pre 1") != std::string::npos);
    CHECK(precursors_markdown(a).find("| b post − b pre |") != std::string::npos);
}

TEST_CASE("b against the strain relative to the peak follows a planted fall towards failure", "[analysis][precursors]") {
    // b = 1.6 − 0.6 ε/ε_c before the peak in two runs: the windows' slope on the relative axis
    // is −0.6, and the b of each ε/ε_c bin is the planted b there.
    std::mt19937_64 rng(44);
    const auto planted = [](double x) { return 1.6 - 0.6 * x; };
    std::vector<RunBursts> bursts;
    for (int k = 0; k < 2; ++k) bursts.push_back(planted_run(rng, planted, 1.5, 20 + k));
    std::vector<PrecursorRun> runs;
    for (const auto& b : bursts) runs.push_back({&b, {}});
    const auto a = compute_precursors(runs);
    const auto& sm = a["samples"];
    for (const auto& r : sm["runs"]) {
        INFO(r["b_slope"].dump());
        CHECK(std::abs(r["b_slope"]["slope"].get<double>() + 0.6) < 3 * r["b_slope"]["slope_err"].get<double>());
        CHECK(r["b_slope"]["slope"].get<double>() + 2 * r["b_slope"]["slope_err"].get<double>() < 0);
        // 0.98 ≤ ε/ε_c < 1: b within 1.0–1.012.
        const auto& last = r["b_bins"][6];
        REQUIRE(last["lo"].get<double>() == Approx(0.98));
        CHECK(std::abs(last["b"].get<double>() - 1.006) < 3 * last["b_err"].get<double>() + 0.006);
        // 0.8 ≤ ε/ε_c < 0.9: b within 1.06–1.12.
        const auto& mid = r["b_bins"][3];
        CHECK(std::abs(mid["b"].get<double>() - 1.09) < 3 * mid["b_err"].get<double>() + 0.03);
        CHECK(last["b"].get<double>() < mid["b"].get<double>());
    }
    CHECK(sm["across"]["b_slope"]["negative"] == 2);
    CHECK(sm["across"]["b_slope"]["significant"] == 2);
    const auto& pooled = sm["across"]["b_bins"][6]["pooled"];
    CHECK(std::abs(pooled["b"].get<double>() - 1.006) < 3 * pooled["b_err"].get<double>() + 0.006);
    // The open bin past the peak holds the post-peak bursts (b = 1.5).
    const auto& post = sm["across"]["b_bins"][7];
    CHECK(post["hi"].is_null());
    CHECK(std::abs(post["pooled"]["b"].get<double>() - 1.5) < 3 * post["pooled"]["b_err"].get<double>());
}
