// The downloads of a run through the real server: its ParaView files as one tar archive
// (GET /runs/<id>/paraview), its burst catalogue as CSV (GET /runs/<id>/bursts?format=csv), and
// the outline figures the page draws. The planted run of tests/export (a lattice sample with 14
// break events at known steps) makes every count known by construction.
#include <catch2/catch.hpp>

#include <sstream>

#include "export/export_fixture.hpp"
#include "export/vtu_read.hpp"
#include "service_fixture.hpp"

using namespace rockdem;

namespace {

struct TarEntry {
    std::string name;
    std::string content;
};

unsigned long long octal(const std::string& block, std::size_t at, std::size_t width) {
    return std::stoull(block.substr(at, width).c_str(), nullptr, 8);
}

/// Reads a ustar archive as tar(1) would: header checksums checked, content cut to its size,
/// the two zero blocks at the end required.
std::vector<TarEntry> read_tar(const std::string& bytes) {
    REQUIRE(bytes.size() % 512 == 0);
    std::vector<TarEntry> out;
    std::size_t at = 0;
    while (true) {
        REQUIRE(at + 512 <= bytes.size());
        std::string h = bytes.substr(at, 512);
        if (h == std::string(512, '\0')) {
            CHECK(bytes.substr(at, 1024) == std::string(1024, '\0'));
            CHECK(at + 1024 == bytes.size());
            return out;
        }
        unsigned sum = 0;
        for (std::size_t k = 0; k < 512; ++k) sum += k >= 148 && k < 156 ? ' ' : static_cast<unsigned char>(h[k]);
        CHECK(octal(h, 148, 7) == sum);
        CHECK(h.compare(257, 5, "ustar") == 0);
        CHECK(h[156] == '0');
        const auto size = octal(h, 124, 12);
        out.push_back({h.substr(0, h.find('\0')), bytes.substr(at + 512, size)});
        at += 512 + (size + 511) / 512 * 512;
    }
}

int scratch_dirs() {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
        n += e.path().filename().string().rfind("rockdem-export-", 0) == 0 ? 1 : 0;
    return n;
}

}  // namespace

TEST_CASE("GET /runs/<id>/paraview is a tar of the run's sample, beams, K break frames and the pvd", "[service][http][export]") {
    test::TestServer server;
    const int64_t run = exporter::test::make_planted_store(server.db());
    const int before = scratch_dirs();
    auto c = server.client();
    auto res = c.Get(("/runs/" + std::to_string(run) + "/paraview?frames=4").c_str());
    REQUIRE(res);
    REQUIRE(res->status == 200);
    CHECK(res->get_header_value("Content-Type") == "application/x-tar");
    const std::string folder = "run-" + std::to_string(run) + "-paraview";
    CHECK(res->get_header_value("Content-Disposition") == "attachment; filename=\"" + folder + ".tar\"");

    auto entries = read_tar(res->body);
    std::vector<std::string> names;
    for (const auto& e : entries) names.push_back(e.name);
    CHECK(names == std::vector<std::string>{folder + "/sample.vtu", folder + "/beams.vtu", folder + "/breaks_0000.vtu",
                                            folder + "/breaks_0001.vtu", folder + "/breaks_0002.vtu",
                                            folder + "/breaks_0003.vtu", folder + "/breaks.pvd"});
    REQUIRE(entries.size() == 7);
    using exporter::test::attribute;
    CHECK(attribute(entries[0].content, "NumberOfPoints") == "54");   // the lattice's particles
    CHECK(attribute(entries[1].content, "NumberOfCells") == "117");   // its beams
    // Frame k holds the events up to step 128 (k + 1): 5, 10, 12 and all 14 planted ones.
    CHECK(attribute(entries[2].content, "NumberOfPoints") == "5");
    CHECK(attribute(entries[3].content, "NumberOfPoints") == "10");
    CHECK(attribute(entries[4].content, "NumberOfPoints") == "12");
    CHECK(attribute(entries[5].content, "NumberOfPoints") == "14");
    std::size_t datasets = 0;
    for (std::size_t p = entries[6].content.find("<DataSet"); p != std::string::npos; p = entries[6].content.find("<DataSet", p + 1)) ++datasets;
    CHECK(datasets == 4);
    CHECK(scratch_dirs() == before);  // the export's folder is gone with the answer
}

TEST_CASE("GET /runs/<id>/paraview refuses an imported run, an unknown run and a bad frame count", "[service][http][export]") {
    test::TestServer server;
    auto c = server.client();
    auto imported = c.Post("/runs/import?tc=5", "t,x,y,z,energy\n1,0,0,0,1\n2,1,0,0,1\n", "text/csv");
    REQUIRE(imported);
    REQUIRE(imported->status == 201);
    const auto id = nlohmann::json::parse(imported->body)["id"].get<int64_t>();
    auto res = c.Get(("/runs/" + std::to_string(id) + "/paraview").c_str());
    REQUIRE(res);
    CHECK(res->status == 422);
    CHECK(res->get_header_value("Content-Type") == "application/problem+json");
    CHECK(nlohmann::json::parse(res->body)["errors"][0]["field"] == "run");

    auto unknown = c.Get("/runs/999/paraview");
    REQUIRE(unknown);
    CHECK(unknown->status == 404);
    const int64_t run = exporter::test::make_planted_store(server.db());
    auto bad = c.Get(("/runs/" + std::to_string(run) + "/paraview?frames=0").c_str());
    REQUIRE(bad);
    CHECK(bad->status == 422);
    CHECK(nlohmann::json::parse(bad->body)["errors"][0]["field"] == "frames");
}

TEST_CASE("GET /runs/<id>/bursts?format=csv is the catalogue as CSV rows, with the total in a header", "[service][http][export]") {
    test::TestServer server;
    const int64_t run = exporter::test::make_planted_store(server.db());
    auto c = server.client();
    auto res = c.Get(("/runs/" + std::to_string(run) + "/bursts?format=csv").c_str());
    REQUIRE(res);
    REQUIRE(res->status == 200);
    CHECK(res->get_header_value("Content-Type") == "text/csv; charset=utf-8");
    CHECK(res->get_header_value("X-Total-Count") == "7");
    CHECK(res->get_header_value("Content-Disposition") == "attachment; filename=\"run-" + std::to_string(run) + "-bursts.csv\"");
    std::istringstream lines(res->body);
    std::string header, line;
    std::getline(lines, header);
    CHECK(header == "index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase,rg,clusters");
    // The planted bursts at tc = 25: steps {60, 60, 61, 70}, {128}, {200, 210, 210, 220}, {256},
    // {300, 301}, {400}, {500} → index, first_t, last_t, size.
    const std::vector<std::string> expected = {"0,60,70,4,", "1,128,128,1,", "2,200,220,4,", "3,256,256,1,",
                                               "4,300,301,2,", "5,400,400,1,", "6,500,500,1,"};
    std::vector<std::string> rows;
    while (std::getline(lines, line)) rows.push_back(line);
    REQUIRE(rows.size() == expected.size());
    for (std::size_t k = 0; k < rows.size(); ++k) CHECK(rows[k].rfind(expected[k], 0) == 0);

    auto page = c.Get(("/runs/" + std::to_string(run) + "/bursts?format=csv&min_size=2").c_str());
    REQUIRE(page);
    CHECK(page->get_header_value("X-Total-Count") == "3");
    auto bad = c.Get(("/runs/" + std::to_string(run) + "/bursts?format=xml").c_str());
    REQUIRE(bad);
    CHECK(bad->status == 422);
    CHECK(nlohmann::json::parse(bad->body)["errors"][0]["field"] == "format");
}

TEST_CASE("GET /runs/<id> carries what the page draws the sample's outline with", "[service][http]") {
    test::TestServer server;
    const int64_t run = exporter::test::make_planted_store(server.db());
    auto summary = server.get_json("/runs/" + std::to_string(run));
    INFO(summary.dump());
    CHECK(summary["sample"]["diameter"] == 8);
    CHECK(summary["sample"]["final_height"] == 12.02);
    CHECK(summary["clamp_thickness"] == exporter::test::kClampThickness);
}

TEST_CASE("answers go out uncompressed even to a client that accepts brotli and gzip", "[service][http]") {
    test::TestServer server;
    const int64_t run = exporter::test::make_planted_store(server.db());
    auto c = server.client();
    c.set_decompress(false);
    const httplib::Headers accept = {{"Accept-Encoding", "gzip, deflate, br"}};
    auto events = c.Get(("/runs/" + std::to_string(run) + "/events?limit=100").c_str(), accept);
    REQUIRE(events);
    CHECK_FALSE(events->has_header("Content-Encoding"));
    CHECK(nlohmann::json::parse(events->body)["events"].size() == 14);  // readable as sent
    auto csv = c.Get(("/runs/" + std::to_string(run) + "/bursts?format=csv").c_str(), accept);
    REQUIRE(csv);
    CHECK_FALSE(csv->has_header("Content-Encoding"));
    CHECK(csv->body.rfind("index,first_t,", 0) == 0);
}
