// GET /runs/<id>/precursors through the real HTTP service on an imported catalogue with a known
// b and a rate diverging at a known failure time, and the queries it refuses, naming the field.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "analysis/precursor_catalogues.hpp"
#include "service_fixture.hpp"

using namespace rockdem;

namespace {
// Rate 1/(A (t_f − t)) with A = 1/1500 up to 99.9 % of t_f = 500 s, b = 1.3, largest event last.
std::string lab_csv() {
    std::mt19937_64 rng(8);
    const auto t = analysis::test::draw_failure_times(500, 1.0 / 1500, 499.5, rng);
    const auto m = analysis::test::draw_magnitudes(t.size(), 1.3, 0.0, 0.0, rng);
    std::ostringstream csv;
    csv.precision(12);
    csv << "t,x,y,z,energy\n";
    for (std::size_t i = 0; i < t.size(); ++i) csv << t[i] << ",0,0,0," << std::pow(10.0, 1.5 * m[i]) << "\n";
    csv << "500,0,0,0,1e15\n";
    return csv.str();
}
}  // namespace

TEST_CASE("GET precursors answers b and the failure forecast of an imported run and names bad fields", "[service][http][precursors]") {
    test::ServerSetup setup;
    setup.max_body_bytes = 1 << 20;   // the catalogue is ≈ 400 kB (the fixture's default is 64 kB)
    test::TestServer server(setup);
    auto c = server.client();
    auto res = c.Post("/runs/import?tc=0.000001", lab_csv(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 201);
    const std::string run = "/runs/" + std::to_string(nlohmann::json::parse(res->body)["id"].get<int64_t>());

    auto a = server.get_json(run + "/precursors?b_window=200&fit_points=8");
    INFO(a["b"].dump());
    const auto& b = a["b"]["all"];
    CHECK(std::abs(b["b"].get<double>() - 1.3) < 3 * b["b_err"].get<double>());
    CHECK(a["b_windows"]["window"] == 200);
    CHECK(a["b_windows"]["runs"][0]["window"] == 200);
    CHECK(a["forecast"]["fit_points"] == 8);
    CHECK(a["forecast"]["axis"] == "time");
    CHECK(a["forecast"]["runs"][0]["actual"].get<double>() == Approx(500));
    CHECK(a["forecast"]["by_lead"][0]["ffm_abs_rel_error"].get<double>() < 0.01);
    CHECK(a["omori"]["aftershocks"].contains("rate"));
    // A later failure point given by the caller moves every error by the same amount.
    auto moved = server.get_json(run + "/precursors?failure=510");
    CHECK(moved["forecast"]["runs"][0]["actual_source"] == "given");

    for (auto [q, field] : {std::pair{"b_window=3", "b_window"}, std::pair{"axis=strain", "axis"}, std::pair{"axis=energy", "axis"},
                            std::pair{"fit_points=x", "fit_points"}, std::pair{"main_size=2&main_magnitude=1", "main_size"},
                            std::pair{"colour=red", "colour"}, std::pair{"omori_window=0", "omori_window"}}) {
        auto r = c.Get((run + "/precursors?" + q).c_str());
        REQUIRE(r);
        INFO(q << ": " << r->body);
        CHECK(r->status == 422);
        auto problem = nlohmann::json::parse(r->body);
        REQUIRE(problem["errors"].size() >= 1);
        CHECK(problem["errors"][0]["field"] == field);
    }
    auto missing = c.Get("/runs/99/precursors");
    REQUIRE(missing);
    CHECK(missing->status == 404);
    CHECK(server.get_json("/openapi.json")["paths"].contains("/runs/{id}/precursors"));
}
