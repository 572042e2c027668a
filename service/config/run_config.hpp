#pragma once
// The run configuration (docs/model.md §13): JSON in,
// the engine's plain RunConfig out. Validation is written once here and shared by
// `rockdem run` and `POST /jobs`: types, ranges and unknown fields, every error naming its
// field, all errors of a document collected at once.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rockdem/params.hpp"

namespace rockdem::config {

/// One invalid field: `field` is a dotted path such as "sample.particles".
struct FieldError {
    std::string field;
    std::string message;
};

/// The document is valid JSON but some fields are wrong (HTTP 422, CLI exit 2).
struct ValidationError : std::runtime_error {
    std::vector<FieldError> errors;
    explicit ValidationError(std::vector<FieldError> errs);
};

/// The text is not JSON at all (HTTP 400, CLI exit 2).
struct SyntaxError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Bounds that depend on who submits the run.
struct Limits {
    int64_t max_particles = 200000;   ///< upper bound on sample.particles
    bool allow_sample_files = true;   ///< sample.file / sample.beams_file (off for untrusted callers)
};

/// Where a configuration comes from. A submitted one (a file given to `rockdem run`, a POST
/// body, an ensemble's members) without a preset gets the default preset. A stored one (a queued
/// job, a run being resumed) is read as it was stored: since the default became the
/// reproduction, configurations are stored expanded, and one stored before that, without a
/// preset, meant the engine's own defaults (the literal reading), which it keeps.
enum class Origin { submitted, stored };

/// Maps a configuration document onto RunConfig; absent fields keep docs/model.md's defaults.
/// Throws ValidationError listing every invalid field.
RunConfig parse_run_config(const nlohmann::json& doc, const Limits& limits = {}, Origin origin = Origin::submitted);
/// Same, from text; throws SyntaxError when the text is not JSON.
RunConfig parse_run_config_text(const std::string& text, const Limits& limits = {},
                                Origin origin = Origin::submitted);

/// The full configuration with every default written out, in a fixed key order.
nlohmann::json to_json(const RunConfig& config);

/// A canonical string of everything that determines the prepared sample (seed, sample.*,
/// and the bonding fields of beams.*): equal keys mean the same sample.
std::string sample_key(const RunConfig& config);

}  // namespace rockdem::config
