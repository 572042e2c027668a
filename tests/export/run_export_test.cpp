// export_run_vtk on a planted run: every file read back and compared with what was planted.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "export/export_fixture.hpp"
#include "export/frame_columns.hpp"
#include "export/run_export.hpp"
#include "export/vtu_read.hpp"
#include "store/store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::exporter;
using namespace rockdem::exporter::test;

TEST_CASE("frame levels are evenly spaced up to the final strain, the last exactly at it", "[export]") {
    const auto l = frame_levels(0x1p-9, 4);
    CHECK(l == std::vector<double>{0x1p-11, 0x1p-10, 3 * 0x1p-11, 0x1p-9});
    CHECK(frame_levels(0.3, 3).back() == 0.3);
    CHECK_THROWS_AS(frame_levels(0.3, 0), ExportInputError);
    CHECK_THROWS_AS(frame_levels(0, 5), ExportInputError);
}

TEST_CASE("FrameColumns: frame k is the events with strain at most its level, and strain must not decrease", "[export]") {
    store::test::TempDir dir;
    FrameColumns c(dir.path(), {1.0, 2.0, 3.0});
    auto ev = [](int64_t seq, double strain) {
        FrameEvent e;
        e.seq = seq;
        e.step = seq;
        e.strain = strain;
        e.x = static_cast<double>(seq);
        return e;
    };
    c.add(ev(1, 0.5));
    c.add(ev(2, 1.0));   // on the level: in frame 0
    c.add(ev(3, 1.5));
    CHECK_THROWS_WITH(c.add(ev(4, 1.25)), Catch::Contains("seq 4"));
    c.finish();
    CHECK(c.frame_events(0) == 2);
    CHECK(c.frame_events(1) == 3);
    CHECK(c.frame_events(2) == 3);
    std::ostringstream os;
    c.write_frame(0, os);
    CHECK(array(section(os.str(), "PointData"), "seq") == std::vector<double>{1, 2});
    CHECK(array(section(os.str(), "Points"), "Points") == std::vector<double>{1, 0, 0, 2, 0, 0});
}

TEST_CASE("export_run_vtk writes the planted sample, beams and cumulative break frames", "[export][store]") {
    store::test::TempDir dir;
    const auto db = dir / "planted.sqlite";
    const int64_t run = make_planted_store(db);
    auto st = store::Store::open_readonly(db);
    const auto out_dir = dir / "vtk";
    const auto summary = export_run_vtk(st, run, out_dir, {.frames = 4, .page_events = 5});  // pages split steps
    const Sample sample = lattice_sample();
    const auto& planted = planted_events();

    CHECK(summary.particles == 54);
    CHECK(summary.beams == 117);
    CHECK(summary.events == 14);
    CHECK(summary.broken_beams == 14);
    CHECK(summary.clamped_known);
    CHECK(summary.strain_end == 0x1p-9);
    CHECK(summary.frame_events == std::vector<int64_t>{5, 10, 12, 14});
    CHECK(summary.files.size() == 2 + 4 + 1);
    for (const auto& f : summary.files) CHECK(well_formed(f));
    // No scratch or partial files are left behind.
    CHECK(std::distance(std::filesystem::directory_iterator(out_dir), std::filesystem::directory_iterator()) == 7);

    // sample.vtu
    const std::string sx = read_text(out_dir / "sample.vtu");
    CHECK(attribute_int(sx, "NumberOfPoints") == 54);
    CHECK(attribute_int(sx, "NumberOfCells") == 54);
    const auto pd = section(sx, "PointData");
    CHECK(array(pd, "radius")[2] == sample.radius[2]);
    CHECK(array(pd, "id")[53] == 53);
    const auto clamped = array(pd, "clamped");
    CHECK(std::count(clamped.begin(), clamped.end(), 1.0) == 18);
    // Corner particle 0 has 3 lattice neighbours, the centre of a middle layer (x=y=1, z row 2) 6.
    CHECK(array(pd, "beams")[0] == 3);
    CHECK(array(pd, "beams")[1 + 3 * (1 + 3 * 2)] == 6);
    std::vector<double> broken(54, 0);
    for (const auto& p : planted) ++broken[sample.bonds[p.beam].i], ++broken[sample.bonds[p.beam].j];
    CHECK(array(pd, "broken") == broken);
    const auto pts = array(section(sx, "Points"), "Points");
    CHECK(pts[3 * 53 + 2] == 11.0);

    // beams.vtu
    const std::string bx = read_text(out_dir / "beams.vtu");
    CHECK(attribute_int(bx, "NumberOfPoints") == 54);
    CHECK(attribute_int(bx, "NumberOfCells") == 117);
    const auto cd = section(bx, "CellData");
    const auto conn = array(section(bx, "Cells"), "connectivity");
    REQUIRE(conn.size() == 2 * 117);
    CHECK(conn[2 * 31] == sample.bonds[31].i);
    CHECK(conn[2 * 31 + 1] == sample.bonds[31].j);
    const auto bstep = array(cd, "broken_step");
    const auto bstrain = array(cd, "broken_strain");
    CHECK(bstep[31] == 210);
    CHECK(bstrain[31] == 210 * kStrainPerStep);
    CHECK(bstep[0] == -1);
    CHECK(bstrain[0] == -1);
    CHECK(std::count_if(bstep.begin(), bstep.end(), [](double s) { return s >= 0; }) == 14);
    CHECK(array(cd, "radius")[5] == sample.bonds[5].radius);
    CHECK(array(cd, "rest_length")[116] == 2.0);

    // breaks.pvd and the frames
    const auto pvd = pvd_entries(read_text(out_dir / "breaks.pvd"));
    REQUIRE(pvd.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
        CHECK(pvd[k].timestep == summary.levels[k]);
        const std::string fx = read_text(out_dir / pvd[k].file);
        const auto fd = section(fx, "PointData");
        const auto steps = array(fd, "step");
        const auto strains = array(fd, "strain");
        std::vector<double> expected;
        for (const auto& p : planted)
            if (p.step * kStrainPerStep <= pvd[k].timestep) expected.push_back(static_cast<double>(p.step));
        CHECK(steps == expected);
        CHECK(attribute_int(fx, "NumberOfPoints") == static_cast<long long>(expected.size()));
        for (double e : strains) CHECK(e <= pvd[k].timestep);
    }
    CHECK(pvd[0].file == "breaks_0000.vtu");
    CHECK(pvd[3].file == "breaks_0003.vtu");

    // The event of beam 20 (step 128, exactly on frame 0's level) and every field of the last frame.
    const std::string f0 = read_text(out_dir / "breaks_0000.vtu");
    CHECK(array(section(f0, "PointData"), "beam").back() == 20);
    const Vec3 a = sample.position[sample.bonds[20].i], b = sample.position[sample.bonds[20].j];
    const auto p0 = array(section(f0, "Points"), "Points");
    CHECK(p0[3 * 4 + 0] == (a.x + b.x) / 2);
    CHECK(p0[3 * 4 + 1] == (a.y + b.y) / 2);
    CHECK(p0[3 * 4 + 2] == (a.z + b.z) / 2);
    const auto last = section(read_text(out_dir / "breaks_0003.vtu"), "PointData");
    const auto burst = array(last, "burst"), dominant = array(last, "dominant"), cl = array(last, "clamped");
    const auto energy = array(last, "energy"), seq = array(last, "seq");
    for (std::size_t k = 0; k < planted.size(); ++k) {
        CHECK(burst[k] == planted[k].burst);
        CHECK(dominant[k] == (planted[k].beam % 2 ? 1.0 : 0.0));  // kBend, kStretch
        CHECK(cl[k] == (sample.bonds[planted[k].beam].i < 9 ? 1 : 0));
        CHECK(energy[k] == 0.5 + 0x1p-10 * planted[k].step);
        CHECK(seq[k] == static_cast<double>(k + 1));
    }
}

TEST_CASE("export_run_vtk refuses unknown and imported runs", "[export][store]") {
    store::test::TempDir dir;
    const auto db = dir / "x.sqlite";
    make_planted_store(db);
    int64_t imported = 0;
    {
        auto st = store::Store::open(db);
        store::NewRun r;
        r.kind = store::RunKind::imported;
        r.tc = 1;
        r.source = "ae.csv";
        std::vector<store::ImportedEvent> rows = {{1, 0, 0, 0, 1}};
        imported = st.create_imported_run(r, rows);
    }
    auto st = store::Store::open_readonly(db);
    CHECK_THROWS_WITH(export_run_vtk(st, 99, dir / "v"), Catch::Contains("no run with id 99"));
    CHECK_THROWS_WITH(export_run_vtk(st, imported, dir / "v"), Catch::Contains("imported"));
    CHECK_THROWS_AS(export_run_vtk(st, 1, dir / "v", {.frames = 0}), ExportInputError);
}
