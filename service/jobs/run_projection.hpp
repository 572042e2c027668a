#pragma once
// The burst projection of one stored run (contract "Burst fields"): events and curve read from
// the store, the peak found on the smoothed curve, bursts found for an integer tc. Finished runs
// are cached in the store's `bursts` table per (run, tc); a running run is recomputed each time
// because its events still grow.
#include <cstdint>
#include <optional>
#include <vector>

#include "analysis/bursts.hpp"
#include "analysis/peak.hpp"
#include "store/store.hpp"

namespace rockdem::jobs {

/// The bursts of `run` for correlation time `tc` (≥ 1, the run's time unit). `reader` loads
/// events and the curve; `cache` (a writable store, may be the same) holds the projection.
std::vector<analysis::Burst> run_bursts(const store::Store& reader, store::Store* cache,
                                        const store::RunRecord& run, int64_t tc);

/// The stress peak of a simulated run's stored curve (none for imported runs or an empty curve).
std::optional<analysis::Peak> run_peak(const store::Store& reader, const store::RunRecord& run);

/// The run's default tc as an integer (the stored tc rounded up: t[i+1] − t[i] < tc holds for
/// integer gaps exactly when it holds for ceil(tc)).
int64_t default_tc(const store::RunRecord& run);

}  // namespace rockdem::jobs
