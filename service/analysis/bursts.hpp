#pragma once
// The burst projection (docs/model.md §7.2–7.4, the burst fields of docs/model.md): consecutive breaks closer
// in time than tc (strict <) form one burst. With a spatial linking length rc, two breaks are
// linked only when they are closer than tc in time and closer than rc in space, and a burst is
// a connected group of linked breaks. A pure function of the events, recomputable for any tc, rc.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "analysis/event_point.hpp"
#include "analysis/curve_peak.hpp"

namespace rockdem::analysis {

enum class BurstPhase : int8_t { pre = 0, post = 1 };
const char* phase_name(BurstPhase p);

struct Burst {
    int64_t index = 0;                  ///< 0-based position in time order
    double first_t = 0, last_t = 0;     ///< times of the first and last break
    int64_t size = 0;                   ///< Δ, number of breaks
    double energy = 0;                  ///< E, sum of the breaks' energies
    double duration = 0;                ///< T = last_t − first_t
    std::optional<double> wait_before;  ///< t_w^b = first_t − previous last_t (none for the first)
    std::optional<double> wait_after;   ///< t_w^a = next first_t − last_t (none for the last)
    double x = 0, y = 0, z = 0;         ///< unweighted mean of the breaks' positions
    double strain = 0;                  ///< strain at the first break (NaN when unknown)
    std::optional<BurstPhase> phase;    ///< pre/post the stress peak; none without a curve
    /// Shape (add_burst_shapes; none when not asked for): radius of gyration of the breaks'
    /// positions about (x, y, z), and the number of single-linkage clusters of the breaks at
    /// a linking length (none without one).
    std::optional<double> rg;
    std::optional<int64_t> clusters;
};

/// How breaks are grouped. rc none: purely temporal bursts (breaks with consecutive times
/// closer than tc). rc set: breaks i, j are linked when |t_i − t_j| < tc and |r_i − r_j| < rc,
/// and a burst is a connected component of that graph (docs/model.md §7.2). A break thus joins
/// a burst when it is within tc and rc of one of the burst's breaks of the last tc, and a break
/// linked to two bursts merges them.
struct BurstDefinition {
    double tc = 0;
    std::optional<double> rc;
};

/// What a burst catalogue is asked for beyond tc: the spatial linking length of the definition
/// and the shape fields (docs/model.md §7.2–7.3).
struct BurstOptions {
    std::optional<double> rc;    ///< none = purely temporal bursts
    bool shapes = false;         ///< fill rg, and clusters when `link` is set
    std::optional<double> link;  ///< linking length of the clusters field
    bool operator==(const BurstOptions&) const = default;
};

/// Bursts of `events` for correlation time `tc` (> 0 and finite, same unit as t). Events need not be
/// sorted: they are ordered by t with a stable sort (ties keep their order, §7.2). A burst is
/// pre-peak when its first_t < peak->step, otherwise post-peak; without a peak phase is empty.
/// Throws std::invalid_argument for tc ≤ 0.
std::vector<Burst> find_bursts(std::span<const EventPoint> events, double tc,
                               const std::optional<Peak>& peak = std::nullopt);

/// Bursts under `def`. Without rc exactly find_bursts(events, def.tc, peak). With rc, bursts
/// are numbered by the time of their first break and keep every field's definition; their
/// times may overlap (two cascades in different places), so wait_before / wait_after (first_t
/// minus the previous burst's last_t, ...) can be ≤ 0. Throws std::invalid_argument for tc or
/// rc ≤ 0 or not finite. Cost O(n·k), k the breaks within tc and rc of a break.
std::vector<Burst> find_bursts(std::span<const EventPoint> events, const BurstDefinition& def,
                               const std::optional<Peak>& peak = std::nullopt);

/// The index (in find_bursts(events, def)) of the burst each event belongs to, in the order of
/// `events`.
std::vector<int64_t> burst_labels(std::span<const EventPoint> events, const BurstDefinition& def);

/// Fills rg and, when `link` is given (> 0), clusters of every burst; `labels` as burst_labels
/// gives them for the same events. Throws std::invalid_argument when the labels do not match
/// the bursts' sizes or link ≤ 0.
void add_burst_shapes(std::span<const EventPoint> events, std::span<const int64_t> labels, std::span<Burst> bursts,
                      std::optional<double> link);

}  // namespace rockdem::analysis
