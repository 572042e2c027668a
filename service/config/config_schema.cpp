#include "config/config_schema.hpp"

#include <string>

#include "config/presets.hpp"
#include "rockdem/config_rules.hpp"
#include "rockdem/enum_names.hpp"

namespace rockdem::config {

namespace {

using nlohmann::json;

/// The object at a dotted path's parent, created on the way; returns the leaf's name.
json& property_slot(json& root, const std::string& path) {
    json* at = &root;
    std::size_t start = 0;
    for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1) {
        json& props = (*at)["properties"];
        json& child = props[path.substr(start, dot - start)];
        if (!child.contains("type")) child = {{"type", "object"}, {"additionalProperties", false}};
        at = &child;
    }
    return (*at)["properties"][path.substr(start)];
}

json range_schema(const FieldRange& r) {
    json s = {{"type", r.integer ? "integer" : "number"}, {"description", r.why}};
    s[r.lo_open ? "exclusiveMinimum" : "minimum"] = r.lo;
    s[r.hi_open ? "exclusiveMaximum" : "maximum"] = r.hi;
    return s;
}

template <class E>
json words() {
    return {{"type", "string"}, {"enum", enum_names<E>()}};
}

}  // namespace

json run_config_schema() {
    json root = {{"type", "object"},
                 {"additionalProperties", false},
                 {"description", "the run configuration (docs/model.md §13); every field optional, unknown fields "
                                 "rejected; expanded from its preset (default kun2014, the paper's experiment as reproduced)"}};
    for (const FieldRange& r : field_ranges()) property_slot(root, r.field) = range_schema(r);
    auto or_auto = [&](const char* path) {
        json& slot = property_slot(root, path);
        slot = {{"oneOf", json::array({slot, {{"const", "auto"}}})}};
    };
    or_auto("loading.dt");
    or_auto("loading.ramp_steps");
    or_auto("analysis.tc");
    {
        json& steps = property_slot(root, "checkpoint.every_steps");
        steps["type"] = json::array({"integer", "null"});
        steps["minimum"] = 1;
        steps["description"] = "a checkpoint every K loading steps; null = never by steps";
    }
    root["properties"]["preset"] = {{"type", "string"}, {"enum", preset_names()}, {"default", kDefaultPreset}};
    property_slot(root, "sample.file") = {{"type", "string"}, {"description", "particles file (CLI only, with beams_file)"}};
    property_slot(root, "sample.beams_file") = {{"type", "string"}, {"description", "beams file (CLI only, with file)"}};
    property_slot(root, "sample.deposition.method") = {{"type", "string"}, {"enum", {"dynamic"}}};
    property_slot(root, "beams.network") = words<BeamNetwork>();
    property_slot(root, "beams.theory") = words<BeamTheory>();
    property_slot(root, "beams.tension_only") = {{"type", "boolean"}};
    property_slot(root, "beams.theta_includes_twist") = {{"type", "boolean"}};
    property_slot(root, "loading.time_mode") = words<TimeMode>();
    property_slot(root, "loading.wave_speed") = words<WaveSpeedSource>();
    property_slot(root, "loading.driving") = words<Driving>();
    return root;
}

}  // namespace rockdem::config
