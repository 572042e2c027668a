#pragma once
// Finite-size scaling of the pre-peak burst sizes across runs of different particle count N
// (docs/model.md §8.6): the densities p_N(Δ) collapse as Δ^τ p_N(Δ) = F(Δ / N^D). τ and D
// minimise the collapse quality Q (below) on a grid and then by Nelder–Mead; their errors come
// from a bootstrap over the runs within each N group. Beside the collapse, per N: pure power
// laws from xmin 2, 3, 5, the paper's form, burst counts, post-peak shares, onset and peak; and
// the burst count's and the paper's-form cutoff's powers of N. A pure function of plain values: run_projection gathers them.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rockdem::analysis {

/// What the scaling needs of one run.
struct ScalingRun {
    int64_t run_id = 0;
    int64_t group_n = 0;              ///< the N the run is grouped by (the configured particle count)
    double particles = 0;             ///< the sample's actual particle count
    std::vector<double> pre_sizes;    ///< sizes of the pre-peak bursts
    int64_t bursts = 0, post_bursts = 0;   ///< all bursts, those starting at or after the peak
    int64_t breaks = 0, post_breaks = 0;   ///< breaks in all bursts, in the post-peak ones
    std::optional<double> onset_strain;    ///< strain of the 5th break
    std::optional<double> peak_strain, peak_stress;  ///< ε_c, σ_c
};

struct CollapseOptions {
    int bins_per_decade = 10;
    double xmin = 2;                  ///< smallest Δ in the collapse (Δ ~ 1 is lattice, not scaling)
    int64_t min_bin_count = 3;        ///< bins with fewer bursts are left out (ln p too noisy)
    int bootstrap = 100;              ///< replicates; 0 = none (errors null)
    uint64_t seed = 1;
    double tau_lo = 1.0, tau_hi = 3.0, tau_step = 0.05;   ///< the starting grid
    double d_lo = 0.05, d_hi = 2.0, d_step = 0.05;
};

/// One N group's rescaled density, as plotted: x = Δ / N^D, y = Δ^τ p(Δ).
struct CollapsePoint {
    double size = 0, p = 0, x = 0, y = 0;
    int64_t count = 0;
};

/// The collapse quality of densities `groups` (one per N: pairs (N, points (Δ, p, count)))
/// at (τ, D): the mean over every point of one curve that lies within another's range of
/// (v_i − v_h(u_i))² / (1/n_i + 1/n_h(u_i)), u = ln Δ − D ln N, v = ln p + τ ln Δ, v_h and n_h
/// interpolated linearly in u on the other curve; ≈ 1 for curves that agree within their
/// counting noise. +∞ when some pair of neighbouring N has fewer than two such points.
struct CollapseCurve {
    double n = 0;                                 ///< N (mean particle count of the group)
    std::vector<double> log_size, log_p, count;   ///< ascending size
};
double collapse_quality(std::span<const CollapseCurve> curves, double tau, double d);

/// The answer of `rockdem stats --scaling` / GET /scaling (service/analysis/README.md).
/// Throws std::invalid_argument when the runs form fewer than two N groups, or when a group
/// has no pre-peak burst of size ≥ xmin.
nlohmann::json finite_size_scaling(std::span<const ScalingRun> runs, const CollapseOptions& options = {});

/// The answer as Markdown (`rockdem stats --scaling --format markdown`): τ and D of the collapse,
/// then one row per N.
std::string scaling_markdown(const nlohmann::json& answer);

}  // namespace rockdem::analysis
