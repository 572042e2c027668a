#pragma once
// Storage order of the particles during loading. Sample ids are whatever the preparation or the
// file gave (often insertion order); the beam loop reads both ends of every beam, so particles
// that are close in space should be close in memory. Sorting by the Morton (Z-order) code of a
// coarse cell puts a particle's bonded neighbours mostly within a few kB of it. Events and
// errors translate back to sample ids; beam ids are not affected (bond order is kept).
#include <cstdint>
#include <vector>

#include "rockdem/sample.hpp"

namespace rockdem {

/// order[new] = sample id, sorted by the Morton code of cells of edge `cell` (ties by id).
std::vector<int32_t> morton_order(const Sample& sample, double cell);

/// The sample with particles stored in `order` and bond ends renumbered (bond order kept).
Sample reordered(const Sample& sample, const std::vector<int32_t>& order);

}  // namespace rockdem
