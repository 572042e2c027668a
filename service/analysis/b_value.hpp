#pragma once
// Gutenberg–Richter b-values of a burst catalogue (docs/model.md §8.7): magnitudes from burst
// energies, the completeness magnitude by maximum curvature with the goodness-of-fit check,
// the Aki–Utsu maximum-likelihood b with the binning correction and the Shi–Bolt error, and b
// in windows of consecutive bursts. Pure functions of plain values.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace rockdem::analysis {

/// m = (2/3) log10(E) + offset, E in the catalogue's energy unit (code units for simulated
/// runs). The offset only shifts every magnitude; b, and thresholds given relative to the
/// completeness magnitude, do not depend on it. Non-positive or non-finite E → NaN.
double magnitude_from_energy(double energy, double offset = 0);

/// m rounded to the nearest multiple of `bin` (> 0).
double bin_magnitude(double m, double bin);

/// The Aki–Utsu estimate on the binned magnitudes m ≥ mc (mc a bin centre):
/// b = log10(e) / (⟨m⟩ − (mc − bin/2)), the −bin/2 being Utsu's correction for binned data
/// (bin = 0: continuous magnitudes, no correction). b_err is Shi & Bolt (1982):
/// 2.30 b² √(Σ(m − ⟨m⟩)² / (n(n − 1))). b is NaN with fewer than 2 magnitudes above mc.
struct BValue {
    double b = 0, b_err = 0;
    double mc = 0, bin = 0;
    double mean = 0;     ///< ⟨m⟩ of the magnitudes used
    int64_t n = 0;       ///< magnitudes ≥ mc
};
/// `m` are already binned when bin > 0 (bin_magnitude); values below mc − bin/1000 are left out.
BValue aki_utsu_b(std::span<const double> m, double mc, double bin);

/// The frequency–magnitude distribution of binned magnitudes: every bin from the lowest to the
/// highest holding a magnitude, with its count and the count at or above it.
struct MagnitudeBin {
    double m = 0;
    int64_t count = 0;
    int64_t cumulative = 0;
};
std::vector<MagnitudeBin> magnitude_bins(std::span<const double> binned, double bin);

/// Completeness magnitude. `mc_maxc` is the bin of the non-cumulative distribution holding the
/// most events (maximum curvature, Wiemer & Wyss 2000); `mc` = mc_maxc + `correction` (maximum
/// curvature underestimates Mc on a gradual roll-off; +0.2 is Woessner & Wiemer's (2005) usual
/// correction). The goodness-of-fit check (Wiemer & Wyss 2000): for a trial Mc, b from
/// aki_utsu_b and R = 100 − 100 Σ|B_i − S_i| / Σ B_i over the bins ≥ Mc, B the observed and S
/// = n(≥Mc)·10^{−b(M_i − Mc)} the Gutenberg–Richter cumulative counts; `gft_r` is R at `mc`,
/// `mc_gft90`/`mc_gft95` the smallest trial Mc (with ≥ min_events above it) reaching 90/95.
struct Completeness {
    double bin = 0.1;
    double correction = 0.2;
    double mc_maxc = 0;
    double mc = 0;
    std::optional<double> gft_r;
    std::optional<double> mc_gft90, mc_gft95;
};
/// Throws std::invalid_argument when `binned` is empty or bin ≤ 0.
Completeness completeness_magnitude(std::span<const double> binned, double bin, double correction = 0.2,
                                    int64_t min_events = 50);
/// R of the goodness-of-fit check at one trial mc (none when fewer than 2 events above it).
std::optional<double> gft_residual(std::span<const double> binned, double mc, double bin);

/// One event of a catalogue for the b-value windows: time, strain (NaN unknown), binned m.
struct MagnitudeEvent {
    double t = 0;
    double strain = 0;
    double m = 0;
};

/// b over windows of `n` consecutive events with m ≥ mc (events in time order), `step` events
/// apart (step = n: disjoint windows), cut back from the last event and returned in time order:
/// the latest events are always in a window, and an earliest remainder shorter than n is dropped.
struct BWindow {
    int64_t first = 0, last = 0;       ///< positions of the window's first and last event among those ≥ mc
    double t_first = 0, t_last = 0;
    double strain_first = 0, strain_last = 0, strain_mean = 0;   ///< NaN when unknown
    double t_mean = 0;
    BValue b;
};
/// Throws std::invalid_argument for n < 2 or step < 1.
std::vector<BWindow> b_windows(std::span<const MagnitudeEvent> events, double mc, double bin, int64_t n, int64_t step);

/// Least-squares slope of b against x over windows (x their mean strain, or time when
/// `use_time`), weighted by 1/b_err², with its standard error; none with fewer than 3 windows.
struct BTrend {
    double slope = 0, slope_err = 0;
    double intercept = 0;
    int64_t windows = 0;
};
std::optional<BTrend> b_trend(std::span<const BWindow> windows, bool use_time);

/// b of the events whose x lies in each bin [edges_k, edges_{k+1}) (x e.g. the strain relative
/// to the failure point; the last edge may be +∞ for an open bin): `n` counts the magnitudes ≥
/// mc in the bin, and b is NaN when fewer than `min_events` (an Aki–Utsu b of n magnitudes has
/// a relative error ≈ 1/√n). Throws std::invalid_argument for fewer than 2 edges, edges not
/// increasing, sizes of x and m that differ, or min_events < 2.
struct BBin {
    double lo = 0, hi = 0;
    BValue b;
};
std::vector<BBin> b_in_bins(std::span<const double> x, std::span<const double> m, std::span<const double> edges, double mc,
                            double bin, int64_t min_events);

}  // namespace rockdem::analysis
