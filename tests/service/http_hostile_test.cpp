// The real server on a free loopback port with a real store file, fed malformed and hostile
// requests: every one gets a 4xx application/problem+json, nothing is stored, and the server
// stays healthy. Also the bearer token on mutating requests.
#include <catch2/catch.hpp>

#include "service_fixture.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

struct Hostile {
    std::string name;
    std::function<httplib::Result(httplib::Client&)> send;
    int status;                  ///< the exact status expected
    std::string field;           ///< a field the problem must name ("" = none required)
};

httplib::Result post_json(httplib::Client& c, const char* path, const std::string& body,
                          httplib::Headers headers = {}) {
    return c.Post(path, headers, body, "application/json");
}

/// A GET with the path sent byte for byte (httplib's client would not normalise it anyway).
httplib::Result raw_get(httplib::Client& c, const std::string& path) { return c.Get(path.c_str()); }

}  // namespace

TEST_CASE("malformed and hostile requests get 4xx problem+json, store nothing, leave the server healthy",
          "[service][http]") {
    test::ServerSetup setup;
    setup.max_body_bytes = 64 * 1024;
    test::TestServer server(setup);
    const std::string deep = std::string(20000, '[') + std::string(20000, ']');
    const std::string huge = R"({"seed":1,"pad":")" + std::string(200 * 1024, 'x') + R"("})";

    std::vector<Hostile> cases = {
        {"not JSON", [](auto& c) { return post_json(c, "/jobs", "{not json"); }, 400, "body"},
        {"truncated JSON", [](auto& c) { return post_json(c, "/jobs", R"({"seed":1,)"); }, 400, "body"},
        {"NUL byte after the document", [](auto& c) { return post_json(c, "/jobs", std::string("{\"seed\":1}\0", 11)); }, 400, "body"},
        {"not an object", [](auto& c) { return post_json(c, "/jobs", "[1,2,3]"); }, 422, ""},
        {"wrong type", [](auto& c) { return post_json(c, "/jobs", R"({"seed":"one"})"); }, 422, "seed"},
        {"nested wrong type", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"particles":"many"}})"); }, 422, "sample.particles"},
        {"out of range", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"particles":-300}})"); }, 422, "sample.particles"},
        {"a rate the engine could not run", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"particles":30},"loading":{"strain_rate_per_step":0.01}})"); }, 422, "loading.strain_rate_per_step"},
        {"a strain cap that closes the platens", [](auto& c) { return post_json(c, "/jobs", R"({"loading":{"max_strain":1}})"); }, 422, "loading.max_strain"},
        {"over the particle limit", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"particles":1000000}})"); }, 422, "sample.particles"},
        {"unknown field", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"particles":300},"bogus":1})"); }, 422, "bogus"},
        {"sample file from a remote caller", [](auto& c) { return post_json(c, "/jobs", R"({"sample":{"file":"/etc/passwd","beams_file":"/etc/shadow"}})"); }, 422, "sample.file"},
        {"huge body", [&](auto& c) { return post_json(c, "/jobs", huge); }, 413, ""},
        {"deep nesting", [&](auto& c) { return post_json(c, "/jobs", deep); }, 400, "body"},
        {"wrong media type", [](auto& c) { return c.Post("/jobs", R"({"seed":1})", "text/plain"); }, 415, "Content-Type"},
        {"bad idempotency key", [](auto& c) { return post_json(c, "/jobs", "{}", {{"Idempotency-Key", std::string(500, 'k')}}); }, 422, "Idempotency-Key"},
        {"unknown job id", [](auto& c) { return c.Get("/jobs/999"); }, 404, ""},
        {"job id beyond int64", [](auto& c) { return c.Get("/jobs/99999999999999999999999"); }, 404, ""},
        {"non-numeric id", [](auto& c) { return c.Get("/jobs/abc"); }, 404, ""},
        {"cancel of an unknown job", [](auto& c) { return c.Post("/jobs/999/cancel", "", "application/json"); }, 404, ""},
        {"unknown run id", [](auto& c) { return c.Get("/runs/999/bursts"); }, 404, ""},
        {"stats of an unknown run", [](auto& c) { return c.Get("/runs/999/stats"); }, 404, ""},
        {"path traversal", [](auto& c) { return raw_get(c, "/../../../etc/passwd"); }, 404, ""},
        {"encoded path traversal", [](auto& c) { return raw_get(c, "/%2e%2e/%2e%2e/etc/passwd"); }, 404, ""},
        {"traversal into node_modules", [](auto& c) { return raw_get(c, "/vendor/uplot/../../../../package.json"); }, 404, ""},
        {"unknown query parameter", [](auto& c) { return c.Get("/runs?color=red"); }, 422, "color"},
        {"bad paging", [](auto& c) { return c.Get("/jobs?limit=-1&offset=x"); }, 422, "limit"},
        {"import without tc", [](auto& c) { return c.Post("/runs/import", "t,x,y,z,energy\n1,0,0,0,1\n", "text/csv"); }, 422, "tc"},
        {"import of bad CSV", [](auto& c) { return c.Post("/runs/import?tc=5", "t,x,y,z,energy\n1,0,0,zero,1\n", "text/csv"); }, 422, "line 2"},
        {"import of an empty catalogue", [](auto& c) { return c.Post("/runs/import?tc=5", "", "text/csv"); }, 422, "body"},
    };
    REQUIRE(cases.size() >= 15);

    for (const auto& hostile : cases) {
        INFO("request: " << hostile.name);
        auto c = server.client();
        auto res = hostile.send(c);
        REQUIRE(res);
        CHECK(res->status == hostile.status);
        CHECK(res->get_header_value("Content-Type") == "application/problem+json");
        auto body = nlohmann::json::parse(res->body, nullptr, false);
        REQUIRE(body.is_object());
        CHECK(body["status"] == res->status);
        CHECK(body["title"].is_string());
        CHECK_FALSE(body["detail"].get<std::string>().empty());
        REQUIRE(body["errors"].is_array());
        if (!hostile.field.empty()) {
            bool named = false;
            for (const auto& e : body["errors"]) named = named || e["field"] == hostile.field;
            CHECK(named);
        }
    }

    auto store = store::Store::open_readonly(server.db());
    CHECK(store.count_jobs() == 0);
    CHECK(store.count_runs() == 0);
    auto c = server.client();
    auto health = c.Get("/healthz");
    REQUIRE(health);
    CHECK(health->status == 200);
    // And it still takes a good request.
    auto good = c.Post("/jobs", R"({"sample":{"particles":300}})", "application/json");
    REQUIRE(good);
    CHECK(good->status == 202);
    CHECK(good->get_header_value("Location") == "/jobs/" + std::to_string(nlohmann::json::parse(good->body)["id"].get<int64_t>()));
}

TEST_CASE("with a token every mutating request needs Authorization: Bearer, reads do not", "[service][http]") {
    test::ServerSetup setup;
    setup.token = "s3cret-token";
    test::TestServer server(setup);
    auto c = server.client();
    auto none = c.Post("/jobs", "{}", "application/json");
    REQUIRE(none);
    CHECK(none->status == 401);
    CHECK(none->get_header_value("Content-Type") == "application/problem+json");
    CHECK(none->get_header_value("WWW-Authenticate").rfind("Bearer", 0) == 0);
    auto wrong = c.Post("/jobs", {{"Authorization", "Bearer s3cret-tokeN"}}, "{}", "application/json");
    REQUIRE(wrong);
    CHECK(wrong->status == 401);
    auto prefix = c.Post("/jobs", {{"Authorization", "Bearer s3cret"}}, "{}", "application/json");
    REQUIRE(prefix);
    CHECK(prefix->status == 401);
    auto cancel = c.Post("/jobs/1/cancel", "", "application/json");
    REQUIRE(cancel);
    CHECK(cancel->status == 401);
    auto import = c.Post("/runs/import?tc=5", "t,x,y,z,energy\n1,0,0,0,1\n", "text/csv");
    REQUIRE(import);
    CHECK(import->status == 401);
    CHECK(store::Store::open_readonly(server.db()).count_jobs() == 0);
    CHECK(store::Store::open_readonly(server.db()).count_runs() == 0);

    auto ok = c.Post("/jobs", {{"Authorization", "Bearer s3cret-token"}}, R"({"sample":{"particles":300}})", "application/json");
    REQUIRE(ok);
    CHECK(ok->status == 202);
    auto read = c.Get("/jobs");
    REQUIRE(read);
    CHECK(read->status == 200);
    CHECK(nlohmann::json::parse(read->body)["total"] == 1);
}

TEST_CASE("POST /jobs with an Idempotency-Key returns the same job for the same key", "[service][http]") {
    test::TestServer server;
    auto c = server.client();
    httplib::Headers key{{"Idempotency-Key", "order-66"}};
    auto first = c.Post("/jobs", key, R"({"sample":{"particles":300}})", "application/json");
    auto again = c.Post("/jobs", key, R"({ "sample" : { "particles" : 300 } })", "application/json");
    REQUIRE(first);
    REQUIRE(again);
    CHECK(first->status == 202);
    CHECK(again->status == 202);
    CHECK(again->get_header_value("Idempotent-Replayed") == "true");
    auto a = nlohmann::json::parse(first->body), b = nlohmann::json::parse(again->body);
    CHECK(a["id"] == b["id"]);
    CHECK(first->get_header_value("Location") == again->get_header_value("Location"));
    auto other = c.Post("/jobs", key, R"({"sample":{"particles":400}})", "application/json");
    REQUIRE(other);
    CHECK(other->status == 422);
    auto different = c.Post("/jobs", {{"Idempotency-Key", "order-67"}}, R"({"sample":{"particles":300}})", "application/json");
    REQUIRE(different);
    CHECK(nlohmann::json::parse(different->body)["id"] != a["id"]);
    CHECK(store::Store::open_readonly(server.db()).count_jobs() == 2);
}

TEST_CASE("imported catalogues are stored as runs and their bursts served", "[service][http]") {
    test::TestServer server;
    auto c = server.client();
    // Breaks at t = 1, 2, 4 | 20, 21 | 50 with tc = 5: three bursts of sizes 3, 2, 1.
    auto res = c.Post("/runs/import?tc=5&source=lab-7", "t,x,y,z,energy\n2,1,0,0,1\n1,0,0,0,2\n4,2,0,0,3\n20,0,3,0,4\n21,0,6,0,5\n50,0,0,9,6\n",
                      "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 201);
    auto run = nlohmann::json::parse(res->body);
    CHECK(run["kind"] == "imported");
    CHECK(run["break_events"] == 6);
    CHECK(run["bursts"] == 3);
    CHECK(res->get_header_value("Location") == "/runs/" + std::to_string(run["id"].get<int64_t>()));
    auto bursts = server.get_json("/runs/" + std::to_string(run["id"].get<int64_t>()) + "/bursts");
    REQUIRE(bursts["bursts"].size() == 3);
    auto b0 = bursts["bursts"][0];
    CHECK(b0["size"] == 3);
    CHECK(b0["first_t"] == 1);
    CHECK(b0["last_t"] == 4);
    CHECK(b0["duration"] == 3);
    CHECK(b0["energy"] == Approx(6));
    CHECK(b0["x"] == Approx(1));
    CHECK(b0["wait_before"].is_null());
    CHECK(b0["wait_after"] == 16);
    CHECK(b0["phase"].is_null());
    CHECK(bursts["bursts"][2]["wait_after"].is_null());
    auto big = server.get_json("/runs/" + std::to_string(run["id"].get<int64_t>()) + "/bursts?min_size=2&limit=1&offset=1");
    CHECK(big["total"] == 2);
    REQUIRE(big["bursts"].size() == 1);
    CHECK(big["bursts"][0]["size"] == 2);
    auto tight = server.get_json("/runs/" + std::to_string(run["id"].get<int64_t>()) + "/bursts?tc=1");
    CHECK(tight["total"] == 6);
}

TEST_CASE("GET /openapi.json describes every route", "[service][http]") {
    test::TestServer server;
    auto doc = server.get_json("/openapi.json");
    CHECK(doc["openapi"] == "3.1.0");
    for (const char* path : {"/jobs", "/jobs/{id}", "/jobs/{id}/cancel", "/runs", "/runs/{id}", "/runs/{id}/curve",
                             "/runs/{id}/events", "/runs/{id}/bursts", "/runs/{id}/stats", "/runs/{id}/paraview", "/runs/import", "/healthz"})
        CHECK(doc["paths"].contains(path));
}
