#pragma once
// Sample preparation (docs/model.md §1, §2): radii, sedimentation, relaxation, trimming, bonding,
// loading a sample from files, and the sample's figures. Everything returns a plain Sample.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"

namespace rockdem {

/// Progress of preparation: phase `preparing` (deposition; fraction = pile height / H) and
/// `bonding`. Called from the preparing thread, at most every few hundred steps.
using ProgressFn = std::function<void(const Progress&)>;

/// Draws n radii from the paper's truncated form (§1.1), in R_min, deterministic for a seed.
/// Throws std::invalid_argument naming the field for radius_ratio ≤ 1, radius_mode ≤ 0, σ_R ≤ 0.
std::vector<double> sample_radii(const SampleParams& p, uint64_t seed, std::size_t n);

/// Sediments, relaxes, trims and bonds a sample (§2). Deterministic for (parameters, seed,
/// thread count). Throws Cancelled if *cancel becomes true, std::invalid_argument for bad
/// parameters (with the field name and value).
Sample prepare_sample(const SampleParams& sample, const BeamParams& beams, uint64_t seed,
                      const ProgressFn& progress = {}, const CancelFlag* cancel = nullptr);

/// Loads particles (`id x y z r`, '#' comments; an optional header `# N n D d H h ...` gives the
/// container) and beams (`i j`, ids of the particle file) from files, rescaled so min R = 1.
/// Beam rest length = loaded centre distance, radius = λ·min(R_i, R_j). Throws
/// std::runtime_error naming file and line for malformed input.
Sample load_sample(const std::string& particles_file, const std::string& beams_file, const BeamParams& beams);

/// Fills sample.figures (porosity from the sample's diameter/height, contacts, p(R) vs target, ...).
/// Keeps the fields it does not measure (steps, wall time, method).
void measure_sample(Sample& sample, const SampleParams& params);

}  // namespace rockdem
