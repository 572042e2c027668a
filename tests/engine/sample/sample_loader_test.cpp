// Loading a sample from files (the N = 2000 peer sample in tests/data/, see its README).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rockdem/prepare.hpp"

using namespace rockdem;
namespace fs = std::filesystem;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
    const fs::path p = fs::temp_directory_path() / ("rockdem_sample_" + name);
    std::ofstream(p) << text;
    return p.string();
}
}  // namespace

TEST_CASE("peer sample N=2000 loads with min R = 1 and its 5.8 bonds per particle", "[engine][sample]") {
    const std::string dir = std::string(ROCKDEM_TEST_DATA_DIR) + "/";
    BeamParams b;
    b.radius_factor = 0.5;
    Sample s = load_sample(dir + "sample_2000.txt", dir + "bonds_2000.txt", b);
    REQUIRE(s.size() == 1920);
    REQUIRE(s.bonds.size() == 5568);
    double r_min = 1e300;
    for (double r : s.radius) r_min = std::min(r_min, r);
    CHECK(r_min == Approx(1.0));
    // Header D = 0.0193770327 m, r_min = 1.0649e-4 m (sample_2000.json): D/r_min.
    CHECK(s.diameter == Approx(0.0193770327 / 0.00010649016373666244).epsilon(1e-6));
    for (const auto& bond : s.bonds) {
        CHECK(bond.rest_length == Approx(norm(s.position[bond.j] - s.position[bond.i])));
        CHECK(bond.radius == Approx(0.5 * std::min(s.radius[bond.i], s.radius[bond.j])));
    }
    measure_sample(s, SampleParams{});
    CHECK(s.figures.mean_contacts == Approx(5.8).epsilon(1e-3));
    // The peer packing's solid fraction 0.6698 is quoted in R_min = 1e-4 m units; porosity is
    // independent of the length unit.
    CHECK(1 - s.figures.porosity == Approx(0.6698056499340354).epsilon(1e-3));
    CHECK(s.figures.method == "file");
}

TEST_CASE("malformed sample files are rejected naming file and line", "[engine][sample]") {
    const std::string good = write_temp("good.txt", "# comment\n0 0 0 0 1\n1 0 0 2 1\n");
    const std::string beams = write_temp("beams.txt", "0 1\n");
    BeamParams b;
    CHECK(load_sample(good, beams, b).bonds.size() == 1);
    const std::string bad = write_temp("bad.txt", "# c\n0 0 0 0 1\n1 0 zero 2 1\n");
    CHECK_THROWS_WITH(load_sample(bad, beams, b), Catch::Contains(bad + ":3:"));
    const std::string neg = write_temp("neg.txt", "0 0 0 0 1\n1 0 0 2 -1\n");
    CHECK_THROWS_WITH(load_sample(neg, beams, b), Catch::Contains(":2:") && Catch::Contains("radius"));
    const std::string unknown = write_temp("unknown.txt", "0 1\n0 7\n");
    CHECK_THROWS_WITH(load_sample(good, unknown, b), Catch::Contains(unknown + ":2:") && Catch::Contains("7"));
    const std::string dup = write_temp("dup.txt", "0 1\n1 0\n");
    CHECK_THROWS_WITH(load_sample(good, dup, b), Catch::Contains(dup + ":2:") && Catch::Contains("duplicate"));
    CHECK_THROWS_WITH(load_sample(good + ".missing", beams, b), Catch::Contains("cannot open"));
}
