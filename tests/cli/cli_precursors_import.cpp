// `rockdem precursors` through the real binary on an imported laboratory catalogue (time is
// the lab's): Gutenberg–Richter magnitudes with b = 1, an event rate 1/(A (t_f − t)) that
// diverges at t_f, and the largest event at failure; and the options it refuses.
#include <catch2/catch.hpp>

#include "scratch_dir.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

namespace {
using Scratch = rockdem::test::ScratchDir;
constexpr double kFailure = 1000;   // s

// Times t_i = t_f (1 − e^{−A s_i}), s_i unit Poisson arrivals (inverse rate A (t_f − t)), up to
// 99.9 % of t_f; m exponential with b = 1 above 0, E = 10^{1.5 m}; the last event, at failure,
// the largest.
void write_lab_catalogue(const std::string& path) {
    std::ofstream f(path);
    f.precision(12);
    f << "t,x,y,z,energy\n";
    std::mt19937_64 rng(5);
    std::exponential_distribution<double> arrival(1.0), magnitude(std::log(10.0));
    std::uniform_real_distribution<double> u(0, 1);
    double s = 0;
    while (true) {
        s += arrival(rng);
        const double t = kFailure * -std::expm1(-s / 2000);
        if (t > 0.999 * kFailure) break;
        f << t << "," << u(rng) << "," << u(rng) << "," << u(rng) << "," << std::pow(10.0, 1.5 * magnitude(rng)) << "\n";
    }
    f << kFailure << ",0.5,0.5,0.5,1e12\n";
}
}  // namespace

TEST_CASE("rockdem precursors reads b and forecasts failure on an imported lab catalogue", "[cli][import][precursors]") {
    Scratch s;
    write_lab_catalogue(s / "lab.csv");
    REQUIRE(s.run("import lab.csv --tc 1e-6 --db lab.sqlite --time-unit s").code == 0);
    auto r = s.run("precursors --run 1 --db lab.sqlite");
    REQUIRE(r.code == 0);
    const auto a = nlohmann::json::parse(r.out);
    INFO(a["b"].dump() << a["completeness"].dump());
    CHECK(a["runs"] == nlohmann::json::array({1}));
    CHECK(a["b"]["pre"].is_null());   // no curve: no peak, one phase
    const auto& b = a["b"]["all"];
    CHECK(std::abs(b["b"].get<double>() - 1.0) < 3 * b["b_err"].get<double>());
    CHECK(a["b_windows"]["runs"][0]["trend_axis"] == "time");
    const auto& f = a["forecast"];
    CHECK(f["axis"] == "time");
    CHECK(f["runs"][0]["actual_source"] == "largest_burst");
    CHECK(f["runs"][0]["actual"].get<double>() == Approx(kFailure));
    INFO(f["by_lead"].dump());
    const auto& close = f["by_lead"][0];      // within 2 % of failure (lab time)
    REQUIRE(close["ffm_made"].get<int>() > 3);
    CHECK(close["ffm_abs_rel_error"].get<double>() < 0.005);
    CHECK(close["naive_made"] == 0);          // no stress curve in a catalogue
    CHECK(f["by_lead"][5]["ffm_abs_rel_error"].get<double>() > close["ffm_abs_rel_error"].get<double>());
    // The forecasts made in the last 2 % of the time, each with its error.
    int late = 0;
    for (const auto& x : f["runs"][0]["forecasts"])
        if (x["lead"].get<double>() < 20 && !x["failure"].is_null()) {
            ++late;
            CHECK(x["failure_err"].get<double>() > 0);
        }
    CHECK(late > 3);

    auto text = s.run("precursors --run 1 --db lab.sqlite --format text");
    REQUIRE(text.code == 0);
    CHECK(text.out.find("b all: ") != std::string::npos);
    CHECK(text.out.find("failure forecast on time") != std::string::npos);
    auto md = s.run("precursors --run 1 --db lab.sqlite --format markdown --failure 1000");
    REQUIRE(md.code == 0);
    CHECK(md.out.find("| lead (fraction of the failure point) |") != std::string::npos);

    for (auto [args, option] : {std::pair{"--b-window 3", "--b-window"}, std::pair{"--axis energy", "--axis"},
                                std::pair{"--axis strain", "--axis"}, std::pair{"--format xml", "--format"},
                                std::pair{"--main-size 3 --main-magnitude 2", "--main-size"},
                                std::pair{"--fit-points 2", "--fit-points"}, std::pair{"--omori-window 0", "--omori-window"}}) {
        auto bad = s.run(std::string("precursors --run 1 --db lab.sqlite ") + args);
        INFO(args << ": " << bad.err);
        CHECK(bad.code == 2);
        CHECK(bad.err.find(option) != std::string::npos);
    }
    auto unknown = s.run("precursors --run 9 --db lab.sqlite");
    CHECK(unknown.code == 2);
}
