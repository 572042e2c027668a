#pragma once
// The run configuration as a JSON Schema, generated from the one table of ranges
// (rockdem/config_rules.hpp) and the enums' words: what GET /openapi.json publishes.
#include <nlohmann/json.hpp>

namespace rockdem::config {

/// Every field with its type, range (minimum/maximum, exclusive where open), words or "auto".
nlohmann::json run_config_schema();

}  // namespace rockdem::config
