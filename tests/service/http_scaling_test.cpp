// GET /scaling through the real HTTP service on stored simulated runs of two particle counts.
#include <catch2/catch.hpp>

#include "projection/stored_scaling_runs.hpp"
#include "service_fixture.hpp"

using namespace rockdem;

TEST_CASE("GET /scaling collapses the listed runs and names runs when they cannot be collapsed", "[service][http][scaling]") {
    test::TestServer server;
    analysis::test::ScalingTruth truth;
    std::mt19937_64 rng(6);
    int seed = 1;
    for (int64_t n : {1000, 4000})
        for (int r = 0; r < 2; ++r)
            analysis::test::store_sized_run(server.db(), n, n, analysis::test::draw_sizes(truth, static_cast<double>(n), 1500, rng), 5,
                                            seed++);
    auto a = server.get_json("/scaling?runs=1,2,3,4&bootstrap=10");
    INFO(a.dump().substr(0, 400));
    REQUIRE(a["groups"].size() == 2);
    CHECK(a["groups"][1]["n"] == 4000);
    CHECK(a["bootstrap"] == 10);
    CHECK(std::abs(a["tau"].get<double>() - truth.tau) < 0.3);
    CHECK(a["groups"][1]["collapse"].size() > 3);

    auto c = server.client();
    for (const std::string q : {"/scaling", "/scaling?runs=1,2", "/scaling?runs=1,x", "/scaling?runs=1,1,3", "/scaling?runs=1,99",
                                "/scaling?runs=1,3&bootstrap=-1"}) {
        INFO(q);
        auto res = c.Get(q.c_str());
        REQUIRE(res);
        CHECK(res->status == 422);
        auto problem = nlohmann::json::parse(res->body);
        REQUIRE(problem["errors"].size() >= 1);
        const std::string field = problem["errors"][0]["field"];
        CHECK((field == "runs" || field == "bootstrap"));
    }
    CHECK(server.get_json("/openapi.json")["paths"].contains("/scaling"));
}
