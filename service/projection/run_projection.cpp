#include "projection/run_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace rockdem::projection {

using namespace rockdem::analysis;

UnknownRun::UnknownRun(int64_t id) : std::invalid_argument("no run with id " + std::to_string(id)), run_id(id) {}

namespace {
store::RunRecord require_run(const store::Store& store, int64_t run_id) {
    auto run = store.get_run(run_id);
    if (!run) throw UnknownRun(run_id);
    return *run;
}

// The breaks the onset counts against: those of the pre-peak bursts, or all without a peak.
int64_t pre_peak_breaks(std::span<const Burst> bursts) {
    int64_t n = 0;
    for (const auto& b : bursts)
        if (!b.phase || *b.phase == BurstPhase::pre) n += b.size;
    return n;
}

EventPoint event_point(const store::StoredBreak& e) {
    return {e.t, e.x, e.y, e.z, e.energy, e.strain.value_or(std::numeric_limits<double>::quiet_NaN())};
}

/// Each run's correlation time: `tc` where given, else the run's own (every id must be a run).
std::vector<double> tc_of_runs(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc) {
    std::vector<double> out;
    for (int64_t id : run_ids) {
        const auto run = require_run(store, id);
        out.push_back(tc.value_or(run.tc));
    }
    return out;
}

/// The t_c all runs share, or null where they differ (or there is none).
nlohmann::json common_tc(const std::vector<double>& tcs) {
    if (tcs.empty() || std::any_of(tcs.begin(), tcs.end(), [&](double t) { return t != tcs.front(); })) return nullptr;
    return tcs.front();
}

}  // namespace

store::BurstRow to_row(const Burst& b) {
    store::BurstRow r;
    r.idx = b.index;
    r.first_t = b.first_t, r.last_t = b.last_t;
    r.size = b.size;
    r.energy = b.energy;
    r.duration = b.duration;
    r.wait_before = b.wait_before, r.wait_after = b.wait_after;
    r.x = b.x, r.y = b.y, r.z = b.z;
    if (std::isfinite(b.strain)) r.strain = b.strain;
    if (b.phase) r.phase = phase_name(*b.phase);
    return r;
}

Burst from_row(const store::BurstRow& r) {
    Burst b;
    b.index = r.idx;
    b.first_t = r.first_t, b.last_t = r.last_t;
    b.size = r.size;
    b.energy = r.energy;
    b.duration = r.duration;
    b.wait_before = r.wait_before, b.wait_after = r.wait_after;
    b.x = r.x, b.y = r.y, b.z = r.z;
    b.strain = r.strain.value_or(std::numeric_limits<double>::quiet_NaN());
    if (r.phase) b.phase = *r.phase == phase_name(BurstPhase::pre) ? BurstPhase::pre : BurstPhase::post;
    return b;
}

std::vector<EventPoint> load_event_points(const store::Store& store, int64_t run_id) {
    require_run(store, run_id);
    auto stored = store.load_events(run_id);
    std::vector<EventPoint> out;
    out.reserve(stored.size());
    for (const auto& e : stored) out.push_back(event_point(e));
    return out;
}

std::optional<Peak> load_peak(const store::Store& store, int64_t run_id) {
    // The stored peak when the run has one (the engine's, or the store's from the same
    // definition); a run still going is split at the peak of its curve so far.
    if (auto run = store.get_run(run_id); run && run->peak_step && run->peak_strain && run->peak_stress)
        return Peak{*run->peak_step, *run->peak_strain, *run->peak_stress};
    auto stored = store.load_curve(run_id);
    std::vector<CurveRow> curve;
    curve.reserve(stored.size());
    for (const auto& c : stored) curve.push_back({c.step, c.strain, c.stress});
    return find_peak(curve);
}

namespace {
// The events without the clamp-adjacent breaks, counting what was removed and what carries
// no flag (a simulated run's NULL; imported catalogues have no platens and are not counted).
std::vector<EventPoint> unclamped_event_points(const store::Store& store, int64_t run_id, bool simulated,
                                               RunBursts& out) {
    auto stored = store.load_events(run_id);
    std::vector<EventPoint> points;
    points.reserve(stored.size());
    for (const auto& e : stored) {
        if (e.clamped.value_or(false)) {
            ++out.clamped_excluded;
            continue;
        }
        if (simulated && !e.clamped) ++out.clamped_unknown;
        points.push_back(event_point(e));
    }
    return points;
}
}  // namespace

namespace {
void check_positive(const char* name, const std::optional<double>& v) {
    if (v && (!(*v > 0) || !std::isfinite(*v)))
        throw std::invalid_argument(std::string(name) + " = " + std::to_string(*v) + " must be a finite number > 0");
}

// Bursts linked in space by `rc` (none: temporal), without shapes.
BurstOptions linked_by(std::optional<double> rc) {
    BurstOptions o;
    o.rc = rc;
    return o;
}

// The bursts of `points` under (tc, options), with their shapes when asked for.
std::vector<Burst> cut_bursts(std::span<const EventPoint> points, double tc, const std::optional<Peak>& peak,
                              const BurstOptions& options) {
    const BurstDefinition def{tc, options.rc};
    auto bursts = find_bursts(points, def, peak);
    if (options.shapes) add_burst_shapes(points, burst_labels(points, def), bursts, options.link);
    return bursts;
}
}  // namespace

RunBursts run_bursts(store::Store& store, int64_t run_id, std::optional<double> tc_opt, ClampedBreaks clamped,
                     const BurstOptions& options) {
    const auto run = require_run(store, run_id);
    const double tc = tc_opt.value_or(run.tc);
    check_positive("tc", tc);
    check_positive("rc", options.rc);
    check_positive("link", options.link);
    RunBursts out;
    out.run_id = run_id;
    out.tc = tc;
    out.options = options;
    out.peak = load_peak(store, run_id);
    if (run.sample_id)
        if (auto s = store.get_sample(*run.sample_id)) out.geometry = SampleGeometry{s->diameter, s->height};

    // The onset reads the first breaks of the same events the bursts were cut from.
    auto set_onset = [&](std::span<const EventPoint> points) {
        const int64_t pre = pre_peak_breaks(out.bursts);
        const auto k = std::min<std::size_t>(points.size(), static_cast<std::size_t>(onset_breaks_needed(pre)));
        out.onset = find_onset(points.first(k), pre);
    };
    if (clamped == ClampedBreaks::exclude) {
        const auto points = unclamped_event_points(store, run_id, run.kind == store::RunKind::simulated, out);
        out.bursts = cut_bursts(points, tc, out.peak, options);
        set_onset(points);
        return out;
    }
    if (options.rc) {  // the cache holds temporal bursts only
        const auto points = load_event_points(store, run_id);
        out.bursts = cut_bursts(points, tc, out.peak, options);
        set_onset(points);
        return out;
    }

    // A queued or running run still gains events: its bursts are never cached.
    const bool finished = run.status != store::RunStatus::queued && run.status != store::RunStatus::running;
    const int64_t events = store.count_events(run_id);
    if (finished) {
        if (auto cached = store.load_bursts(run_id, tc)) {
            int64_t covered = 0;
            for (const auto& r : *cached) covered += r.size;
            if (covered == events) {
                out.bursts.reserve(cached->size());
                for (const auto& r : *cached) out.bursts.push_back(from_row(r));
                if (options.shapes) {
                    // The shapes come from the events: the cache does not hold them.
                    const auto points = load_event_points(store, run_id);
                    add_burst_shapes(points, burst_labels(points, {tc, std::nullopt}), out.bursts, options.link);
                    set_onset(points);
                } else {
                    // Only the first breaks are read (events are stored in time order).
                    std::vector<EventPoint> first;
                    for (const auto& e : store.load_events(run_id, 0, onset_breaks_needed(pre_peak_breaks(out.bursts))))
                        first.push_back(event_point(e));
                    set_onset(first);
                }
                return out;
            }
        }
    }
    const auto points = load_event_points(store, run_id);
    out.bursts = cut_bursts(points, tc, out.peak, options);
    set_onset(points);
    if (finished && !store.read_only()) {
        std::vector<store::BurstRow> rows;
        rows.reserve(out.bursts.size());
        for (const auto& b : out.bursts) rows.push_back(to_row(b));
        store.replace_bursts(run_id, tc, rows);
    }
    return out;
}

nlohmann::json run_stats(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc,
                         const StatsOptions& options) {
    if (run_ids.empty()) throw std::invalid_argument("stats: no run given");
    const auto tcs = tc_of_runs(store, run_ids, tc);
    std::vector<RunBursts> runs;
    for (std::size_t k = 0; k < run_ids.size(); ++k)
        runs.push_back(run_bursts(store, run_ids[k], tcs[k], options.clamped, linked_by(options.rc)));
    auto out = compute_stats(runs, tcs.back(), options);
    out["tc"] = common_tc(tcs);
    out["rc"] = options.rc ? nlohmann::json(*options.rc) : nlohmann::json(nullptr);
    return out;
}

nlohmann::json run_precursors(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc,
                              const PrecursorOptions& options) {
    if (run_ids.empty()) throw std::invalid_argument("run: no run given");
    std::vector<RunBursts> bursts;
    bursts.reserve(run_ids.size());
    const auto tcs = tc_of_runs(store, run_ids, tc);
    for (std::size_t k = 0; k < run_ids.size(); ++k) bursts.push_back(run_bursts(store, run_ids[k], tcs[k]));
    std::vector<PrecursorRun> runs;
    for (const auto& b : bursts) {
        PrecursorRun r;
        r.bursts = &b;
        for (const auto& c : store.load_curve(b.run_id)) r.curve.push_back({c.step, c.strain, c.stress});
        runs.push_back(std::move(r));
    }
    auto out = compute_precursors(runs, options);
    out["tc"] = common_tc(tcs);
    return out;
}

ScalingRun scaling_run(store::Store& store, int64_t run_id, std::optional<double> tc, std::optional<double> rc) {
    const auto run = require_run(store, run_id);
    const std::string name = "run " + std::to_string(run_id);
    if (!run.sample_id) throw std::invalid_argument(name + " has no sample (imported): its particle count N is unknown");
    const auto sample = store.get_sample(*run.sample_id);
    if (!sample) throw std::invalid_argument(name + ": its sample is missing from the store");
    ScalingRun out;
    out.run_id = run_id;
    out.particles = static_cast<double>(sample->figures.particles);
    out.group_n = sample->figures.particles;
    // Runs of one configuration differ in their actual N by a few per cent (the fall packs
    // each seed differently): they are grouped by the N they were configured with.
    const auto config = nlohmann::json::parse(run.config_json, nullptr, false);
    if (config.is_object() && config.contains("sample") && config["sample"].is_object() &&
        config["sample"].contains("particles") && config["sample"]["particles"].is_number_integer())
        out.group_n = config["sample"]["particles"].get<int64_t>();
    const auto rb = run_bursts(store, run_id, tc, ClampedBreaks::include, linked_by(rc));
    if (!rb.peak) throw std::invalid_argument(name + " has no stress peak: its bursts cannot be split pre/post");
    out.peak_strain = rb.peak->strain;
    out.peak_stress = rb.peak->stress;
    for (const auto& b : rb.bursts) {
        ++out.bursts;
        out.breaks += b.size;
        if (b.phase && *b.phase == BurstPhase::pre) {
            out.pre_sizes.push_back(static_cast<double>(b.size));
        } else {
            ++out.post_bursts;
            out.post_breaks += b.size;
        }
    }
    // The onset the bursts were cut with already holds the 5th break's strain.
    if (rb.onset && std::isfinite(rb.onset->rank_strain)) out.onset_strain = rb.onset->rank_strain;
    return out;
}

nlohmann::json run_scaling(store::Store& store, std::span<const int64_t> run_ids, std::optional<double> tc,
                           std::optional<double> rc, const CollapseOptions& options) {
    const auto tcs = tc_of_runs(store, run_ids, tc);
    std::vector<ScalingRun> runs;
    for (std::size_t k = 0; k < run_ids.size(); ++k) runs.push_back(scaling_run(store, run_ids[k], tcs[k], rc));
    auto out = finite_size_scaling(runs, options);
    out["tc"] = common_tc(tcs);
    out["rc"] = rc ? nlohmann::json(*rc) : nlohmann::json(nullptr);
    return out;
}

}  // namespace rockdem::projection
