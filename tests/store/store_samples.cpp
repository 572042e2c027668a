// Sample reuse: a sample stored under its key is found again and loads exactly as saved.
#include <catch2/catch.hpp>

#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("a saved sample is found by its key and loads exactly as saved", "[store][samples]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    const std::string key = R"(seed=7;sample={"particles":50})";
    CHECK_FALSE(store.find_sample(key));
    auto sample = tiny_sample(50);
    auto id = store.save_sample(key, 7, R"({"particles":50})", sample);

    auto found = store.find_sample(key);
    REQUIRE(found);
    CHECK(found->id == id);
    CHECK(found->seed == 7);
    CHECK(found->key == key);
    CHECK(found->config_json == R"({"particles":50})");
    CHECK(found->figures.particles == 50);
    CHECK(found->figures.beams == 49);
    CHECK(found->figures.porosity == sample.figures.porosity);
    CHECK(found->figures.contact_histogram == sample.figures.contact_histogram);
    CHECK(found->figures.radius_bin_edges == sample.figures.radius_bin_edges);
    CHECK(found->figures.method == "geometric");
    CHECK_FALSE(store.find_sample(key + " "));  // the key is compared exactly

    auto loaded = Store::open_readonly(path).load_sample(id);
    REQUIRE(loaded.size() == sample.size());
    for (std::size_t k = 0; k < sample.size(); ++k) {
        CHECK(loaded.position[k].x == sample.position[k].x);
        CHECK(loaded.position[k].y == sample.position[k].y);
        CHECK(loaded.position[k].z == sample.position[k].z);
        CHECK(loaded.radius[k] == sample.radius[k]);
    }
    REQUIRE(loaded.bonds.size() == sample.bonds.size());
    for (std::size_t k = 0; k < sample.bonds.size(); ++k) {
        CHECK(loaded.bonds[k].i == sample.bonds[k].i);
        CHECK(loaded.bonds[k].j == sample.bonds[k].j);
        CHECK(loaded.bonds[k].rest_length == sample.bonds[k].rest_length);
        CHECK(loaded.bonds[k].radius == sample.bonds[k].radius);
    }
    CHECK(loaded.diameter == sample.diameter);
    CHECK(loaded.height == sample.height);
    CHECK(loaded.figures.radius_target == sample.figures.radius_target);
    CHECK(loaded.figures.deposition_steps == 1234);
}

TEST_CASE("saving a sample under a known key stores nothing new", "[store][samples]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto a = store.save_sample("k", 1, "{}", tiny_sample(5));
    auto b = store.save_sample("k", 1, "{}", tiny_sample(9));
    CHECK(a == b);
    RawDb raw(path);
    CHECK(raw.one("SELECT count(*) FROM samples") == 1);
    CHECK(raw.one("SELECT count(*) FROM particles") == 5);
    CHECK(raw.one("SELECT count(*) FROM beams") == 4);
    CHECK_THROWS_WITH(store.load_sample(a + 1), Catch::Contains("no sample"));
}

TEST_CASE("a sample that violates the schema is refused whole", "[store][samples][errors]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto bad = tiny_sample(5);
    bad.bonds.push_back({3, 1, 2.0, 0.9});  // beams have i < j
    CHECK_THROWS_WITH(store.save_sample("bad", 1, "{}", bad), Catch::Contains("CHECK"));
    CHECK_THROWS_WITH(store.save_sample("bad", 1, "not json", tiny_sample(5)), Catch::Contains("CHECK"));
    RawDb raw(path);
    CHECK(raw.one("SELECT count(*) FROM samples") == 0);
    CHECK(raw.one("SELECT count(*) FROM particles") == 0);
}
