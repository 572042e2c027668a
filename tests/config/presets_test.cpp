// Presets: a named configuration expands to explicit fields, which the user may override.
#include <catch2/catch.hpp>

#include "config/presets.hpp"
#include "config/run_config.hpp"

using namespace rockdem;
using namespace rockdem::config;

namespace {
std::vector<FieldError> errors_of(const std::string& text) {
    try {
        parse_run_config_text(text);
    } catch (const ValidationError& e) {
        return e.errors;
    }
    return {};
}
}  // namespace

TEST_CASE("the kun2014 preset expands to physical time at the stable time step, driven adiabatically, stored expanded", "[config][preset]") {
    const RunConfig c = parse_run_config_text(R"({"preset": "kun2014"})");
    CHECK(c.loading.time_mode == TimeMode::physical);
    CHECK(c.loading.dt_auto);
    // Ended by the drop, not by the cap: the physical-time rubble keeps more than 5 % of σ_c.
    CHECK(c.loading.stop_stress_fraction == Approx(0.3));
    CHECK(c.loading.max_strain == Approx(0.02));
    CHECK(c.loading.driving == Driving::adiabatic);
    CHECK(c.loading.quiet_tc == 1);
    CHECK(c.analysis.tc_auto);
    // What a run stores names every field and no preset.
    const nlohmann::json stored = to_json(c);
    CHECK_FALSE(stored.contains("preset"));
    CHECK(stored["loading"]["time_mode"] == "physical");
    CHECK(stored["loading"]["dt"] == "auto");
    CHECK(stored["loading"]["driving"] == "adiabatic");
    CHECK(parse_run_config(stored).loading.time_mode == TimeMode::physical);
}

TEST_CASE("fields beside a preset override it member by member", "[config][preset]") {
    const RunConfig c = parse_run_config_text(
        R"({"preset": "kun2014", "sample": {"particles": 2000}, "loading": {"dt": 0.2}})");
    CHECK(c.sample.particles == 2000);
    CHECK_FALSE(c.loading.dt_auto);
    CHECK(c.loading.dt == Approx(0.2));
    CHECK(c.loading.time_mode == TimeMode::physical);  // kept from the preset
}

TEST_CASE("an unknown preset is named with the known ones", "[config][preset]") {
    auto errs = errors_of(R"({"preset": "kun2015"})");
    REQUIRE(errs.size() == 1);
    CHECK(errs[0].field == "preset");
    CHECK(errs[0].message.find("kun2014") != std::string::npos);
    errs = errors_of(R"({"preset": 3})");
    REQUIRE(errs.size() == 1);
    CHECK(errs[0].field == "preset");
}

TEST_CASE("a configuration without a preset is the reproduction, stored as the same expanded fields", "[config][preset]") {
    const RunConfig bare = parse_run_config_text(R"({"seed": 4, "sample": {"particles": 2000}})");
    const RunConfig named = parse_run_config_text(R"({"preset": "kun2014", "seed": 4, "sample": {"particles": 2000}})");
    CHECK(to_json(bare) == to_json(named));
    CHECK(bare.loading.time_mode == TimeMode::physical);
    CHECK(bare.loading.driving == Driving::adiabatic);
    CHECK(bare.loading.dt_auto);
    CHECK(bare.analysis.tc_auto);
    CHECK(bare.loading.stop_stress_fraction == Approx(0.3));
    // The engine's own parameter defaults are the literal reading; only the configuration layer
    // chooses the reproduction.
    CHECK(RunConfig{}.loading.time_mode == TimeMode::literal);
}

TEST_CASE("the literal preset is the paper's numerics read literally, undoing every field of the default", "[config][preset]") {
    const RunConfig c = parse_run_config_text(R"({"preset": "literal", "sample": {"particles": 2000}})");
    const RunConfig engine_defaults{};
    CHECK(c.loading.time_mode == TimeMode::literal);
    CHECK(c.loading.driving == Driving::constant);
    CHECK_FALSE(c.loading.dt_auto);
    CHECK(c.loading.dt == Approx(0.1));
    CHECK(c.loading.strain_rate_per_step == Approx(1.8e-7));
    CHECK(c.loading.stop_stress_fraction == Approx(0.05));
    CHECK(c.loading.max_strain == Approx(engine_defaults.loading.max_strain));
    CHECK_FALSE(c.analysis.tc_auto);
    CHECK(c.analysis.tc == Approx(25));
    CHECK(c.sample.particles == 2000);
    // Stored expanded: parsing the stored form (which names no preset) gives the literal run back.
    CHECK(to_json(parse_run_config(to_json(c))) == to_json(c));
    CHECK(parse_run_config(to_json(c)).loading.time_mode == TimeMode::literal);
}

TEST_CASE("a stored configuration is read as stored: without a preset it keeps the engine's literal defaults", "[config][preset]") {
    // A queued job or an interrupted run stored before the default became the reproduction
    // named no preset and meant the literal reading; it must run and resume as it was.
    const std::string old_job = R"({"sample": {"particles": 300}})";
    const RunConfig stored = parse_run_config_text(old_job, {}, Origin::stored);
    CHECK(stored.loading.time_mode == TimeMode::literal);
    CHECK(stored.loading.driving == Driving::constant);
    CHECK_FALSE(stored.analysis.tc_auto);
    // The same text submitted now is the reproduction.
    CHECK(parse_run_config_text(old_job).loading.time_mode == TimeMode::physical);
    // What is stored today is expanded, so both readings agree on it.
    const auto expanded = to_json(parse_run_config_text(old_job));
    CHECK(to_json(parse_run_config(expanded, {}, Origin::stored)) == expanded);
    // A stored configuration that names a preset still expands it.
    CHECK(parse_run_config_text(R"({"preset": "kun2014"})", {}, Origin::stored).loading.driving == Driving::adiabatic);
}
