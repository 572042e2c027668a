#pragma once
// The `precursors` answer (service/analysis/README.md, docs/model.md §8.7): b-values, Omori–Utsu
// sequences and the failure forecast of one run or an ensemble, from the runs' bursts (and
// curves, for the naive forecast), with each run's own figures and their spread over the runs.
// Pure: plain values in, JSON out.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/stats.hpp"

namespace rockdem::analysis {

struct PrecursorOptions {
    double magnitude_offset = 0;         ///< m = (2/3) log10 E + offset
    double magnitude_bin = 0.1;
    double mc_correction = 0.2;          ///< added to the maximum-curvature Mc
    std::optional<double> mc;            ///< a given completeness magnitude instead
    /// Bursts (m ≥ Mc) per b window; default per run: a quarter of its bursts above Mc, within
    /// [20, 100], so a small run still shows a trend and a large one keeps b errors ≈ 0.1 b.
    std::optional<int64_t> b_window;
    std::optional<int64_t> b_step;       ///< window advance (default: the window, disjoint)
    /// Main events of the Omori sequences: Δ ≥ main_size, or m ≥ main_magnitude; neither:
    /// m ≥ Mc + main_above_mc.
    std::optional<int64_t> main_size;
    std::optional<double> main_magnitude;
    double main_above_mc = 1.5;
    std::optional<double> omori_window;  ///< sequence length (time unit); default: a run's span / 20
    int64_t rate_window = 20;            ///< intervals per inverse-rate point
    int64_t fit_points = 10;             ///< inverse-rate points per forecast
    std::optional<std::string> axis;     ///< "strain" or "time"; default strain when every run has strains and a peak
    std::optional<double> failure;       ///< failure point on the axis (default: ε_c / the peak step, else the largest burst)
};

/// One run's inputs: its bursts (with peak), and its curve (empty for imported runs).
struct PrecursorRun {
    const RunBursts* bursts = nullptr;
    std::vector<CurveRow> curve;
};

/// Throws std::invalid_argument naming the option (as "option: reason") when an option is out
/// of range or the runs hold no burst with a positive energy.
nlohmann::json compute_precursors(std::span<const PrecursorRun> runs, const PrecursorOptions& options = {});

/// Human-readable summaries of the answer (`--format text`, `--format markdown`).
std::string precursors_text(const nlohmann::json& answer);
std::string precursors_markdown(const nlohmann::json& answer);

}  // namespace rockdem::analysis
