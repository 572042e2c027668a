#include "export/run_export.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "projection/run_projection.hpp"
#include "export/clamp_membership.hpp"
#include "export/frame_columns.hpp"
#include "export/vtk_writer.hpp"

namespace rockdem::exporter {

namespace fs = std::filesystem;

std::vector<double> frame_levels(double strain_end, int frames) {
    if (frames < 1 || frames > kMaxFrames)
        throw ExportInputError("frames: " + std::to_string(frames) + " is not in 1.." + std::to_string(kMaxFrames));
    if (!(strain_end > 0)) throw ExportInputError("frames need a final strain > 0");
    std::vector<double> levels(static_cast<std::size_t>(frames));
    for (int k = 0; k < frames; ++k) levels[k] = k + 1 == frames ? strain_end : strain_end * (k + 1) / frames;
    return levels;
}

namespace {

// What became of each beam by the end of the run.
struct BeamFates {
    std::vector<int64_t> broken_step;   ///< −1: never broken
    std::vector<double> broken_strain;  ///< −1: never broken
    std::vector<int32_t> broken_per_particle;
    int64_t broken = 0;

    BeamFates(std::size_t beams, std::size_t particles)
        : broken_step(beams, -1), broken_strain(beams, -1.0), broken_per_particle(particles, 0) {}

    void record(const Sample& s, int64_t seq, int32_t beam, int64_t step, double strain) {
        if (beam < 0 || static_cast<std::size_t>(beam) >= s.bonds.size())
            throw std::runtime_error("event seq " + std::to_string(seq) + " names beam " + std::to_string(beam) +
                                     ", but the sample has " + std::to_string(s.bonds.size()));
        if (broken_step[beam] >= 0) return;  // a beam breaks once; keep its first record
        broken_step[beam] = step;
        broken_strain[beam] = strain;
        ++broken_per_particle[s.bonds[beam].i];
        ++broken_per_particle[s.bonds[beam].j];
        ++broken;
    }
};

// Writes `path` through a temporary name, so a failure never leaves a truncated file behind.
void write_file(const fs::path& path, const std::function<void(std::ostream&)>& body) {
    const fs::path part = path.string() + ".part";
    {
        std::ofstream out(part, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error("cannot write " + part.string());
        try {
            body(out);
        } catch (...) {
            out.close();
            std::error_code ec;
            fs::remove(part, ec);
            throw;
        }
        out.close();
        if (!out) throw std::runtime_error("writing " + part.string() + " failed");
    }
    fs::rename(part, path);
}

void write_sample(std::ostream& os, const Sample& s, const std::optional<std::vector<uint8_t>>& clamped,
                  const BeamFates& fates) {
    const auto n = static_cast<int64_t>(s.size());
    std::vector<int32_t> beams_at_start(s.size(), 0);
    for (const Bond& b : s.bonds) ++beams_at_start[b.i], ++beams_at_start[b.j];
    vtk::VtuWriter w(os, n, n);
    w.begin_point_data();
    w.begin_array("radius", vtk::DataType::Float64);
    for (double r : s.radius) w.add(r);
    w.end_array();
    w.begin_array("id", vtk::DataType::Int64);
    for (int64_t q = 0; q < n; ++q) w.add(q);
    w.end_array();
    if (clamped) {
        w.begin_array("clamped", vtk::DataType::UInt8);
        for (uint8_t c : *clamped) w.add(static_cast<int64_t>(c));
        w.end_array();
    }
    w.begin_array("beams", vtk::DataType::Int32);
    for (int32_t b : beams_at_start) w.add(b);
    w.end_array();
    w.begin_array("broken", vtk::DataType::Int32);
    for (int32_t b : fates.broken_per_particle) w.add(b);
    w.end_array();
    w.begin_points();
    for (const Vec3& p : s.position) w.add(p.x), w.add(p.y), w.add(p.z);
    w.end_array();
    w.write_vertex_cells();
    w.finish();
}

void write_beams(std::ostream& os, const Sample& s, const BeamFates& fates) {
    const auto n = static_cast<int64_t>(s.size());
    const auto b = static_cast<int64_t>(s.bonds.size());
    vtk::VtuWriter w(os, n, b);
    w.begin_point_data();
    w.begin_array("id", vtk::DataType::Int64);
    for (int64_t q = 0; q < n; ++q) w.add(q);
    w.end_array();
    w.begin_cell_data();
    w.begin_array("id", vtk::DataType::Int64);
    for (int64_t k = 0; k < b; ++k) w.add(k);
    w.end_array();
    w.begin_array("rest_length", vtk::DataType::Float64);
    for (const Bond& bond : s.bonds) w.add(bond.rest_length);
    w.end_array();
    w.begin_array("radius", vtk::DataType::Float64);
    for (const Bond& bond : s.bonds) w.add(bond.radius);
    w.end_array();
    w.begin_array("broken_step", vtk::DataType::Int64);
    for (int64_t step : fates.broken_step) w.add(step);
    w.end_array();
    w.begin_array("broken_strain", vtk::DataType::Float64);
    for (double e : fates.broken_strain) w.add(e);
    w.end_array();
    w.begin_points();
    for (const Vec3& p : s.position) w.add(p.x), w.add(p.y), w.add(p.z);
    w.end_array();
    w.write_uniform_cells(vtk::CellType::line, 2, [&](int64_t c, int k) -> int64_t {
        return k == 0 ? s.bonds[c].i : s.bonds[c].j;
    });
    w.finish();
}

// The largest strain the run reached: its curve's or its last event's (strain never decreases).
double final_strain(const store::Store& store, int64_t run_id, int64_t events) {
    double end = 0;
    for (const auto& c : store.load_curve(run_id)) end = std::max(end, c.strain);
    if (events > 0) {
        const auto last = store.load_events(run_id, events - 1, 1);
        if (!last.empty() && last[0].strain) end = std::max(end, *last[0].strain);
    }
    return end;
}

// Index of the burst holding time t: bursts are disjoint [first_t, last_t] ranges in order.
int64_t burst_of(const std::vector<analysis::Burst>& bursts, double t) {
    auto it = std::upper_bound(bursts.begin(), bursts.end(), t,
                               [](double v, const analysis::Burst& b) { return v < b.first_t; });
    if (it == bursts.begin()) return -1;
    --it;
    return t <= it->last_t ? it->index : -1;
}

FrameEvent frame_event(const store::StoredBreak& e, int64_t burst) {
    FrameEvent f;
    f.seq = e.seq;
    f.step = static_cast<int64_t>(e.t);
    f.beam = e.beam_id ? *e.beam_id : -1;
    f.x = e.x, f.y = e.y, f.z = e.z;
    f.strain = *e.strain;
    f.energy = e.energy;
    if (e.mode) f.dominant = *e.mode == BreakMode::bend ? kBend : kStretch;
    if (e.clamped) f.clamped = *e.clamped ? 1 : 0;
    f.burst = burst;
    return f;
}

std::string frame_name(std::size_t k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "breaks_%04zu.vtu", k);
    return buf;
}

}  // namespace

ExportSummary export_run_vtk(store::Store& store, int64_t run_id, const fs::path& dir, const ExportOptions& options) {
    const std::string where = " in " + store.path().string();
    const auto run = store.get_run(run_id);
    if (!run) throw ExportInputError("no run with id " + std::to_string(run_id) + where);
    if (run->kind == store::RunKind::imported)
        throw ExportInputError("run " + std::to_string(run_id) + " is an imported catalogue: it has no sample and no strain to export");
    if (!run->sample_id)
        throw ExportInputError("run " + std::to_string(run_id) + " (" + store::name(run->status) + ") has no sample yet");
    if (options.frames < 1 || options.frames > kMaxFrames)
        throw ExportInputError("frames: " + std::to_string(options.frames) + " is not in 1.." + std::to_string(kMaxFrames));

    // Events appended meanwhile (a running run) are left for the next export.
    const int64_t n_events = store.count_events(run_id);
    ExportSummary out;
    out.strain_end = final_strain(store, run_id, n_events);
    if (!(out.strain_end > 0))
        throw ExportInputError("run " + std::to_string(run_id) + " has reached no strain yet (no curve point or break event with strain > 0)");
    out.levels = frame_levels(out.strain_end, options.frames);

    const Sample sample = store.load_sample(*run->sample_id);
    out.particles = static_cast<int64_t>(sample.size());
    out.beams = static_cast<int64_t>(sample.bonds.size());
    std::optional<std::vector<uint8_t>> clamped;
    if (auto h = clamp_thickness_of(run->config_json)) clamped = clamp_membership(sample, *h);
    out.clamped_known = clamped.has_value();

    const auto bursts = projection::run_bursts(store, run_id).bursts;

    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw ExportInputError("cannot create directory '" + dir.string() + "'" + (ec ? ": " + ec.message() : ""));

    BeamFates fates(sample.bonds.size(), sample.size());
    FrameColumns columns(dir, out.levels);
    for (int64_t after = 0; after < n_events;) {
        const auto page = store.load_events(run_id, after, std::min(options.page_events, n_events - after));
        if (page.empty()) break;
        for (const auto& e : page) {
            if (!e.strain) throw std::runtime_error("event seq " + std::to_string(e.seq) + " of run " + std::to_string(run_id) + " has no strain");
            if (e.beam_id) fates.record(sample, e.seq, *e.beam_id, static_cast<int64_t>(e.t), *e.strain);
            columns.add(frame_event(e, burst_of(bursts, e.t)));
        }
        after = page.back().seq;
    }
    columns.finish();
    if (options.max_frame_bytes > 0) {
        std::uint64_t bytes = 0;
        for (std::size_t k = 0; k < columns.frames(); ++k) bytes += columns.frame_bytes(k);
        if (bytes > options.max_frame_bytes)
            throw ExportBudgetError(std::to_string(options.frames) + " frames of this run's " +
                                        std::to_string(columns.events()) + " break events would write about " +
                                        std::to_string(bytes >> 20) + " MiB of frames, more than the " +
                                        std::to_string(options.max_frame_bytes >> 20) + " MiB allowed; ask for fewer frames",
                                    bytes);
    }
    out.events = columns.events();
    out.broken_beams = fates.broken;

    const fs::path sample_path = dir / "sample.vtu", beams_path = dir / "beams.vtu", pvd_path = dir / "breaks.pvd";
    write_file(sample_path, [&](std::ostream& os) { write_sample(os, sample, clamped, fates); });
    out.files.push_back(sample_path);
    write_file(beams_path, [&](std::ostream& os) { write_beams(os, sample, fates); });
    out.files.push_back(beams_path);
    std::vector<vtk::PvdEntry> entries;
    for (std::size_t k = 0; k < columns.frames(); ++k) {
        const fs::path p = dir / frame_name(k);
        write_file(p, [&](std::ostream& os) { columns.write_frame(k, os); });
        out.files.push_back(p);
        out.frame_events.push_back(columns.frame_events(k));
        entries.push_back({columns.level(k), frame_name(k)});
    }
    write_file(pvd_path, [&](std::ostream& os) { vtk::write_pvd(os, entries); });
    out.files.push_back(pvd_path);
    return out;
}

}  // namespace rockdem::exporter
