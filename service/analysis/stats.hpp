#pragma once
// The `stats` answer: every statistic of §8 as a projection of a run's bursts (or of
// an ensemble of runs). Layout (documented for users in service/analysis/README.md):
//   {"tc", "runs": [{"run", "bursts", "peak", "onset"}], "peak_strain", "bootstrap", "bootstrap_unit",
//    "phases": {"all": P, "pre": P|null, "post": P|null}}
//   P = {"bursts", "breaks", "size", "energy", "duration", "waiting",        ← distribution_fit
//        "energy_vs_size", "duration_vs_size", "wait_after_vs_size", "wait_before_vs_size",
//        "consecutive_distance_vs_strain", "correlation_integral", "scaling_checks"}
// Quantities: size Δ (integer); energy E > 0; duration T = t_Δ − t_1 (docs/model.md §7.3), fitted
// over T > 0 (single breaks, T = 0, are counted and left out; ⟨T⟩(Δ) is taken over Δ ≥ 2);
// waiting t_w^a (continuous).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/bursts.hpp"
#include "analysis/onset.hpp"
#include "analysis/curve_peak.hpp"
#include "analysis/spatial.hpp"

namespace rockdem::analysis {

/// Breaks of beams with an end in a clamped layer (docs/model.md §6.3a, break_events.clamped):
/// kept (the default) or removed from the events before the bursts are cut.
enum class ClampedBreaks { include, exclude };
const char* clamped_name(ClampedBreaks c);
/// "include" or "exclude"; throws std::invalid_argument naming the value otherwise.
ClampedBreaks parse_clamped(const std::string& text);

/// One run's projection, as the statistics need it.
struct RunBursts {
    int64_t run_id = 0;
    double tc = 0;                            ///< the correlation time the bursts were cut with
    std::vector<Burst> bursts;
    std::optional<Peak> peak;                 ///< none for imported runs
    std::optional<SampleGeometry> geometry;   ///< none for imported runs
    /// With ClampedBreaks::exclude: the flagged breaks removed, and the breaks of a simulated
    /// run whose flag is not stored (NULL; kept, as nothing says they are clamped).
    int64_t clamped_excluded = 0;
    int64_t clamped_unknown = 0;
    BurstOptions options;                     ///< rc and shape fields the bursts were cut with
    std::optional<Onset> onset;               ///< none for imported runs (no strain)
};

struct StatsOptions {
    /// Bootstrap replicates per fit. 100 keeps a 10^6-event run within ~2 s on two cores;
    /// raise it for publication figures (docs/model.md asks ≥ 1000).
    int bootstrap = 100;
    uint64_t seed = 1;
    int bins_per_decade = 10;
    int64_t min_tail = 50;
    int max_xmin_candidates = 120;
    int distance_window = 50;
    int correlation_window = 200;
    int threads = 2;                          ///< worker threads for the independent fits
    std::vector<std::string> phases = {"all", "pre", "post"};
    /// Used by run_stats when it cuts the bursts; compute_stats only reports it.
    ClampedBreaks clamped = ClampedBreaks::include;
    /// Spatial linking length of the bursts (docs/model.md §7.2); used by run_stats, none = temporal.
    std::optional<double> rc;
};

/// Statistics of one run (one entry) or of an ensemble pooled over runs (bootstrap over whole
/// runs). `tc` is only reported. Throws std::invalid_argument for an unknown phase name.
nlohmann::json compute_stats(std::span<const RunBursts> runs, double tc, const StatsOptions& options = {});

}  // namespace rockdem::analysis
