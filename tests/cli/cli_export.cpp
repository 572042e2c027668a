// `rockdem export` through the real binary on a planted store: the files it writes parse back
// to the planted sample and events, and bad input exits 2 naming what was wrong.
#include <catch2/catch.hpp>

#include "shell_command.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include "export/export_fixture.hpp"
#include "export/vtu_read.hpp"
#include "store/store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::exporter::test;

namespace {
struct Result {
    int code;
    std::string out, err;
};

Result rockdem_in(const std::filesystem::path& dir, const std::string& args) {
    const std::string err_file = (dir / "stderr.txt").string();
    const auto r = rockdem::test::run_shell("cd '" + dir.string() + "' && " + ROCKDEM_BINARY + " " + args + " 2>'" +
                                            err_file + "'");
    return {r.code, r.out, read_text(err_file)};
}
}  // namespace

TEST_CASE("rockdem export writes sample, beams, K break frames and a pvd ParaView can animate", "[cli][export]") {
    store::test::TempDir dir;
    const int64_t run = make_planted_store(dir / "rockdem.sqlite");
    auto r = rockdem_in(dir.path(), "export --run " + std::to_string(run) + " --vtk out --frames 4");
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("54 particles") != std::string::npos);
    CHECK(r.out.find("117 beams, 14 broken") != std::string::npos);
    CHECK(r.out.find("14 break events") != std::string::npos);

    const auto out = dir / "out";
    const std::string sx = read_text(out / "sample.vtu");
    CHECK(attribute_int(sx, "NumberOfPoints") == 54);
    const std::string bx = read_text(out / "beams.vtu");
    CHECK(attribute_int(bx, "NumberOfCells") == 117);
    CHECK(array(section(bx, "CellData"), "broken_step")[50] == 256);   // planted: beam 50 breaks at step 256

    const auto pvd = pvd_entries(read_text(out / "breaks.pvd"));
    REQUIRE(pvd.size() == 4);
    for (std::size_t k = 1; k < pvd.size(); ++k) CHECK(pvd[k].timestep > pvd[k - 1].timestep);
    CHECK(pvd.back().timestep == 0x1p-9);
    const std::size_t expected[] = {5, 10, 12, 14};
    for (std::size_t k = 0; k < 4; ++k) {
        const std::string fx = read_text(out / pvd[k].file);
        CHECK(attribute_int(fx, "NumberOfPoints") == static_cast<long long>(expected[k]));
        for (double e : array(section(fx, "PointData"), "strain")) CHECK(e <= pvd[k].timestep);
    }
    // Beam 50's event (step 256, midpoint between its particles) is the last of frame 1.
    const Sample s = lattice_sample();
    const std::string f1 = read_text(out / "breaks_0001.vtu");
    CHECK(array(section(f1, "PointData"), "step").back() == 256);
    const auto pts = array(section(f1, "Points"), "Points");
    const Vec3 a = s.position[s.bonds[50].i], b = s.position[s.bonds[50].j];
    CHECK(pts[pts.size() - 3] == (a.x + b.x) / 2);
    CHECK(pts[pts.size() - 1] == (a.z + b.z) / 2);
    CHECK(std::filesystem::exists(out / "breaks_0003.vtu"));
    CHECK_FALSE(std::filesystem::exists(out / "breaks_0004.vtu"));
    for (const char* f : {"sample.vtu", "beams.vtu", "breaks_0000.vtu", "breaks_0003.vtu", "breaks.pvd"})
        CHECK(well_formed(out / f));

    // Default K = 50.
    auto d = rockdem_in(dir.path(), "export --run " + std::to_string(run) + " --vtk out50");
    REQUIRE(d.code == 0);
    CHECK(pvd_entries(read_text(dir / "out50" / "breaks.pvd")).size() == 50);
}

TEST_CASE("rockdem export exits 2 on bad input, naming the flag", "[cli][export]") {
    store::test::TempDir dir;
    const int64_t run = make_planted_store(dir / "rockdem.sqlite");
    const std::string ok = "export --run " + std::to_string(run);
    std::ofstream(dir / "a-file") << "x";

    auto no_vtk = rockdem_in(dir.path(), ok);
    CHECK(no_vtk.code == 2);
    CHECK(no_vtk.err.find("--vtk") != std::string::npos);

    auto unknown = rockdem_in(dir.path(), "export --run 77 --vtk out");
    CHECK(unknown.code == 2);
    CHECK(unknown.err.find("--run: no run with id 77") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "out"));

    auto zero = rockdem_in(dir.path(), ok + " --vtk out --frames 0");
    CHECK(zero.code == 2);
    CHECK(zero.err.find("--frames") != std::string::npos);

    auto file = rockdem_in(dir.path(), ok + " --vtk a-file");
    CHECK(file.code == 2);
    CHECK(file.err.find("--vtk: 'a-file' is not a directory") != std::string::npos);

    // Not creatable even for root: a directory below a regular file.
    auto below = rockdem_in(dir.path(), ok + " --vtk a-file/sub");
    CHECK(below.code == 2);
    CHECK(below.err.find("--vtk") != std::string::npos);

    auto no_db = rockdem_in(dir.path(), ok + " --vtk out --db missing.sqlite");
    CHECK(no_db.code == 2);
    CHECK(no_db.err.find("--db") != std::string::npos);

    auto help = rockdem_in(dir.path(), "export --help");
    CHECK(help.code == 0);
    CHECK(help.out.find("usage: rockdem export --run ID [--db PATH] --vtk DIR [--frames K]") != std::string::npos);
    auto list = rockdem_in(dir.path(), "--help");
    CHECK(list.out.find("  export") != std::string::npos);
}

TEST_CASE("rockdem export refuses an imported catalogue with exit 2", "[cli][export]") {
    store::test::TempDir dir;
    std::ofstream(dir / "ae.csv") << "t,x,y,z,energy\n0,0,0,0,1\n1,1,1,1,2\n";
    REQUIRE(rockdem_in(dir.path(), "import ae.csv --tc 1").code == 0);
    auto r = rockdem_in(dir.path(), "export --run 1 --vtk out");
    CHECK(r.code == 2);
    CHECK(r.err.find("--run 1: run 1 is an imported catalogue") != std::string::npos);
}
