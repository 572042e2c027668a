#pragma once
// Named configurations: `{"preset": "kun2014"}` expands to explicit fields before validation,
// and any field the user sets beside the preset overrides the preset's value. A configuration
// that names no preset gets the default one, the paper's experiment as rockdem reproduces it
// ("kun2014"); "literal" is the paper's numerics read literally. The expanded
// configuration (never the name alone) is what a run stores, so a stored run says exactly
// what it ran even if a preset changes later.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rockdem::config {

/// The preset of a configuration that names none.
extern const char* const kDefaultPreset;

/// Names of the known presets, in the order `rockdem run --help` lists them.
std::vector<std::string> preset_names();

/// The preset's fields as a configuration fragment; nullptr JSON when unknown.
nlohmann::json preset_fields(const std::string& name);

/// `doc` with its "preset" member replaced by the preset's fields (user fields win, objects
/// merged member by member); without a "preset" member, the default preset's fields. Throws
/// std::invalid_argument naming the preset when it is unknown or not a string.
/// With `default_preset` false, a document without a "preset" member is returned unchanged.
nlohmann::json expand_preset(const nlohmann::json& doc, bool default_preset = true);

}  // namespace rockdem::config
