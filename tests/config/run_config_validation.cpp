// The run configuration through its real interface: JSON text in, RunConfig or field errors out.
#include <catch2/catch.hpp>

#include <cmath>

#include "config/run_config.hpp"
#include "rockdem/config_rules.hpp"

using namespace rockdem;
using namespace rockdem::config;

namespace {
std::vector<FieldError> errors_of(const std::string& text, const Limits& limits = {}) {
    try {
        parse_run_config_text(text, limits);
    } catch (const ValidationError& e) {
        return e.errors;
    }
    return {};
}

bool has_error(const std::vector<FieldError>& errs, const std::string& field, const std::string& fragment) {
    for (const auto& e : errs)
        if (e.field == field && e.message.find(fragment) != std::string::npos) return true;
    return false;
}
}  // namespace

TEST_CASE("an empty configuration gives the paper's model parameters", "[config]") {
    RunConfig c = parse_run_config_text("{}");
    CHECK(c.seed == 1);
    CHECK(c.sample.particles == 20000);
    CHECK(c.sample.radius_sigma == Approx(0.68));  // docs/model.md §2.2, docs/preparation.md
    CHECK(c.beams.eps_th == Approx(0.003));
    CHECK(c.beams.theta_th_deg == Approx(2.0));
    CHECK(c.beams.network == BeamNetwork::contact);
    CHECK(c.loading.strain_per_tc == Approx(4.5e-6));
    CHECK(c.analysis.tc_auto);
}

TEST_CASE("the documented example configuration is read field by field", "[config]") {
    RunConfig c = parse_run_config_text(R"({"seed": 7, "sample": {"particles": 2000},
        "loading": {"strain_rate_per_step": 3.6e-7, "dt": "auto"}, "analysis": {"tc": 30},
        "beams": {"network": "delaunay", "theory": "timoshenko", "tension_only": true}})");
    CHECK(c.seed == 7);
    CHECK(c.sample.particles == 2000);
    CHECK(c.loading.strain_rate_per_step == Approx(3.6e-7));
    CHECK(c.loading.dt_auto);
    CHECK(c.analysis.tc == Approx(30));
    CHECK(c.beams.network == BeamNetwork::delaunay);
    CHECK(c.beams.theory == BeamTheory::timoshenko);
    CHECK(c.beams.tension_only);
}

TEST_CASE("to_json writes every field so that parsing it back gives the same configuration", "[config]") {
    RunConfig c = parse_run_config_text(R"({"seed": 3, "sample": {"particles": 500, "deposition": {"batch": 50}},
        "loading": {"ramp_steps": 100, "dt": 0.2}, "contacts": {"friction": 0.3}})");
    auto doc = to_json(c);
    RunConfig back = parse_run_config(doc);
    CHECK(to_json(back) == doc);
    CHECK(doc["sample"]["deposition"]["batch"] == 50);
    CHECK(doc["loading"]["ramp_steps"] == 100);
    CHECK(doc["loading"]["dt"] == 0.2);
    CHECK(to_json(parse_run_config_text("{}"))["loading"]["ramp_steps"] == "auto");
}

TEST_CASE("invalid fields are all reported with their dotted path", "[config]") {
    auto errs = errors_of(R"({"sedd": 1, "sample": {"particles": "many", "radius_sigma": -1,
        "deposition": {"frcition": 0.1}}, "beams": {"network": "grid", "eps_th": 0},
        "loading": {"dt": "soon"}, "analysis": []})");
    CHECK(has_error(errs, "sedd", "unknown field"));
    CHECK(has_error(errs, "sample.particles", "must be an integer"));
    CHECK(has_error(errs, "sample.radius_sigma", "must be in (0, 5]"));
    CHECK(has_error(errs, "sample.deposition.frcition", "unknown field"));
    CHECK(has_error(errs, "beams.network", "must be one of"));
    CHECK(has_error(errs, "beams.eps_th", "must be in (0, 1]"));
    CHECK(has_error(errs, "loading.dt", "must be a number"));
    CHECK(has_error(errs, "analysis", "must be an object"));
    CHECK(errs.size() == 8);
}

TEST_CASE("the particle bound is configurable and integers must be integral", "[config]") {
    Limits small;
    small.max_particles = 1000;
    CHECK(has_error(errors_of(R"({"sample": {"particles": 5000}})", small), "sample.particles", "[20, 1000]"));
    CHECK(errors_of(R"({"sample": {"particles": 1000}})", small).empty());
    CHECK(has_error(errors_of(R"({"sample": {"particles": 2000.5}})"), "sample.particles", "integer"));
    CHECK(has_error(errors_of(R"({"seed": -1})"), "seed", "must be in"));
    CHECK(has_error(errors_of(R"({"seed": 18446744073709551615})"), "seed", "must be in"));
}

TEST_CASE("sample files can be refused and must come in pairs", "[config]") {
    Limits untrusted;
    untrusted.allow_sample_files = false;
    CHECK(has_error(errors_of(R"({"sample": {"file": "/etc/passwd", "beams_file": "b"}})", untrusted),
                    "sample.file", "not allowed"));
    CHECK(has_error(errors_of(R"({"sample": {"file": "p.txt"}})"), "sample.beams_file", "go together"));
}

TEST_CASE("text that is not JSON, or JSON that is not an object, is rejected", "[config]") {
    CHECK_THROWS_AS(parse_run_config_text("{\"seed\": "), SyntaxError);
    CHECK_THROWS_AS(parse_run_config_text(std::string("{\"seed\": 1}\0", 12)), SyntaxError);
    CHECK(has_error(errors_of("[1, 2]"), "", "must be a JSON object"));
}

TEST_CASE("the sample key changes with what shapes the sample and only with that", "[config]") {
    auto key = [](const char* text) { return sample_key(parse_run_config_text(text)); };
    const auto base = key(R"({"seed": 1, "sample": {"particles": 2000}})");
    CHECK(base == key(R"({"seed": 1, "sample": {"particles": 2000}, "loading": {"dt": 0.2}, "analysis": {"tc": 30}})"));
    CHECK(base == key(R"({"seed": 1, "sample": {"particles": 2000}, "beams": {"eps_th": 0.004}})"));
    CHECK(base != key(R"({"seed": 2, "sample": {"particles": 2000}})"));
    CHECK(base != key(R"({"seed": 1, "sample": {"particles": 2001}})"));
    CHECK(base != key(R"({"seed": 1, "sample": {"particles": 2000}, "beams": {"gap_tolerance": 0.01}})"));
}

TEST_CASE("physical time mode defaults to the stable dt, the run's own tc and 4.5e-6 strain per tc", "[config]") {
    const RunConfig c = parse_run_config_text(R"({"loading": {"time_mode": "physical"}})");
    CHECK(c.loading.dt_auto);
    CHECK(c.analysis.tc_auto);
    CHECK(c.loading.strain_per_tc == Approx(4.5e-6));
    CHECK(c.loading.wave_speed == WaveSpeedSource::measured);
    auto doc = to_json(c);
    CHECK(doc["loading"]["dt"] == "auto");
    CHECK(doc["analysis"]["tc"] == "auto");
    CHECK(doc["loading"]["wave_speed"] == "measured");
    CHECK(to_json(parse_run_config(doc)) == doc);
    // The literal reading keeps the paper's numbers: Δt 0.1 τ0 and t_c = 25 steps, written as numbers.
    const RunConfig lit = parse_run_config_text(R"({"preset": "literal"})");
    CHECK_FALSE(lit.loading.dt_auto);
    CHECK_FALSE(lit.analysis.tc_auto);
    CHECK(to_json(lit)["analysis"]["tc"] == 25);
}

TEST_CASE("physical time mode keeps a dt and tc that are given, and reads strain_per_tc and wave_speed", "[config]") {
    const RunConfig c = parse_run_config_text(R"({"loading": {"time_mode": "physical", "dt": 0.05,
        "strain_per_tc": 1e-6, "wave_speed": "affine"}, "analysis": {"tc": 600}})");
    CHECK_FALSE(c.loading.dt_auto);
    CHECK(c.loading.dt == Approx(0.05));
    CHECK_FALSE(c.analysis.tc_auto);
    CHECK(c.analysis.tc == Approx(600));
    CHECK(c.loading.strain_per_tc == Approx(1e-6));
    CHECK(c.loading.wave_speed == WaveSpeedSource::affine);
    const auto doc = to_json(c);
    CHECK(doc["loading"]["strain_per_tc"] == 1e-6);
    CHECK(doc["loading"]["wave_speed"] == "affine");
    CHECK(to_json(parse_run_config(doc)) == doc);
    CHECK(parse_run_config_text(R"({"analysis": {"tc": "auto"}})").analysis.tc_auto);
}

TEST_CASE("bad strain_per_tc, wave_speed and tc are reported with their field", "[config]") {
    auto errs = errors_of(R"({"loading": {"strain_per_tc": 0, "wave_speed": "guessed"}, "analysis": {"tc": "soon"}})");
    CHECK(has_error(errs, "loading.strain_per_tc", "must be in (0, 0.01)"));
    CHECK(has_error(errs, "loading.wave_speed", "must be one of \"measured\", \"affine\""));
    CHECK(has_error(errs, "analysis.tc", "must be a number"));
    CHECK(errs.size() == 3);
}

TEST_CASE("the literal reading drives the platen at its constant rate, and adiabatic driving is read", "[config]") {
    const RunConfig plain = parse_run_config_text(R"({"preset": "literal"})");
    CHECK(plain.loading.driving == Driving::constant);
    CHECK(to_json(plain)["loading"]["driving"] == "constant");
    const RunConfig c = parse_run_config_text(R"({"preset": "literal", "loading": {"driving": "adiabatic", "quiet_tc": 2.5}})");
    CHECK(c.loading.driving == Driving::adiabatic);
    CHECK(c.loading.quiet_tc == 2.5);
    const auto doc = to_json(c);
    CHECK(doc["loading"]["driving"] == "adiabatic");
    CHECK(doc["loading"]["quiet_tc"] == 2.5);
    CHECK(to_json(parse_run_config(doc)) == doc);
    auto errs = errors_of(R"({"loading": {"driving": "sometimes", "quiet_tc": 0}})");
    CHECK(has_error(errs, "loading.driving", "must be one of \"constant\", \"adiabatic\""));
    CHECK(has_error(errs, "loading.quiet_tc", "must be in [1, 100]"));
    CHECK(errs.size() == 2);
}

TEST_CASE("the checkpoint section defaults to every 300 s of wall time and no step trigger", "[config]") {
    RunConfig c = parse_run_config_text("{}");
    CHECK(c.checkpoint.every_steps == 0);
    CHECK(c.checkpoint.every_seconds == 300);
    auto doc = to_json(c);
    CHECK(doc["checkpoint"]["every_steps"].is_null());
    CHECK(doc["checkpoint"]["every_seconds"] == 300);
}

TEST_CASE("the checkpoint section is read, written back and parsed again unchanged", "[config]") {
    RunConfig c = parse_run_config_text(R"({"checkpoint": {"every_steps": 500, "every_seconds": 0}})");
    CHECK(c.checkpoint.every_steps == 500);
    CHECK(c.checkpoint.every_seconds == 0);
    auto doc = to_json(c);
    CHECK(doc["checkpoint"]["every_steps"] == 500);
    CHECK(to_json(parse_run_config(doc)) == doc);
    CHECK(parse_run_config_text(R"({"checkpoint": {"every_steps": null}})").checkpoint.every_steps == 0);
}

TEST_CASE("bad checkpoint fields are rejected naming the field", "[config]") {
    CHECK(has_error(errors_of(R"({"checkpoint": {"every_steps": 0}})"), "checkpoint.every_steps", "must be in"));
    CHECK(has_error(errors_of(R"({"checkpoint": {"every_steps": 2.5}})"), "checkpoint.every_steps", "integer"));
    CHECK(has_error(errors_of(R"({"checkpoint": {"every_steps": "often"}})"), "checkpoint.every_steps", "integer"));
    CHECK(has_error(errors_of(R"({"checkpoint": {"every_seconds": -1}})"), "checkpoint.every_seconds", "must be in"));
    CHECK(has_error(errors_of(R"({"checkpoint": {"every_seconds": null}})"), "checkpoint.every_seconds", "number"));
    CHECK(has_error(errors_of(R"({"checkpoint": {"every": 5}})"), "checkpoint.every", "unknown field"));
    CHECK(has_error(errors_of(R"({"checkpoint": 5})"), "checkpoint", "must be an object"));
}

TEST_CASE("stop_stress_fraction 0 loads on to max_strain, and below 0 or from 1 on is refused", "[config]") {
    CHECK(parse_run_config_text(R"({"loading": {"stop_stress_fraction": 0}})").loading.stop_stress_fraction == 0);
    CHECK(has_error(errors_of(R"({"loading": {"stop_stress_fraction": -0.1}})"), "loading.stop_stress_fraction", "[0, 1)"));
    CHECK(has_error(errors_of(R"({"loading": {"stop_stress_fraction": 1}})"), "loading.stop_stress_fraction", "[0, 1)"));
}

namespace {
/// The document {"a": {"b": value}} for the dotted path "a.b".
nlohmann::json document_with(const std::string& path, const nlohmann::json& value) {
    nlohmann::json doc = nlohmann::json::object();
    nlohmann::json* at = &doc;
    std::size_t start = 0;
    for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
        at = &(*at)[path.substr(start, dot - start)];
    (*at)[path.substr(start)] = value;
    return doc;
}

nlohmann::json as_json(const FieldRange& r, double x) {
    if (r.integer) return x < 0 ? nlohmann::json(static_cast<int64_t>(x)) : nlohmann::json(static_cast<uint64_t>(x));
    return x;
}
}  // namespace

TEST_CASE("the JSON reader accepts and refuses at exactly the table's boundaries", "[config]") {
    Limits wide;
    wide.max_particles = static_cast<int64_t>(find_field_range("sample.particles")->hi);
    for (const FieldRange& r : field_ranges()) {
        const std::string field = r.field;
        const double inside_lo = r.lo_open ? r.lo + std::max(std::fabs(r.lo), 1.0) * 1e-9 : r.lo;
        const double inside_hi = r.hi_open ? r.hi - std::max(std::fabs(r.hi), 1.0) * 1e-9 : r.hi;
        const double outside_lo = r.lo_open ? r.lo : r.lo - (r.integer ? 1 : std::max(std::fabs(r.lo), 1.0) * 1e-9);
        const double outside_hi = r.hi_open ? r.hi : r.hi + (r.integer ? 2 : std::max(std::fabs(r.hi), 1.0) * 1e-9);
        for (auto [x, accepted] : {std::pair{inside_lo, true}, {inside_hi, true}, {outside_lo, false}, {outside_hi, false}}) {
            // In JSON "no step trigger" is null, so a literal 0 is refused (tested above).
            if (field == "checkpoint.every_steps" && x == 0) continue;
            nlohmann::json doc = document_with(field, as_json(r, x));
            if (field == "sample.radius_mode") doc["sample"]["radius_ratio"] = 100;
            if (field == "sample.radius_ratio") doc["sample"]["radius_mode"] = 1;
            INFO(doc.dump());
            std::vector<FieldError> errs;
            try {
                parse_run_config(doc, wide);
            } catch (const ValidationError& e) {
                errs = e.errors;
            }
            if (accepted)
                CHECK(errs.empty());
            else
                CHECK(has_error(errs, field, "must be in " + r.interval()));
        }
    }
}

TEST_CASE("configurations the engine would refuse later are refused when read", "[config]") {
    CHECK(has_error(errors_of(R"({"sample": {"particles": 30}, "loading": {"strain_rate_per_step": 0.01}})"),
                    "loading.strain_rate_per_step", "must be in (0, 0.01)"));
    CHECK(has_error(errors_of(R"({"loading": {"max_strain": 1}})"), "loading.max_strain", "must be in (0, 1)"));
    CHECK(has_error(errors_of(R"({"sample": {"deposition": {"method": "geometric"}}})"), "sample.deposition.method",
                    "must be one of \"dynamic\""));
    CHECK(errors_of(R"({"loading": {"stop_stress_fraction": 0}})").empty());
    // What the reader passes, the engine's own check passes.
    CHECK(check_run_config(parse_run_config_text(R"({"sample": {"particles": 20}, "loading": {"max_strain": 0.999}})")).empty());
}
