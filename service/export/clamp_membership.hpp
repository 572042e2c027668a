#pragma once
// Which particles of a stored sample a run clamped (docs/model.md §6.1): bottom layer z − R <
// z_bot + h_cl, top layer z + R > z_top − h_cl, with h_cl the run's loading.clamp_thickness.
// The same rule as the engine's select_clamp_layers (engine/src/loading/clamp_layers.cpp),
// re-stated here because the service does not include engine internals; a test compares the two.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rockdem/sample.hpp"

namespace rockdem::exporter {

/// h_cl of a stored run configuration (absent fields take docs/model.md's default); nullopt when
/// the configuration does not parse (then clamping is not derivable).
std::optional<double> clamp_thickness_of(const std::string& run_config_json);

/// Per particle 1 when in a clamped layer, else 0; nullopt where the engine would refuse the
/// layers (h_cl ≤ 0, an empty layer, a particle in both), i.e. when no run could have used them.
std::optional<std::vector<uint8_t>> clamp_membership(const Sample& sample, double thickness);

}  // namespace rockdem::exporter
