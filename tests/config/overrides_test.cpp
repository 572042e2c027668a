// `--set path=value` edits of a configuration document, read by the one configuration reader.
#include <catch2/catch.hpp>

#include "config/overrides.hpp"
#include "config/run_config.hpp"

using namespace rockdem;
using namespace rockdem::config;

TEST_CASE("an override writes numbers, words and nested fields that the reader then checks", "[config]") {
    nlohmann::json doc = {{"preset", "literal"}};
    apply_override(doc, "sample.particles=2000");
    apply_override(doc, "loading.time_mode=physical");
    apply_override(doc, "loading.dt=auto");
    apply_override(doc, "beams.tension_only=true");
    CHECK(doc["sample"]["particles"] == 2000);
    CHECK(doc["loading"]["time_mode"] == "physical");
    const RunConfig c = parse_run_config(doc);
    CHECK(c.sample.particles == 2000);
    CHECK(c.loading.time_mode == TimeMode::physical);
    CHECK(c.loading.dt_auto);
    CHECK(c.beams.tension_only);

    apply_override(doc, "loading.max_strain=1");
    try {
        parse_run_config(doc);
        FAIL("max_strain = 1 was accepted");
    } catch (const ValidationError& e) {
        REQUIRE(e.errors.size() == 1);
        CHECK(e.errors[0].field == "loading.max_strain");
    }
}

TEST_CASE("an override refuses a malformed assignment or a path through a value", "[config]") {
    nlohmann::json doc = {{"seed", 3}};
    CHECK_THROWS_WITH(apply_override(doc, "seed"), Catch::Contains("expected path=value"));
    CHECK_THROWS_WITH(apply_override(doc, "seed.x=1"), Catch::Contains("seed is not an object"));
    CHECK_THROWS_WITH(apply_override(doc, ".x=1"), Catch::Contains("dotted field path"));
    CHECK(doc == nlohmann::json{{"seed", 3}});
}
