#include "jobs/json_views.hpp"

#include "export/clamp_membership.hpp"
#include "rockdem/enum_names.hpp"

namespace rockdem::jobs {

namespace {

template <class T>
nlohmann::json or_null(const std::optional<T>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// Stored configurations are JSON text (the schema checks json_valid); served as objects.
nlohmann::json config_value(const std::string& text) {
    auto doc = nlohmann::json::parse(text, nullptr, false);
    return doc.is_discarded() ? nlohmann::json(text) : doc;
}

}  // namespace

nlohmann::json job_json(const store::JobRecord& job) {
    nlohmann::json progress = {{"phase", job.progress.phase.empty() ? nlohmann::json(nullptr) : nlohmann::json(job.progress.phase)},
                               {"step", job.progress.step},
                               {"strain", job.progress.strain},
                               {"fraction", job.progress.fraction}};
    return {{"id", job.id},
            {"state", store::name(job.state)},
            {"run_id", or_null(job.run_id)},
            {"progress", progress},
            {"error", or_null(job.error)},
            {"config", config_value(job.config_json)},
            {"created_at", job.created_at},
            {"started_at", or_null(job.started_at)},
            {"finished_at", or_null(job.finished_at)},
            {"attempts", job.attempts},
            {"cancel_requested", job.cancel_requested}};
}

nlohmann::json run_json(const store::RunRecord& run, const std::optional<store::SampleRecord>& sample,
                        std::optional<int64_t> bursts) {
    nlohmann::json sample_json = nullptr;
    if (sample) {
        sample_json = {{"id", sample->id},
                       {"seed", sample->seed},
                       {"particles", sample->figures.particles},
                       {"beams", sample->figures.beams},
                       {"porosity", sample->figures.porosity},
                       {"mean_contacts", sample->figures.mean_contacts},
                       {"diameter", sample->diameter},
                       {"height", sample->height},
                       {"final_height", sample->figures.final_height},
                       {"method", sample->figures.method},
                       {"reused", run.sample_reused}};
    }
    nlohmann::json time_json = nullptr;
    if (run.time_scale) {
        const TimeScale& t = *run.time_scale;
        time_json = {{"mode", name_of(t.mode)},
                     {"dt", t.dt},
                     {"strain_per_step", t.strain_per_step},
                     {"tc", t.tc_steps},
                     {"wave_speed", t.wave_speed},
                     {"wave_speed_affine", t.wave_speed_affine},
                     {"crossing_steps", t.crossing_steps},
                     {"q_h", t.q_h},
                     {"driving", name_of(t.driving())},
                     {"hold_steps", t.hold_steps},
                     {"held_steps", or_null(run.held_steps)}};
    }
    const auto& p = run.provenance;
    // The clamped layers' thickness h_cl the run loaded with (its configuration's value or the
    // default): the page draws them; null when there is no sample.
    nlohmann::json clamp = nullptr;
    if (sample)
        if (auto h = exporter::clamp_thickness_of(run.config_json)) clamp = *h;
    return {{"id", run.id},
            {"kind", store::name(run.kind)},
            {"status", store::name(run.status)},
            {"reason", or_null(run.reason)},
            {"config", config_value(run.config_json)},
            {"tc", run.tc},
            {"time_unit", run.time_unit},
            {"source", run.source},
            {"created_at", run.created_at},
            {"finished_at", or_null(run.finished_at)},
            {"sample", sample_json},
            {"clamp_thickness", clamp},
            {"peak_stress", or_null(run.peak_stress)},
            {"peak_strain", or_null(run.peak_strain)},
            {"peak_step", or_null(run.peak_step)},
            {"first_break_strain", or_null(run.first_break_strain)},
            {"final_strain", or_null(run.final_strain)},
            {"steps", run.steps},
            {"dt", or_null(run.dt)},
            {"time", time_json},
            {"break_events", run.breaks},
            {"bursts", or_null(bursts)},
            {"timings", {{"prepare_seconds", or_null(run.prepare_seconds)},
                         {"load_seconds", or_null(run.load_seconds)},
                         {"wall_seconds", or_null(run.wall_seconds)}}},
            {"provenance", {{"version", p.version}, {"git_commit", p.git_commit}, {"host", p.host},
                            {"pid", p.pid}, {"threads", p.threads},
                            {"build_flags", p.build_flags.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.build_flags)}}}};
}

nlohmann::json event_json(const store::StoredBreak& e) {
    return {{"seq", e.seq},
            {"t", e.t},
            {"beam_id", or_null(e.beam_id)},
            {"i", or_null(e.i)},
            {"j", or_null(e.j)},
            {"x", e.x},
            {"y", e.y},
            {"z", e.z},
            {"energy", e.energy},
            {"axial_strain", or_null(e.axial_strain)},
            {"stretch_term", or_null(e.stretch_term)},
            {"bend_term", or_null(e.bend_term)},
            {"mode", e.mode ? nlohmann::json(name_of(*e.mode)) : nlohmann::json(nullptr)},
            {"clamped", or_null(e.clamped)},
            {"strain", or_null(e.strain)}};
}

nlohmann::json curve_point_json(const store::CurveRow& c) {
    return {{"step", c.step}, {"strain", c.strain}, {"stress", c.stress}, {"broken", c.broken},
            {"stress_top", c.stress_top}, {"stress_bottom", c.stress_bottom}};
}

}  // namespace rockdem::jobs
