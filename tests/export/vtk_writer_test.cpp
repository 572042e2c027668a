// The hand-written VTK XML: counts and section order enforced, numbers that read back exactly,
// and files xmllint accepts.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "export/vtk_writer.hpp"
#include "export/vtu_read.hpp"
#include "store/store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::exporter::test;

TEST_CASE("a .vtu piece written by VtuWriter reads back value for value", "[export][vtk]") {
    std::ostringstream os;
    vtk::VtuWriter w(os, 3, 2);
    w.begin_point_data();
    w.begin_array("radius", vtk::DataType::Float64);
    for (double r : {1.0, 0.1, 1e-300}) w.add(r);
    w.end_array();
    w.begin_cell_data();
    w.begin_array("broken_step", vtk::DataType::Int64);
    w.add(-1), w.add(int64_t{1} << 40);
    w.end_array();
    w.begin_points();
    for (double v : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, -6.5, 7.25, 0x1p-18 * 3})
        w.add(v);
    w.end_array();
    w.write_uniform_cells(vtk::CellType::line, 2, [](int64_t c, int k) { return c + k; });
    w.finish();

    const std::string xml = os.str();
    CHECK(attribute_int(xml, "NumberOfPoints") == 3);
    CHECK(attribute_int(xml, "NumberOfCells") == 2);
    CHECK(array(section(xml, "PointData"), "radius") == std::vector<double>{1.0, 0.1, 1e-300});
    CHECK(array(section(xml, "CellData"), "broken_step") == std::vector<double>{-1, std::ldexp(1.0, 40)});
    const auto pts = array(section(xml, "Points"), "Points");
    REQUIRE(pts.size() == 9);
    CHECK(pts[8] == 0x1p-18 * 3);
    CHECK(array(section(xml, "Cells"), "connectivity") == std::vector<double>{0, 1, 1, 2});
    CHECK(array(section(xml, "Cells"), "offsets") == std::vector<double>{2, 4});
    CHECK(array(section(xml, "Cells"), "types") == std::vector<double>{3, 3});
    CHECK(xml.find("NumberOfComponents=\"3\"") != std::string::npos);

    store::test::TempDir dir;
    std::ofstream(dir / "piece.vtu") << xml;
    CHECK(well_formed(dir / "piece.vtu"));
}

TEST_CASE("VtuWriter refuses wrong counts, sections out of order, bad cells and non-finite values", "[export][vtk]") {
    std::ostringstream os;
    SECTION("an array one value short") {
        vtk::VtuWriter w(os, 2, 2);
        w.begin_point_data();
        w.begin_array("id", vtk::DataType::Int64);
        w.add(0);
        CHECK_THROWS_WITH(w.end_array(), Catch::Contains("'id' holds 1 values, expected 2"));
    }
    SECTION("PointData after Points") {
        vtk::VtuWriter w(os, 1, 1);
        w.begin_points();
        w.add(0.0), w.add(0.0), w.add(0.0);
        w.end_array();
        CHECK_THROWS_AS(w.begin_point_data(), std::logic_error);
    }
    SECTION("finish without cells") {
        vtk::VtuWriter w(os, 0, 0);
        w.begin_points();
        w.end_array();
        CHECK_THROWS_AS(w.finish(), std::logic_error);
    }
    SECTION("a cell naming a point that does not exist") {
        vtk::VtuWriter w(os, 2, 1);
        w.begin_points();
        for (int k = 0; k < 6; ++k) w.add(0.0);
        w.end_array();
        CHECK_THROWS_AS(w.write_uniform_cells(vtk::CellType::line, 2, [](int64_t, int k) { return 1 + k; }),
                        std::invalid_argument);
    }
    SECTION("NaN, named by its array") {
        vtk::VtuWriter w(os, 1, 1);
        w.begin_point_data();
        w.begin_array("energy", vtk::DataType::Float64);
        CHECK_THROWS_WITH(w.add(std::numeric_limits<double>::quiet_NaN()), Catch::Contains("'energy'"));
    }
}

TEST_CASE("a .pvd lists its datasets with increasing timesteps and refuses others", "[export][vtk]") {
    std::vector<vtk::PvdEntry> e = {{0x1p-20, "breaks_0000.vtu"}, {0x1p-19, "breaks_0001.vtu"}, {0.1, "a&b.vtu"}};
    std::ostringstream os;
    vtk::write_pvd(os, e);
    const auto back = pvd_entries(os.str());
    REQUIRE(back.size() == 3);
    CHECK(back[0].timestep == 0x1p-20);
    CHECK(back[2].timestep == 0.1);
    CHECK(back[1].file == "breaks_0001.vtu");
    CHECK(back[2].file == "a&amp;b.vtu");
    store::test::TempDir dir;
    std::ofstream(dir / "c.pvd") << os.str();
    CHECK(well_formed(dir / "c.pvd"));

    std::vector<vtk::PvdEntry> flat = {{0.5, "a.vtu"}, {0.5, "b.vtu"}};
    std::ostringstream bad;
    CHECK_THROWS_AS(vtk::write_pvd(bad, flat), std::invalid_argument);
}

TEST_CASE("format_number gives the shortest text that reads back exactly", "[export][vtk]") {
    CHECK(vtk::format_number(0.1) == "0.1");
    CHECK(vtk::format_number(int64_t{-1}) == "-1");
    for (double v : {1.0 / 3, 0x1p-18 * 129, 6.02214076e23, -2.5e-310})
        CHECK(std::strtod(vtk::format_number(v).c_str(), nullptr) == v);
    CHECK_THROWS_AS(vtk::format_number(std::numeric_limits<double>::infinity()), std::invalid_argument);
}
