// POST /ensembles through the real server: one job and run per seed, each with its own
// sample; the ensemble's members and states; its pooled statistics equal the analysis of the
// same runs pooled (what `rockdem stats --run a,b` prints) and its spread is the mean and
// standard deviation of the members' own reliable exponents, the unreliable ones counted. Bad
// requests are 400/422 naming the field, and store nothing.
#include <catch2/catch.hpp>

#include <cmath>

#include "projection/run_projection.hpp"
#include "service_fixture.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

const char* kEnsemble =
    R"({"seeds": "1-2", "config": {"preset": "literal", "sample": {"particles": 300}, "loading": {"strain_rate_per_step": 1e-6}, "threads": 1}})";

nlohmann::json post(const test::TestServer& server, const std::string& body, int expected) {
    auto c = server.client();
    auto res = c.Post("/ensembles", body, "application/json");
    REQUIRE(res);
    INFO(res->body);
    REQUIRE(res->status == expected);
    if (expected >= 400) CHECK(res->get_header_value("Content-Type").find("application/problem+json") == 0);
    return nlohmann::json::parse(res->body);
}

bool names_field(const nlohmann::json& problem, const std::string& field) {
    for (const auto& e : problem["errors"])
        if (e["field"] == field) return true;
    return false;
}

}  // namespace

TEST_CASE("POST /ensembles runs one job per seed and answers the pooled statistics beside the members' spread",
          "[service][ensembles]") {
    test::TestServer server({.workers = 2});
    auto created = post(server, kEnsemble, 202);
    REQUIRE(created["members"].size() == 2);
    CHECK(created["executor"] == "local");
    CHECK(created["seeds"] == nlohmann::json::array({1, 2}));
    std::vector<int64_t> runs;
    for (const auto& m : created["members"]) {
        REQUIRE(m["job_id"].is_number_integer());
        REQUIRE(m["run_id"].is_number_integer());
        CHECK(m["state"] == "queued");
        runs.push_back(m["run_id"].get<int64_t>());
        auto job = server.wait_for_final(m["job_id"].get<int64_t>(), 240s);
        REQUIRE(job["state"] == "succeeded");
    }
    const std::string path = "/ensembles/" + created["id"].dump();
    auto e = server.get_json(path);
    CHECK(e["states"] == nlohmann::json({{"succeeded", 2}}));
    auto r1 = server.get_json("/runs/" + std::to_string(runs[0]));
    auto r2 = server.get_json("/runs/" + std::to_string(runs[1]));
    // Each member prepared its own sample, from its own seed.
    CHECK(r1["sample"]["seed"] == 1);
    CHECK(r2["sample"]["seed"] == 2);
    CHECK(r1["sample"]["id"] != r2["sample"]["id"]);

    auto stats = server.get_json(path + "/stats");
    INFO(stats.dump().substr(0, 400));
    CHECK(stats["runs"] == nlohmann::json(runs));
    // The pooled answer is the analysis of the two runs pooled, as `rockdem stats --run a,b` prints it.
    auto store = store::Store::open_readonly(server.db());
    analysis::StatsOptions options;
    options.phases = {"all"};
    auto pooled = projection::run_stats(store, runs, std::nullopt, options);
    CHECK(stats["pooled"]["phases"] == pooled["phases"]);
    CHECK(stats["pooled"]["bootstrap_unit"] == "run");
    // The spread: mean and sd of each member's own exponent, as GET /runs/<id>/stats gives it.
    std::vector<double> exps;
    for (int64_t id : runs) {
        auto s = server.get_json("/runs/" + std::to_string(id) + "/stats?phase=all");
        REQUIRE(s["phases"]["all"]["size"]["fit"].is_object());
        exps.push_back(s["phases"]["all"]["size"]["fit"]["exponent"].get<double>());
    }
    const auto& spread = stats["spread"]["all"]["size"];
    // The mean and sd of the members' reliable fits (checked for every quantity below).
    CHECK(spread["exponent"]["n"].get<int>() + spread["exponent"]["excluded"].get<int>() == 2);
    CHECK(spread["pooled_exponent"] == pooled["phases"]["all"]["size"]["fit"]["exponent"]);
    CHECK(stats["members"][1]["exponents"]["all"]["size"]["exponent"].get<double>() == exps[1]);

    // A member whose fit is marked unreliable stays out of the spread and is counted: over every
    // phase, quantity and two correlation times, the spread is that of the reliable fits only.
    // The small members give some unreliable fits (few post-peak bursts, short tails), so some
    // counts and means below differ from those of all the members' fits.
    int exclusions = 0;
    for (const char* tc : {"", "&tc=400"})
        for (const char* phase : {"all", "pre", "post"}) {
            auto answer = server.get_json(path + "/stats?phase=" + phase + tc);
            for (const char* q : {"size", "energy", "duration", "waiting"}) {
                std::vector<double> kept;
                int unreliable = 0;
                for (std::size_t k = 0; k < runs.size(); ++k) {
                    auto s = server.get_json("/runs/" + std::to_string(runs[k]) + "/stats?phase=" + phase + tc);
                    const auto& fit = s["phases"][phase][q]["fit"];
                    if (!fit.is_object() || !fit["exponent"].is_number()) continue;
                    const bool reliable = fit["reliable"].get<bool>();
                    CHECK(answer["members"][k]["exponents"][phase][q]["reliable"] == reliable);
                    if (reliable)
                        kept.push_back(fit["exponent"].get<double>());
                    else
                        ++unreliable;
                }
                INFO("phase " << phase << ", " << q << ", tc" << tc);
                const auto& e = answer["spread"][phase][q]["exponent"];
                CHECK(e["excluded"] == unreliable);
                CHECK(e["n"] == kept.size());
                CHECK(e["values"] == nlohmann::json(kept));
                if (kept.empty())
                    CHECK(e["mean"].is_null());
                else
                    CHECK(e["mean"].get<double>() == Approx((kept.front() + kept.back()) / 2).epsilon(1e-12));
                if (kept.size() == 2)
                    CHECK(e["sd"].get<double>() == Approx(std::abs(kept[0] - kept[1]) / std::sqrt(2.0)).epsilon(1e-12));
                else
                    CHECK(e["sd"].is_null());
                const auto pooled_fit = answer["pooled"]["phases"][phase][q].value("fit", nlohmann::json());
                CHECK(answer["spread"][phase][q]["pooled_reliable"] ==
                      !(pooled_fit.is_object() && pooled_fit.value("reliable", true) == false));
                if (unreliable > 0) ++exclusions;
            }
        }
    CHECK(exclusions > 0);

    auto list = server.get_json("/ensembles");
    CHECK(list["total"] == 1);
    CHECK(list["ensembles"][0]["id"] == created["id"]);
}

TEST_CASE("POST /ensembles refuses bad requests naming the field and stores nothing", "[service][ensembles]") {
    test::TestServer server({.run = [](const std::filesystem::path&, const RunConfig&, const std::string&,
                                       const jobs::RunHooks& hooks) {
        jobs::RunOutcome out;
        out.run_id = hooks.run_id.value_or(0);
        out.status = store::RunStatus::cancelled;
        return out;
    }});
    auto c = server.client();
    auto not_json = c.Post("/ensembles", "{seeds", "application/json");
    REQUIRE(not_json);
    CHECK(not_json->status == 400);
    CHECK(names_field(post(server, R"({"config": {}})", 422), "seeds"));
    CHECK(names_field(post(server, R"({"config": {}, "seeds": "3-1"})", 422), "seeds"));
    CHECK(names_field(post(server, R"({"config": {}, "seeds": [1, 1]})", 422), "seeds"));
    CHECK(names_field(post(server, R"({"seeds": [1]})", 422), "config"));
    CHECK(names_field(post(server, R"({"config": {"sample": {"particles": -5}}, "seeds": [1]})", 422),
                      "config.sample.particles"));
    CHECK(names_field(post(server, R"({"config": {"seed": 4}, "seeds": [1]})", 422), "config.seed"));
    CHECK(names_field(post(server, R"({"config": {}, "seeds": [1], "executor": "slurm"})", 422), "executor"));
    CHECK(names_field(post(server, R"({"config": {}, "seeds": [1], "colour": "red"})", 422), "colour"));
    auto health = server.get_json("/healthz");
    CHECK(health["jobs"] == 0);
    CHECK(health["runs"] == 0);
    CHECK(server.get_json("/ensembles")["total"] == 0);
    auto missing = c.Get("/ensembles/7");
    REQUIRE(missing);
    CHECK(missing->status == 404);
}
