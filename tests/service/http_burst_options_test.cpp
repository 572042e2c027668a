// GET /runs/<id>/bursts and /stats with the spatial linking length rc and the clusters' link,
// through the real HTTP service on an imported catalogue whose bursts are known.
#include <catch2/catch.hpp>

#include "service_fixture.hpp"

using namespace rockdem;

namespace {
// Two cascades at the same times, 1000 apart (tc = 1): one temporal burst, two under rc = 100.
std::string two_cascades_csv() {
    std::string csv = "t,x,y,z,energy\n";
    for (int k = 0; k < 10; ++k) {
        csv += std::to_string(0.5 * k) + "," + std::to_string(2 * k) + ",0,0,1\n";
        csv += std::to_string(0.5 * k + 0.1) + "," + std::to_string(1000 + 2 * k) + ",0,0,2\n";
    }
    return csv;
}
}  // namespace

TEST_CASE("GET bursts and stats take rc and link, and refuse bad values naming them", "[service][http]") {
    test::TestServer server;
    auto c = server.client();
    auto res = c.Post("/runs/import?tc=1", two_cascades_csv(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 201);
    const std::string run = "/runs/" + std::to_string(nlohmann::json::parse(res->body)["id"].get<int64_t>());

    auto plain = server.get_json(run + "/bursts?link=50");
    CHECK(plain["rc"].is_null());
    CHECK(plain["link"] == 50);
    REQUIRE(plain["total"] == 1);
    CHECK(plain["bursts"][0]["clusters"] == 2);
    CHECK(plain["bursts"][0]["rg"].get<double>() > 499);

    auto linked = server.get_json(run + "/bursts?rc=100");
    CHECK(linked["rc"] == 100);
    REQUIRE(linked["total"] == 2);
    CHECK(linked["bursts"][0]["size"] == 10);
    CHECK(linked["bursts"][1]["energy"] == Approx(20));
    CHECK(linked["bursts"][1]["clusters"].is_null());
    CHECK(linked["bursts"][1]["rg"].get<double>() == Approx(std::sqrt(33.0)));
    // The temporal answer is not served from the linked one's cache entry, nor the reverse.
    CHECK(server.get_json(run + "/bursts")["total"] == 1);
    CHECK(server.get_json(run + "/bursts?rc=100")["total"] == 2);

    auto stats = server.get_json(run + "/stats?rc=100&phase=all");
    CHECK(stats["rc"] == 100);
    CHECK(stats["phases"]["all"]["bursts"] == 2);
    CHECK(server.get_json(run + "/stats?phase=all")["phases"]["all"]["bursts"] == 1);

    for (const std::string q : {"/bursts?rc=0", "/bursts?rc=-3", "/bursts?rc=far", "/bursts?link=0", "/stats?rc=-1"}) {
        INFO(q);
        auto bad = c.Get((run + q).c_str());
        REQUIRE(bad);
        CHECK(bad->status == 422);
        auto problem = nlohmann::json::parse(bad->body);
        const std::string field = q.substr(q.find('?') + 1, q.find('=') - q.find('?') - 1);
        REQUIRE(problem["errors"].size() == 1);
        CHECK(problem["errors"][0]["field"] == field);
    }
    auto doc = server.get_json("/openapi.json");
    bool documented = false;
    for (const auto& p : doc["paths"]["/runs/{id}/bursts"]["get"]["parameters"]) documented = documented || p["name"] == "rc";
    CHECK(documented);
}
