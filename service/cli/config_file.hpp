#pragma once
// Reading a run configuration file for the CLI: usage errors (exit 2) name the file and,
// for invalid fields, every field with its message.
#include <string>

#include "rockdem/params.hpp"

namespace rockdem::cli {

struct LoadedConfig {
    RunConfig config;
    std::string canonical_json;  ///< config::to_json(config).dump(): every default written out
};

/// Throws UsageError when the file is missing, not JSON, or has invalid fields.
LoadedConfig load_config_file(const std::string& path);

}  // namespace rockdem::cli
