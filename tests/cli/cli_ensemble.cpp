// `rockdem ensemble` through the built binary: a local ensemble run with --wait, whose
// `ensemble stats` pools exactly what `rockdem stats --run a,b` pools; bad input exits 2 with a
// message naming it, and stores nothing.
#include <catch2/catch.hpp>

#include "shell_command.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace {

using Result = rockdem::test::ShellResult;

/// stdout only (stderr to a file), so JSON answers parse.
Result run(const std::string& args, const std::filesystem::path& dir) {
    return rockdem::test::run_shell("cd '" + dir.string() + "' && " + std::string(ROCKDEM_BINARY) + " " + args +
                                    " 2>>stderr.txt");
}

std::string last_stderr(const std::filesystem::path& dir) {
    std::ifstream f(dir / "stderr.txt");
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Dir {
    std::filesystem::path path;
    Dir() {
        std::random_device rd;
        path = std::filesystem::temp_directory_path() / ("rockdem-cli-ens-" + std::to_string(rd()));
        std::filesystem::create_directories(path);
    }
    ~Dir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("rockdem ensemble --wait runs one run per seed and pools them as rockdem stats --run does", "[cli][ensemble]") {
    Dir dir;
    write(dir.path / "members.json", R"({"preset":"literal","sample":{"particles":300},"loading":{"strain_rate_per_step":1e-6},"threads":1})");
    auto made = run("ensemble members.json --seeds 3-4 --wait --db e.sqlite", dir.path);
    INFO(last_stderr(dir.path));
    REQUIRE(made.code == 0);
    CHECK(made.out == "1\n");
    auto shown = nlohmann::json::parse(run("ensemble show 1 --db e.sqlite", dir.path).out);
    REQUIRE(shown["members"].size() == 2);
    std::vector<int64_t> runs;
    for (const auto& m : shown["members"]) {
        CHECK(m["state"] == "succeeded");
        runs.push_back(m["run_id"].get<int64_t>());
    }
    const std::string ids = std::to_string(runs[0]) + "," + std::to_string(runs[1]);
    auto pooled = nlohmann::json::parse(run("stats --run " + ids + " --db e.sqlite", dir.path).out);
    auto ens = nlohmann::json::parse(run("ensemble stats 1 --db e.sqlite", dir.path).out);
    CHECK(ens["pooled"]["phases"] == pooled["phases"]);
    CHECK(ens["runs"] == nlohmann::json(runs));
    auto one = nlohmann::json::parse(run("stats --run " + std::to_string(runs[0]) + " --db e.sqlite", dir.path).out);
    CHECK(ens["members"][0]["exponents"]["all"]["size"]["exponent"] == one["phases"]["all"]["size"]["fit"]["exponent"]);
}

TEST_CASE("rockdem ensemble refuses bad seeds, a seed in the configuration and an unknown executor with exit 2",
          "[cli][ensemble]") {
    Dir dir;
    write(dir.path / "ok.json", R"({"sample":{"particles":300}})");
    write(dir.path / "seeded.json", R"({"seed":3,"sample":{"particles":300}})");
    write(dir.path / "bad.json", R"({"sample":{"particles":-3}})");
    CHECK(run("ensemble ok.json --db e.sqlite", dir.path).code == 2);
    CHECK(last_stderr(dir.path).find("--seeds") != std::string::npos);
    CHECK(run("ensemble ok.json --seeds 5-2 --db e.sqlite", dir.path).code == 2);
    CHECK(last_stderr(dir.path).find("runs backwards") != std::string::npos);
    CHECK(run("ensemble ok.json --seeds 1,x --db e.sqlite", dir.path).code == 2);
    CHECK(run("ensemble seeded.json --seeds 1-2 --db e.sqlite", dir.path).code == 2);
    CHECK(last_stderr(dir.path).find("seed: an ensemble sets each member's seed") != std::string::npos);
    CHECK(run("ensemble bad.json --seeds 1-2 --db e.sqlite", dir.path).code == 2);
    CHECK(last_stderr(dir.path).find("sample.particles") != std::string::npos);
    CHECK(run("ensemble ok.json --seeds 1-2 --executor pbs --db e.sqlite", dir.path).code == 2);
    CHECK(last_stderr(dir.path).find("--executor") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir.path / "e.sqlite"));
    CHECK(run("ensemble status 9 --db e.sqlite", dir.path).code == 2);
}
