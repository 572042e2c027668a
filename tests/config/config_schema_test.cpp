// The published JSON Schema of the configuration against the reader: every field the reader
// writes is described, with the table's range, and nothing else is.
#include <catch2/catch.hpp>

#include "config/config_schema.hpp"
#include "config/run_config.hpp"
#include "rockdem/config_rules.hpp"

using namespace rockdem;
using nlohmann::json;

namespace {
const json* schema_at(const json& schema, const std::string& path) {
    const json* at = &schema;
    std::size_t start = 0;
    for (;;) {
        const auto dot = path.find('.', start);
        const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (!at->contains("properties") || !(*at)["properties"].contains(key)) return nullptr;
        at = &(*at)["properties"][key];
        if (dot == std::string::npos) return at;
        start = dot + 1;
    }
}

void leaves(const json& v, const std::string& path, std::vector<std::string>& out) {
    if (!v.is_object()) return out.push_back(path);
    for (auto it = v.begin(); it != v.end(); ++it) leaves(*it, path.empty() ? it.key() : path + "." + it.key(), out);
}
}  // namespace

TEST_CASE("the configuration's schema describes every field the reader writes, with the table's ranges", "[config]") {
    const json schema = config::run_config_schema();
    RunConfig c;
    c.sample.file = "p";
    c.sample.beams_file = "b";
    std::vector<std::string> fields;
    leaves(config::to_json(c), "", fields);
    for (const auto& f : fields) {
        INFO(f);
        CHECK(schema_at(schema, f) != nullptr);
    }
    const json* rate = schema_at(schema, "loading.strain_rate_per_step");
    REQUIRE(rate);
    CHECK((*rate)["exclusiveMaximum"] == 0.01);
    CHECK((*rate)["exclusiveMinimum"] == 0);
    const json* particles = schema_at(schema, "sample.particles");
    REQUIRE(particles);
    CHECK((*particles)["type"] == "integer");
    CHECK((*particles)["minimum"] == find_field_range("sample.particles")->lo);
    CHECK((*schema_at(schema, "loading.driving"))["enum"] == json({"constant", "adiabatic"}));
    CHECK((*schema_at(schema, "loading.dt"))["oneOf"][1]["const"] == "auto");
    // Nothing is described that the reader would refuse as unknown.
    CHECK(schema_at(schema, "loading.speed") == nullptr);
    CHECK((*schema_at(schema, "loading"))["additionalProperties"] == false);
}
