#pragma once
// The projections of stored runs: a run's bursts for a tc (served from the store's `bursts`
// cache when it holds that (run, tc), rebuilt and cached otherwise) and the `stats` answer of
// one run or of an ensemble of runs: the layer above the statistics (service/analysis, which
// knows nothing of storage) and the store.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "analysis/finite_size_scaling.hpp"
#include "analysis/precursors.hpp"
#include "analysis/stats.hpp"
#include "store/store.hpp"

namespace rockdem::projection {

/// A run id the store does not know (the CLI exits 2, HTTP answers 404).
struct UnknownRun : std::invalid_argument {
    explicit UnknownRun(int64_t run_id);
    int64_t run_id;
};

/// The break events of a run as the projections take them, in time order.
std::vector<analysis::EventPoint> load_event_points(const store::Store& store, int64_t run_id);

/// The smoothed stress peak of a run's curve (none for imported runs or an empty curve).
std::optional<analysis::Peak> load_peak(const store::Store& store, int64_t run_id);

/// The bursts of a run for `tc` (default: the run's own tc), with its peak and geometry.
/// The cache is used only for finished runs and only when its bursts account for every
/// stored event; otherwise the bursts are rebuilt from the events and, if the store is
/// writable and the run finished, cached. With ClampedBreaks::exclude the events flagged
/// `clamped` are dropped before the bursts are cut (never cached: the cache holds the bursts
/// of every event). `options`: with rc the bursts are linked in space too (computed from the
/// events, never cached); with shapes each burst gets rg (and clusters at options.link).
/// Throws UnknownRun, std::invalid_argument for tc, rc or link ≤ 0 (the message names it).
analysis::RunBursts run_bursts(store::Store& store, int64_t run_id, std::optional<double> tc = std::nullopt,
                               analysis::ClampedBreaks clamped = analysis::ClampedBreaks::include,
                               const analysis::BurstOptions& options = {});

/// The `stats` answer for one run, or pooled over several (bootstrap over runs).
/// With several runs and no tc each run uses its own; "tc" in the answer is then null unless
/// they agree. options.clamped chooses whether clamp-adjacent breaks are kept, options.rc the
/// spatial linking length (reported as "rc", null for temporal bursts).
nlohmann::json run_stats(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc = std::nullopt,
                         const analysis::StatsOptions& options = {});

/// What finite_size_scaling needs of a stored simulated run: grouped by the configured particle
/// count (`sample.particles`, else the sample's count), its pre-peak sizes under (tc, rc), counts,
/// onset (strain of the 5th break) and peak. Throws UnknownRun, std::invalid_argument naming
/// the run when it has no sample (imported) or no peak.
analysis::ScalingRun scaling_run(store::Store& store, int64_t run_id, std::optional<double> tc = std::nullopt,
                                 std::optional<double> rc = std::nullopt);

/// finite_size_scaling of stored runs; the answer also carries "tc" (null unless the runs agree)
/// and "rc".
nlohmann::json run_scaling(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc = std::nullopt,
                           std::optional<double> rc = std::nullopt, const analysis::CollapseOptions& options = {});

/// The `precursors` answer (b-values, Omori sequences, failure forecast) of stored runs, their
/// temporal bursts for tc (default each run's own; "tc" in the answer null unless they agree)
/// and their curves. Throws UnknownRun, std::invalid_argument "option: reason" (precursors.hpp).
nlohmann::json run_precursors(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc = std::nullopt,
                              const analysis::PrecursorOptions& options = {});

/// Conversions between the projection and the cache rows.
store::BurstRow to_row(const analysis::Burst& b);
analysis::Burst from_row(const store::BurstRow& r);

}  // namespace rockdem::projection
