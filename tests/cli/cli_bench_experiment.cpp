// `rockdem bench --experiment` through the built binary: a quick run of the tests/data sample
// prints its strain bands as JSON (steps and held steps adding up to the run's, contiguous
// edges), and the options that belong to one form only are refused with exit 2 naming them.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <string>

#include "shell_command.hpp"

namespace {
rockdem::test::ShellResult run(const std::string& args, const char* stderr_to = "2>&1") {
    return rockdem::test::run_shell(std::string(ROCKDEM_BINARY) + " " + args + " " + stderr_to);
}
const std::string kSample = std::string("--file ") + ROCKDEM_TEST_DATA_DIR + "/sample_2000.txt --beams-file " +
                            ROCKDEM_TEST_DATA_DIR + "/bonds_2000.txt";
}  // namespace

TEST_CASE("rockdem bench --experiment prints strain bands that add up to the run", "[cli][bench]") {
    const auto r = run("bench --experiment " + kSample + " --max-strain 4e-6 --band 1e-6 --json", "2>/dev/null");
    REQUIRE(r.code == 0);
    const auto out = nlohmann::json::parse(r.out);
    CHECK(out["particles"] == 1920);
    CHECK(out["stop_reason"] == "max_strain");
    CHECK(out["hold_steps"].get<int64_t>() > 0);  // the preset's adiabatic driving
    const auto& bands = out["bands"];
    REQUIRE(bands.size() == 4);
    int64_t steps = 0, held = 0;
    for (std::size_t k = 0; k < bands.size(); ++k) {
        INFO("band " << k);
        if (k > 0) CHECK(bands[k]["strain_begin"] == bands[k - 1]["strain_end"]);
        CHECK(bands[k]["strain_end"].get<double>() >= 1e-6 * static_cast<double>(k + 1) * (1 - 1e-12));
        steps += bands[k]["steps"].get<int64_t>();
        held += bands[k]["held_steps"].get<int64_t>();
    }
    CHECK(steps == out["steps"].get<int64_t>());
    CHECK(held == out["held_steps"].get<int64_t>());
    CHECK(out["stages"]["beams"].get<double>() > 0);
}

TEST_CASE("rockdem bench refuses the options of the other form with exit 2, naming them", "[cli][bench]") {
    const auto band = run("bench --band 0.001 " + kSample);
    CHECK(band.code == 2);
    CHECK(band.out.find("--band") != std::string::npos);
    const auto steps = run("bench --experiment --steps 10 " + kSample);
    CHECK(steps.code == 2);
    CHECK(steps.out.find("--steps") != std::string::npos);
    const auto zero = run("bench --experiment --band 0 " + kSample);
    CHECK(zero.code == 2);
    CHECK(zero.out.find("--band") != std::string::npos);
}
