// `rockdem import`, `rockdem bursts` and `rockdem stats` through the real binary on a real
// temporary SQLite file: a synthetic catalogue whose bursts are known by construction.
#include <catch2/catch.hpp>

#include "scratch_dir.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <sys/wait.h>

namespace {
using Scratch = rockdem::test::ScratchDir;

// 400 planted bursts: inside one, events 0–0.9 time units apart; between, ≥ 1.5 apart; tc = 1.
// Sizes cycle 1..5 so the catalogue has 1200 events and burst k has size k % 5 + 1.
void write_catalogue(const std::string& path) {
    std::ofstream f(path);
    f << "energy,t,x,y,z\n";  // any column order
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    double t = 0;
    for (int b = 0; b < 400; ++b) {
        for (int k = 0; k <= b % 5; ++k) {
            if (k > 0) t += 0.9 * u(rng);
            f << 1 + u(rng) << "," << t << "," << u(rng) << "," << u(rng) << "," << u(rng) << "\n";
        }
        t += 1.5 + 3 * u(rng);
    }
}
}  // namespace

TEST_CASE("rockdem import stores a catalogue, bursts and stats read it back", "[cli][import][bursts][stats]") {
    Scratch s;
    write_catalogue(s / "ae.csv");
    auto imp = s.run("import ae.csv --tc 1 --db ae.sqlite --time-unit s");
    REQUIRE(imp.code == 0);
    CHECK(imp.out == "1\n");
    CHECK(imp.err.find("1200 events") != std::string::npos);

    auto js = s.run("bursts --run 1 --db ae.sqlite");
    REQUIRE(js.code == 0);
    auto bursts = nlohmann::json::parse(js.out);
    REQUIRE(bursts.size() == 400);
    for (int k = 0; k < 400; ++k) REQUIRE(bursts[k]["size"] == k % 5 + 1);
    CHECK(bursts[0]["wait_before"].is_null());
    CHECK(bursts[399]["wait_after"].is_null());
    CHECK(bursts[0]["phase"].is_null());
    CHECK(bursts[0]["strain"].is_null());

    auto csv = s.run("bursts --run 1 --db ae.sqlite --format csv");
    REQUIRE(csv.code == 0);
    CHECK(csv.out.rfind("index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase,rg,clusters\n", 0) == 0);
    CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') == 401);

    // A larger tc merges bursts: 1.5 + 3u gaps are all < 5.
    auto merged = nlohmann::json::parse(s.run("bursts --run 1 --db ae.sqlite --tc 5").out);
    CHECK(merged.size() == 1);
    CHECK(merged[0]["size"] == 1200);

    auto st = s.run("stats --run 1 --db ae.sqlite --bootstrap 10");
    REQUIRE(st.code == 0);
    auto stats = nlohmann::json::parse(st.out);
    CHECK(stats["tc"] == 1);
    CHECK(stats["phases"]["all"]["bursts"] == 400);
    CHECK(stats["phases"]["all"]["breaks"] == 1200);
    CHECK(stats["phases"]["pre"].is_null());
    CHECK(stats["phases"]["all"]["size"]["discrete"] == true);
    CHECK(stats["phases"]["all"]["size"]["bins"].size() == 5);

    // --phase X answers only X (as GET /runs/ID/stats?phase=X).
    auto only_all = nlohmann::json::parse(s.run("stats --run 1 --db ae.sqlite --phase all --bootstrap 0").out);
    CHECK(only_all["phases"].size() == 1);
    CHECK(only_all["phases"]["all"]["size"]["fit"]["exponent_err"].is_null());  // no bootstrap

    // --format markdown: the exponents table from the same answer (same seed, same numbers).
    auto md = s.run("stats --run 1 --db ae.sqlite --phase all --bootstrap 0 --format markdown");
    REQUIRE(md.code == 0);
    char tau[32];
    std::snprintf(tau, sizeof tau, "%.4g", only_all["phases"]["all"]["size"]["fit"]["exponent"].get<double>());
    // Sizes 1–5 span less than a decade: the fit is flagged unreliable, its number leaves the
    // table's row for the notes under it.
    const auto& size_fit = only_all["phases"]["all"]["size"]["fit"];
    REQUIRE(size_fit["reliable"] == false);
    CHECK(md.out.find("| size exponent τ | — (unreliable fit) | ") != std::string::npos);
    CHECK(md.out.find(std::string("τ = ") + tau + " ±") != std::string::npos);
    CHECK(md.out.find("less than a decade") != std::string::npos);
    CHECK(md.out.find("phase all") != std::string::npos);
    // --clamped exclude: an imported catalogue has no platens, nothing is removed.
    auto ex = nlohmann::json::parse(s.run("stats --run 1 --db ae.sqlite --phase all --bootstrap 0 --clamped exclude").out);
    CHECK(ex["clamped"] == "exclude");
    CHECK(ex["runs"][0]["clamped_excluded"] == 0);
    CHECK(ex["phases"]["all"]["bursts"] == 400);

    // A second import is a second run; the pooled stats bootstrap whole runs.
    REQUIRE(s.run("import ae.csv --tc 1 --db ae.sqlite").out == "2\n");
    auto pooled = nlohmann::json::parse(s.run("stats --run 1,2 --db ae.sqlite --bootstrap 5").out);
    CHECK(pooled["bootstrap_unit"] == "run");
    CHECK(pooled["phases"]["all"]["bursts"] == 800);
}

TEST_CASE("import, bursts and stats reject bad input with exit 2 and say where", "[cli][import][bursts][stats]") {
    Scratch s;
    {
        std::ofstream(s / "bad_header.csv") << "t,x,y,z,energy,amplitude\n1,0,0,0,1\n";
        std::ofstream(s / "bad_value.csv") << "t,x,y,z,energy\n1,0,0,0,1\n2,0,zero,0,1\n";
        std::ofstream(s / "negative.csv") << "t,x,y,z,energy\n1,0,0,0,-1\n";
        std::ofstream(s / "short.csv") << "t,x,y,z,energy\n1,0,0\n";
        std::ofstream(s / "good.csv") << "t,x,y,z,energy\n1,0,0,0,1\n5,0,0,0,2\n";
    }
    auto h = s.run("import bad_header.csv --tc 1 --db x.sqlite");
    CHECK(h.code == 2);
    CHECK(h.err.find("bad_header.csv:1: unknown column 'amplitude'") != std::string::npos);
    auto v = s.run("import bad_value.csv --tc 1 --db x.sqlite");
    CHECK(v.code == 2);
    CHECK(v.err.find("bad_value.csv:3: column 'y': 'zero' is not a finite number") != std::string::npos);
    CHECK(s.run("import negative.csv --tc 1 --db x.sqlite").err.find("negative") != std::string::npos);
    CHECK(s.run("import short.csv --tc 1 --db x.sqlite").code == 2);
    CHECK(s.run("import missing.csv --tc 1 --db x.sqlite").code == 2);
    auto no_tc = s.run("import good.csv --db x.sqlite");
    CHECK(no_tc.code == 2);
    CHECK(no_tc.err.find("--tc") != std::string::npos);
    CHECK(s.run("import good.csv --tc -3 --db x.sqlite").code == 2);
    CHECK_FALSE(std::filesystem::exists(s / "x.sqlite"));  // nothing stored for bad input

    REQUIRE(s.run("import good.csv --tc 1 --db x.sqlite").code == 0);
    auto unknown = s.run("bursts --run 7 --db x.sqlite");
    CHECK(unknown.code == 2);
    CHECK(unknown.err.find("no run with id 7") != std::string::npos);
    CHECK(s.run("bursts --run 1 --db x.sqlite --format xml").code == 2);
    CHECK(s.run("bursts --run one --db x.sqlite").code == 2);
    CHECK(s.run("bursts --run 1 --db absent.sqlite").code == 2);
    CHECK_FALSE(std::filesystem::exists(s / "absent.sqlite"));
    CHECK(s.run("stats --db x.sqlite").code == 2);
    CHECK(s.run("stats --run 1,x --db x.sqlite").code == 2);
    CHECK(s.run("stats --run 1 --db x.sqlite --phase middle").code == 2);
    CHECK(s.run("stats --run 1 --db x.sqlite --format xml").code == 2);
    CHECK(s.run("stats --run 1 --db x.sqlite --clamped maybe").code == 2);
    // Two events give one burst each: too few to fit, but a valid answer.
    auto few = s.run("stats --run 1 --db x.sqlite");
    CHECK(few.code == 0);
    CHECK(nlohmann::json::parse(few.out)["phases"]["all"]["size"]["fit"].is_null());
    for (auto cmd : {"import", "bursts", "stats"}) CHECK(s.run(std::string(cmd) + " --help").code == 0);
}

TEST_CASE("one answer per question on the command line: duplicates, ranges, help and --db kinds", "[cli][stats]") {
    Scratch s;
    std::ofstream(s / "good.csv") << "t,x,y,z,energy\n1,0,0,0,1\n5,0,0,0,2\n";
    REQUIRE(s.run("import good.csv --tc 1 --db x.sqlite").code == 0);
    // A run listed twice would be pooled twice: refused, naming it.
    auto twice = s.run("stats --run 1,1 --db x.sqlite");
    CHECK(twice.code == 2);
    CHECK(twice.err.find("run 1 is listed twice") != std::string::npos);
    // A negative tc is refused in a line a reader can read, not a 301-digit range.
    auto tc = s.run("stats --run 1 --tc -1 --db x.sqlite");
    CHECK(tc.code == 2);
    CHECK(tc.err.find("--tc: -1 must be a number > 0") != std::string::npos);
    CHECK(tc.err.size() < 200);
    auto btc = s.run("bursts --run 1 --tc -1 --db x.sqlite");
    CHECK(btc.code == 2);
    CHECK(btc.err.size() < 200);
    // `rockdem help CMD` is the command's own help, the same text as `rockdem CMD --help`.
    for (auto cmd : {"bursts", "stats", "run", "serve"}) {
        auto help = s.run(std::string("help ") + cmd);
        CHECK(help.code == 0);
        CHECK(help.out == s.run(std::string(cmd) + " --help").out);
        CHECK(help.out.find(std::string("usage: rockdem ") + cmd) == 0);
    }
    CHECK(s.run("help frobnicate").code == 2);
    // A directory where the store should be is bad input (2), like a missing file (2).
    std::filesystem::create_directory(s / "adir");
    for (auto cmd : {"stats --run 1", "bursts --run 1", "export --run 1 --vtk out", "import good.csv --tc 1"}) {
        auto dir = s.run(std::string(cmd) + " --db adir");
        CHECK(dir.code == 2);
        CHECK(dir.err.find("'adir' is a directory") != std::string::npos);
        CHECK(s.run(std::string(cmd) + " --db missing.sqlite").code == (std::string(cmd).rfind("import", 0) == 0 ? 0 : 2));
    }
}

TEST_CASE("bursts and stats --rc link breaks in space: two simultaneous cascades become two bursts", "[cli][bursts][stats]") {
    Scratch s;
    {
        // Two cascades at the same times, 1000 apart; breaks of each 0.5 time units and 2
        // lengths apart. With tc = 1 they are one burst of 40; with --rc 100 two of 20.
        std::ofstream f(s / "two.csv");
        f << "t,x,y,z,energy\n";
        for (int k = 0; k < 20; ++k) f << 0.5 * k << "," << 2 * k << ",0,0,1\n" << 0.5 * k + 0.1 << "," << 1000 + 2 * k << ",0,0,3\n";
    }
    REQUIRE(s.run("import two.csv --tc 1 --db two.sqlite").code == 0);
    auto one = nlohmann::json::parse(s.run("bursts --run 1 --db two.sqlite --link 50").out);
    REQUIRE(one.size() == 1);
    CHECK(one[0]["size"] == 40);
    CHECK(one[0]["clusters"] == 2);
    CHECK(one[0]["rg"].get<double>() == Approx(std::sqrt(500.0 * 500.0 + 4 * (20.0 * 20 - 1) / 12)));
    auto two = nlohmann::json::parse(s.run("bursts --run 1 --db two.sqlite --rc 100").out);
    REQUIRE(two.size() == 2);
    CHECK(two[0]["size"] == 20);
    CHECK(two[0]["energy"] == Approx(20));
    CHECK(two[1]["energy"] == Approx(60));
    CHECK(two[1]["x"] == Approx(1019));
    CHECK(two[0]["clusters"].is_null());  // no --link
    auto csv = s.run("bursts --run 1 --db two.sqlite --rc 100 --link 1 --format csv");
    REQUIRE(csv.code == 0);
    CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') == 3);
    CHECK(csv.out.find(",20\n") != std::string::npos);  // 20 clusters at a link below the spacing

    auto st = nlohmann::json::parse(s.run("stats --run 1 --db two.sqlite --rc 100 --phase all --bootstrap 0").out);
    CHECK(st["rc"] == 100);
    CHECK(st["phases"]["all"]["bursts"] == 2);
    CHECK(st["phases"]["all"]["breaks"] == 40);
    auto plain = nlohmann::json::parse(s.run("stats --run 1 --db two.sqlite --phase all --bootstrap 0").out);
    CHECK(plain["rc"].is_null());
    CHECK(plain["phases"]["all"]["bursts"] == 1);

    for (const std::string bad : {"--rc 0", "--rc -5", "--rc abc", "--link 0"}) {
        auto r = s.run("bursts --run 1 --db two.sqlite " + bad);
        INFO(bad);
        CHECK(r.code == 2);
        CHECK(r.err.find(bad.substr(0, bad.find(' '))) != std::string::npos);
    }
    auto bad_stats = s.run("stats --run 1 --db two.sqlite --rc -1");
    CHECK(bad_stats.code == 2);
    CHECK(bad_stats.err.find("--rc") != std::string::npos);
}
