// `rockdem collect` through the real binary on real SQLite files: runs made in one store are
// copied into another with their events, and read back there as they were.
#include <catch2/catch.hpp>

#include "scratch_dir.hpp"

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {
using Scratch = rockdem::test::ScratchDir;

// `bursts` bursts of 1, 2, 3, ... breaks (cycling to 4), 0.1 apart inside a burst and 5 apart between.
void write_catalogue(const std::string& path, int bursts) {
    std::ofstream f(path);
    f << "t,x,y,z,energy\n";
    double t = 0;
    for (int b = 0; b < bursts; ++b) {
        for (int k = 0; k <= b % 4; ++k) f << (t += 0.1) << "," << b << "," << k << ",0," << 1 + k << "\n";
        t += 5;
    }
}
}  // namespace

TEST_CASE("rockdem collect copies finished runs into another store, where their bursts read as in the source",
          "[cli][collect]") {
    Scratch s;
    write_catalogue(s / "a.csv", 40);
    write_catalogue(s / "b.csv", 7);
    REQUIRE(s.run("import a.csv --tc 1 --db source.sqlite").code == 0);
    REQUIRE(s.run("import b.csv --tc 1 --db source.sqlite").code == 0);
    REQUIRE(s.run("import b.csv --tc 1 --db main.sqlite").code == 0);  // main already holds run 1

    const auto c = s.run("collect source.sqlite --run 2,1 --db main.sqlite");
    INFO(c.err);
    REQUIRE(c.code == 0);
    CHECK(c.out == "2\n3\n");  // the new ids, in the order asked
    CHECK(c.err.find("run 1 of source.sqlite -> run 3: 100 events") != std::string::npos);

    const auto there = s.run("bursts --run 3 --db main.sqlite");
    const auto here = s.run("bursts --run 1 --db source.sqlite");
    REQUIRE(there.code == 0);
    CHECK(there.out == here.out);
    CHECK(there.out.find("\"size\":4") != std::string::npos);

    // Collecting again copies nothing and names the same runs.
    const auto again = s.run("collect source.sqlite --run 1 --db main.sqlite");
    REQUIRE(again.code == 0);
    CHECK(again.out == "3\n");
    CHECK(again.err.find("collected before") != std::string::npos);
}

TEST_CASE("rockdem collect refuses a missing source or run with exit 2 and copies nothing", "[cli][collect]") {
    Scratch s;
    write_catalogue(s / "a.csv", 5);
    REQUIRE(s.run("import a.csv --tc 1 --db source.sqlite").code == 0);
    const auto none = s.run("collect nowhere.sqlite --run 1 --db main.sqlite");
    CHECK(none.code == 2);
    CHECK(none.err.find("nowhere.sqlite") != std::string::npos);
    const auto unknown = s.run("collect source.sqlite --run 1,9 --db main.sqlite");
    CHECK(unknown.code == 2);
    CHECK(unknown.err.find("no run 9") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(s / "main.sqlite"));  // checked before anything was opened
    CHECK(s.run("collect source.sqlite --db main.sqlite").code == 2);  // --run is required
    const auto itself = s.run("collect source.sqlite --run 1 --db source.sqlite");
    CHECK(itself.code == 2);
    CHECK(itself.err.find("same store") != std::string::npos);
    { std::ofstream(s / "text.sqlite") << "not a store\n"; }
    const auto text = s.run("collect text.sqlite --run 1 --db main.sqlite");
    CHECK(text.code == 2);
    CHECK(text.err.find("SOURCE") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(s / "main.sqlite"));
}
