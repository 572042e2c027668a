#include "jobs/run_projection.hpp"

#include <cmath>
#include <stdexcept>

#include "analysis/peak.hpp"

namespace rockdem::jobs {

namespace {

std::vector<analysis::EventPoint> event_points(const std::vector<store::StoredBreak>& events) {
    std::vector<analysis::EventPoint> out;
    out.reserve(events.size());
    for (const auto& e : events) {
        analysis::EventPoint p;
        p.t = static_cast<int64_t>(std::llround(e.t));
        p.x = e.x;
        p.y = e.y;
        p.z = e.z;
        p.energy = e.energy;
        if (e.strain) p.strain = *e.strain;
        out.push_back(p);
    }
    return out;
}

std::optional<analysis::Peak> curve_peak(const std::vector<store::CurveRow>& rows) {
    std::vector<analysis::CurveRow> curve;
    curve.reserve(rows.size());
    for (const auto& r : rows) curve.push_back({r.step, r.strain, r.stress});
    return analysis::find_peak(curve);
}

store::BurstRow to_row(const analysis::Burst& b) {
    store::BurstRow r;
    r.idx = b.index;
    r.first_t = static_cast<double>(b.first_t);
    r.last_t = static_cast<double>(b.last_t);
    r.size = b.size;
    r.energy = b.energy;
    r.duration = static_cast<double>(b.duration);
    if (b.wait_before) r.wait_before = static_cast<double>(*b.wait_before);
    if (b.wait_after) r.wait_after = static_cast<double>(*b.wait_after);
    r.x = b.x;
    r.y = b.y;
    r.z = b.z;
    if (std::isfinite(b.strain)) r.strain = b.strain;
    if (b.phase) r.phase = analysis::phase_name(*b.phase);
    return r;
}

analysis::Burst from_row(const store::BurstRow& r) {
    analysis::Burst b;
    b.index = r.idx;
    b.first_t = static_cast<int64_t>(std::llround(r.first_t));
    b.last_t = static_cast<int64_t>(std::llround(r.last_t));
    b.size = r.size;
    b.energy = r.energy;
    b.duration = static_cast<int64_t>(std::llround(r.duration));
    if (r.wait_before) b.wait_before = static_cast<int64_t>(std::llround(*r.wait_before));
    if (r.wait_after) b.wait_after = static_cast<int64_t>(std::llround(*r.wait_after));
    b.x = r.x;
    b.y = r.y;
    b.z = r.z;
    b.strain = r.strain ? *r.strain : std::nan("");
    if (r.phase) b.phase = *r.phase == "pre" ? analysis::BurstPhase::pre : analysis::BurstPhase::post;
    return b;
}

}  // namespace

std::optional<analysis::Peak> run_peak(const store::Store& reader, const store::RunRecord& run) {
    if (run.kind != store::RunKind::simulated) return std::nullopt;
    return curve_peak(reader.load_curve(run.id));
}

int64_t default_tc(const store::RunRecord& run) {
    return std::max<int64_t>(1, static_cast<int64_t>(std::ceil(run.tc)));
}

std::vector<analysis::Burst> run_bursts(const store::Store& reader, store::Store* cache, const store::RunRecord& run,
                                        int64_t tc) {
    if (tc < 1) throw std::invalid_argument("tc must be at least 1, got " + std::to_string(tc));
    // A queued or running run still gains events: never cache its bursts.
    const bool final = run.status != store::RunStatus::queued && run.status != store::RunStatus::running;
    const double key = static_cast<double>(tc);
    if (final && cache) {
        if (auto rows = cache->load_bursts(run.id, key)) {
            std::vector<analysis::Burst> out;
            out.reserve(rows->size());
            for (const auto& r : *rows) out.push_back(from_row(r));
            return out;
        }
    }
    auto events = event_points(reader.load_events(run.id));
    auto bursts = analysis::find_bursts(events, tc, run_peak(reader, run));
    if (final && cache) {
        std::vector<store::BurstRow> rows;
        rows.reserve(bursts.size());
        for (const auto& b : bursts) rows.push_back(to_row(b));
        cache->replace_bursts(run.id, key, rows);
    }
    return bursts;
}

}  // namespace rockdem::jobs
