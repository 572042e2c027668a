#pragma once
// A store with one simulated run whose every exported value is known by construction: a
// 3 × 3 × 6 lattice sample (54 particles, 117 beams along the lattice edges), clamp layers one
// particle row thick, a curve to step 512 and 14 planted break events. Strain = step · 2^-18
// (dyadic: exact in text and arithmetic), so the run ends at ε_end = 2^-9 and K = 4 frames sit
// at steps 128, 256, 384, 512. Bursts at the run's tc = 25 are planted by their step gaps.
#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/sample.hpp"
#include "store/store.hpp"
#include "store/store_writer.hpp"

namespace rockdem::exporter::test {

inline constexpr double kStrainPerStep = 0x1p-18;
/// h_cl of the planted run: only the lowest and the highest row of particles are clamped.
inline constexpr double kClampThickness = 1.5;

struct PlantedEvent {
    int64_t step;
    int32_t beam;
    int64_t burst;      ///< its burst index at tc = 25
};

/// Steps and beams (sorted by beam within a step, as the engine emits them). Bursts: steps
/// {60, 60, 61, 70}, {128}, {200, 210, 210, 220}, {256}, {300, 301}, {400}, {500}.
inline const std::vector<PlantedEvent>& planted_events() {
    static const std::vector<PlantedEvent> e = {
        {60, 3, 0},   {60, 7, 0},   {61, 10, 0},  {70, 12, 0},  {128, 20, 1}, {200, 30, 2}, {210, 31, 2},
        {210, 32, 2}, {220, 40, 2}, {256, 50, 3}, {300, 60, 4}, {301, 61, 4}, {400, 70, 5}, {500, 80, 6},
    };
    return e;
}

/// The lattice: spacing 2, z rows 1, 3, …, 11; radius 1 + 0.01·(q mod 3).
inline Sample lattice_sample() {
    Sample s;
    const int nx = 3, ny = 3, nz = 6;
    auto id = [&](int x, int y, int z) { return static_cast<int32_t>(x + nx * (y + ny * z)); };
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                s.position.push_back({2.0 * x, 2.0 * y, 1.0 + 2.0 * z});
                s.radius.push_back(1.0 + 0.01 * (id(x, y, z) % 3));
            }
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                const int32_t q = id(x, y, z);
                if (x + 1 < nx) s.bonds.push_back({q, id(x + 1, y, z), 2.0, 0.5 + 0.001 * static_cast<double>(s.bonds.size())});
                if (y + 1 < ny) s.bonds.push_back({q, id(x, y + 1, z), 2.0, 0.5 + 0.001 * static_cast<double>(s.bonds.size())});
                if (z + 1 < nz) s.bonds.push_back({q, id(x, y, z + 1), 2.0, 0.5 + 0.001 * static_cast<double>(s.bonds.size())});
            }
    s.diameter = 8;
    s.height = 12;
    auto& f = s.figures;
    f.particles = static_cast<int64_t>(s.size());
    f.beams = static_cast<int64_t>(s.bonds.size());
    f.porosity = 0.5;
    f.mean_contacts = 2.0 * f.beams / f.particles;
    f.contact_histogram = {0, 0, 0, 8, 20, 26};
    f.radius_bin_edges = {1.0, 2.0};
    f.radius_density = {1.0};
    f.radius_target = {1.0};
    f.final_height = 12.02;
    f.method = "geometric";
    return s;
}

/// The planted event as the engine would record it: midpoint between the beam's particles.
inline BreakEvent planted_break(const Sample& s, const PlantedEvent& p) {
    BreakEvent e;
    e.step = p.step;
    e.beam_id = p.beam;
    e.i = s.bonds[p.beam].i;
    e.j = s.bonds[p.beam].j;
    const Vec3 a = s.position[e.i], b = s.position[e.j];
    e.midpoint = {(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2};
    e.energy = 0.5 + 0x1p-10 * static_cast<double>(p.step);
    e.energy_axial = e.energy;
    e.mode = p.beam % 2 ? BreakMode::bend : BreakMode::stretch;
    e.clamped = e.i < 9;  // one end in the bottom row
    e.strain = kStrainPerStep * static_cast<double>(p.step);
    return e;
}

/// Writes the planted sample and run into a new store at `path`; returns the run id.
inline int64_t make_planted_store(const std::filesystem::path& path) {
    auto st = store::Store::open(path);
    const Sample sample = lattice_sample();
    const int64_t sample_id = st.save_sample("lattice", 1, R"({"particles":54})", sample);
    store::NewRun run;
    run.sample_id = sample_id;
    run.config_json = R"({"seed":1,"loading":{"clamp_thickness":1.5}})";
    run.tc = 25;
    run.threads = 1;
    run.dt = 0.1;
    const int64_t run_id = st.begin_run(run);
    {
        store::StoreWriter w(path, run_id);
        for (int64_t step = 0; step <= 512; step += 16) {
            CurvePoint c;
            c.step = step;
            c.strain = kStrainPerStep * static_cast<double>(step);
            c.stress = 1e-4 * static_cast<double>(step);
            w.on_curve(c);
        }
        const auto& planted = planted_events();
        for (std::size_t k = 0; k < planted.size();) {
            std::vector<BreakEvent> same_step;
            const int64_t step = planted[k].step;
            for (; k < planted.size() && planted[k].step == step; ++k) same_step.push_back(planted_break(sample, planted[k]));
            w.on_breaks(same_step);
        }
        w.close();
    }
    st.finish_run(run_id, {});
    return run_id;
}

}  // namespace rockdem::exporter::test
