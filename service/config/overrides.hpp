#pragma once
// `--set path=value` on a configuration document: the benches (and anything else that takes a
// configuration plus a few changes) edit the JSON, and the one reader (run_config.hpp) checks it.
#include <string>

#include <nlohmann/json.hpp>

namespace rockdem::config {

/// Sets the dotted `path` of `doc` to `value`, creating objects on the way. The value is read
/// as JSON when it is JSON (numbers, true/false, null, quoted text) and kept as text otherwise
/// ("auto", "physical"). Throws std::invalid_argument for an empty path or a path through a
/// field that is not an object.
void set_path(nlohmann::json& doc, const std::string& path, const std::string& value);

/// The same from "path=value"; throws std::invalid_argument without a '='.
void apply_override(nlohmann::json& doc, const std::string& assignment);

}  // namespace rockdem::config
