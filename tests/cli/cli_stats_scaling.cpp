// `rockdem stats --scaling` through the real binary on a store of simulated runs of three
// particle counts whose pre-peak sizes follow a known cutoff scaling.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "projection/stored_scaling_runs.hpp"
#include "shell_command.hpp"

namespace {
struct Result {
    int code;
    std::string out, err;
};

Result run_in(const std::filesystem::path& dir, const std::string& args) {
    const auto err_file = (dir / "stderr.txt").string();
    const auto r = rockdem::test::run_shell("cd '" + dir.string() + "' && " + ROCKDEM_BINARY + " " + args + " 2>'" + err_file + "'");
    std::ifstream e(err_file);
    return {r.code, r.out, std::string((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>())};
}
}  // namespace

TEST_CASE("stats --scaling collapses runs of several N and refuses a single N", "[cli][stats][scaling]") {
    rockdem::store::test::TempDir dir;
    const auto db = dir / "s.sqlite";
    rockdem::analysis::test::ScalingTruth truth;
    std::mt19937_64 rng(4);
    std::string ids;
    int seed = 1;
    for (int64_t n : {500, 1000, 2000})
        for (int r = 0; r < 2; ++r) {
            const int64_t actual = n + 7 * r;  // the fall packs each seed a little differently
            const auto sizes = rockdem::analysis::test::draw_sizes(truth, static_cast<double>(actual), 1500, rng);
            const auto id = rockdem::analysis::test::store_sized_run(db, actual, n, sizes, 20, seed++);
            ids += (ids.empty() ? "" : ",") + std::to_string(id);
        }
    auto res = run_in(dir.path(), "stats --db s.sqlite --run " + ids + " --scaling --bootstrap 20");
    INFO(res.err);
    REQUIRE(res.code == 0);
    const auto a = nlohmann::json::parse(res.out);
    REQUIRE(a["groups"].size() == 3);
    CHECK(a["groups"][0]["n"] == 500);           // grouped by the configured N …
    CHECK(a["groups"][0]["particles"] == 503.5);  // … scaled by the mean actual N
    CHECK(a["groups"][0]["runs"].size() == 2);
    CHECK(a["groups"][0]["pre_bursts"]["mean"] == 1500);
    CHECK(a["groups"][0]["post_burst_share"].get<double>() == Approx(20.0 / 1520));
    CHECK(a["bootstrap_unit"] == "run");
    CHECK(a["tc"] == 25);
    CHECK(a["rc"].is_null());
    CHECK(std::abs(a["tau"].get<double>() - truth.tau) < 0.25);
    CHECK(std::abs(a["D"].get<double>() - truth.d) < 0.4);

    auto md = run_in(dir.path(), "stats --db s.sqlite --run " + ids + " --scaling --bootstrap 0 --format markdown");
    REQUIRE(md.code == 0);
    CHECK(md.out.find("| N | runs |") != std::string::npos);
    CHECK(md.out.find("τ = ") != std::string::npos);
    CHECK(md.out.find("| 1004 | 2 | 1520 | 1500 |") != std::string::npos);

    auto alone = run_in(dir.path(), "stats --db s.sqlite --run 1,2 --scaling-xmin 3");
    CHECK(alone.code == 2);
    auto one_n = run_in(dir.path(), "stats --db s.sqlite --run 1,2 --scaling");
    CHECK(one_n.code == 2);
    CHECK(one_n.err.find("at least two different N") != std::string::npos);
    CHECK(run_in(dir.path(), "stats --db s.sqlite --run 1,3 --scaling --phase pre").code == 2);
    CHECK(run_in(dir.path(), "stats --db s.sqlite --run 1,3 --scaling --clamped exclude").code == 2);
    CHECK(run_in(dir.path(), "stats --db s.sqlite --run 1,3 --scaling --scaling-xmin 0").code == 2);
}
