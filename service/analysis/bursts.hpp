#pragma once
// The burst projection (docs/model.md §7.2–7.4, contract "Burst fields"): consecutive breaks closer
// in time than tc (strict <) form one burst. A pure function of the events, recomputable for
// any tc.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "analysis/event_point.hpp"
#include "analysis/peak.hpp"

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
};

/// Bursts of `events` for correlation time `tc` (> 0 and finite, same unit as t). Events need not be
/// sorted: they are ordered by t with a stable sort (ties keep their order, §7.2). A burst is
/// pre-peak when its first_t < peak->step, otherwise post-peak; without a peak phase is empty.
/// Throws std::invalid_argument for tc ≤ 0.
std::vector<Burst> find_bursts(std::span<const EventPoint> events, double tc,
                               const std::optional<Peak>& peak = std::nullopt);

}  // namespace rockdem::analysis
