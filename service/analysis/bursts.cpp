#include "analysis/bursts.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace rockdem::analysis {

const char* phase_name(BurstPhase p) { return p == BurstPhase::pre ? "pre" : "post"; }

namespace {

// Accumulates one burst from its breaks in time order.
struct BurstBuilder {
    Burst b;
    double sx = 0, sy = 0, sz = 0;

    void start(const EventPoint& e) {
        b = Burst{};
        b.first_t = b.last_t = e.t;
        b.strain = e.strain;
        sx = sy = sz = 0;
        add(e);
    }
    void add(const EventPoint& e) {
        ++b.size;
        b.energy += e.energy;
        b.last_t = e.t;
        sx += e.x, sy += e.y, sz += e.z;
    }
    Burst finish(int64_t index, const std::optional<Peak>& peak) {
        const double n = static_cast<double>(b.size);
        b.index = index;
        b.duration = b.last_t - b.first_t;
        b.x = sx / n, b.y = sy / n, b.z = sz / n;
        if (peak) b.phase = b.first_t < static_cast<double>(peak->step) ? BurstPhase::pre : BurstPhase::post;
        return b;
    }
};

}  // namespace

std::vector<Burst> find_bursts(std::span<const EventPoint> events, double tc, const std::optional<Peak>& peak) {
    if (!(tc > 0) || !std::isfinite(tc)) throw std::invalid_argument("find_bursts: tc = " + std::to_string(tc) + " must be > 0");
    std::vector<Burst> out;
    if (events.empty()) return out;

    // Order by time only when needed: the store already hands events out in time order.
    std::vector<uint32_t> order;
    auto sorted = std::is_sorted(events.begin(), events.end(), [](auto& a, auto& b) { return a.t < b.t; });
    if (!sorted) {
        order.resize(events.size());
        std::iota(order.begin(), order.end(), 0u);
        std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return events[a].t < events[b].t; });
    }
    auto at = [&](std::size_t k) -> const EventPoint& { return sorted ? events[k] : events[order[k]]; };

    // Count first so the catalogue is allocated once (a 10^6-event run has ~4·10^5 bursts).
    std::size_t count = 1;
    for (std::size_t k = 1; k < events.size(); ++k) count += at(k).t - at(k - 1).t >= tc;
    out.reserve(count);

    BurstBuilder cur;
    cur.start(at(0));
    for (std::size_t k = 1; k < events.size(); ++k) {
        const EventPoint& e = at(k);
        if (e.t - cur.b.last_t < tc) {
            cur.add(e);
        } else {
            out.push_back(cur.finish(static_cast<int64_t>(out.size()), peak));
            cur.start(e);
        }
    }
    out.push_back(cur.finish(static_cast<int64_t>(out.size()), peak));

    for (std::size_t k = 0; k < out.size(); ++k) {
        if (k > 0) out[k].wait_before = out[k].first_t - out[k - 1].last_t;
        if (k + 1 < out.size()) out[k].wait_after = out[k + 1].first_t - out[k].last_t;
    }
    return out;
}

}  // namespace rockdem::analysis
