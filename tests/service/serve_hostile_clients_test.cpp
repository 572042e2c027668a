// The real `rockdem serve` on loopback against clients a public service meets: bytes that are
// not UTF-8 and numbers no double holds (the process must live and answer 400/422), clients that
// send their head a line at a time, bodies over the limit in either framing, mutating requests
// without the token (refused before their body), many idle keep-alive connections, wrong
// methods, paths that are not the page's, and the token's sources and rules.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "serve_child.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

std::string get_request(const std::string& target, const std::string& extra_headers = "") {
    return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers + "Connection: close\r\n\r\n";
}

std::string post_request(const std::string& target, const std::string& body, const std::string& type = "application/json",
                         const std::string& extra_headers = "") {
    return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
           "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n" + extra_headers + "Connection: close\r\n\r\n" +
           body;
}

/// Checks a raw response is `status` with a problem+json body naming `field` (when given).
void check_problem(const std::string& response, int status, const std::string& field = "") {
    INFO("response: " << response.substr(0, 600));
    REQUIRE(test::status_of(response) == status);
    CHECK(test::header_of(response, "Content-Type") == "application/problem+json");
    auto body = nlohmann::json::parse(test::body_of(response), nullptr, false);
    REQUIRE(body.is_object());
    CHECK(body["status"] == status);
    if (field.empty()) return;
    bool named = false;
    for (const auto& e : body["errors"]) named = named || e["field"] == field;
    CHECK(named);
}

std::filesystem::path write_file(const std::filesystem::path& p, const std::string& text, int mode = 0600) {
    { std::ofstream(p) << text; }
    std::filesystem::permissions(p, static_cast<std::filesystem::perms>(mode));
    return p;
}

}  // namespace

TEST_CASE("no request kills serve: bytes that are not UTF-8 and 1e309 get 400 or 422 while a job runs on",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::copy_prepared_store(db);
    test::ServeChild serve(db, dir / "serve.log");
    const int port = serve.port();
    int64_t job = test::submit_job(serve, test::kSlowJob);
    REQUIRE(test::wait_until([&] { return test::job_loading(serve, job); }, 60s));

    struct Case {
        std::string name, request;
        int status;
        std::string field;
    };
    const std::string ff = "\xff";
    std::vector<Case> cases = {
        {"percent-encoded 0xFF in the path", get_request("/%ff"), 400, "path"},
        {"raw 0xFF in the path", get_request("/" + ff), 400, "path"},
        {"encoded 0xFF in a query name", get_request("/runs?%ff=1"), 400, "query"},
        {"encoded 0xFF in a query value", get_request("/runs?limit=%ff"), 400, "query"},
        {"an overlong UTF-8 form in a query value", get_request("/jobs?limit=%c0%af"), 400, "query"},
        {"0xFF in a header value", get_request("/healthz", "X-Client: caf" + ff + "\r\n"), 400, "X-Client"},
        {"1e309 in the body", post_request("/jobs", R"({"seed":1,"analysis":{"tc":1e309}})"), 422, "analysis.tc"},
        {"-1e309 at the top level", post_request("/jobs", R"({"seed":-1e309})"), 422, "seed"},
        {"0xFF inside a JSON string", post_request("/jobs", "{\"seed\":1,\"sample\":{\"radius_mode\":\"" + ff + "\"}}"), 400, "body"},
        {"0xFF in a CSV catalogue", post_request("/runs/import?tc=5", "t,x,y,z,energy\n1,0,0,0,1" + ff + "\n", "text/csv"), 400, "body"},
    };
    for (const auto& c : cases) {
        INFO("request: " << c.name);
        check_problem(test::exchange(port, c.request), c.status, c.field);
        REQUIRE(serve.alive());
    }
    // Twice more, as the original report: still alive, still running the job.
    for (int k = 0; k < 2; ++k) check_problem(test::exchange(port, get_request("/%ff")), 400, "path");
    REQUIRE(serve.alive());
    auto health = serve.get("/healthz");
    CHECK(health["status"] == "ok");
    CHECK(health["running_jobs"] == nlohmann::json::array({job}));
    CHECK(serve.get("/jobs")["total"] == 1);  // none of the bodies was queued
}

TEST_CASE("clients that send their head a line at a time neither lock others out nor stay past the head timeout",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::ServeChild serve(db, dir / "serve.log", {"--head-timeout", "3", "--threads", "4"});
    // 40 trickling clients: ten times the request threads.
    std::vector<test::RawConnection> slow;
    for (int k = 0; k < 40; ++k) {
        slow.emplace_back(serve.port());
        REQUIRE(slow.back().ok());
        REQUIRE(slow.back().send_all("GET /healthz HTTP/1.1\r\nHost: x\r\n"));
    }
    int answered = 0, probes = 0;
    for (int round = 0; round < 8; ++round) {  // 2 s: every trickler sends a line every 250 ms
        for (auto& c : slow) c.send_all("X-Trickle: " + std::to_string(round) + "\r\n");
        ++probes;
        auto c = serve.client();
        c.set_read_timeout(2s);
        auto res = c.Get("/healthz");
        if (res && res->status == 200) ++answered;
        std::this_thread::sleep_for(250ms);
    }
    CHECK(answered == probes);
    // The tricklers never finish their heads: each is answered 408 or closed once its 3 s are up.
    auto t0 = std::chrono::steady_clock::now();
    int cut = 0;
    for (auto& c : slow) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(t0 + 4s - std::chrono::steady_clock::now());
        auto response = c.read_response(std::max(left, 1ms));
        if (test::status_of(response) == 408 || c.closed()) ++cut;
    }
    CHECK(cut == static_cast<int>(slow.size()));
    CHECK(serve.alive());
}

TEST_CASE("the body limit holds for chunked and Content-Length bodies, and the token is checked before any body byte",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    auto token_file = write_file(dir / "token", "s3cret-token\n");
    test::ServeChild serve(db, dir / "serve.log", {"--max-body", "65536", "--token-file", token_file.string()});
    const int port = serve.port();
    const std::string auth = "Authorization: Bearer s3cret-token\r\n";

    SECTION("a chunked body over the limit gets 413 while it is being sent, and nothing is queued") {
        test::RawConnection c(port);
        REQUIRE(c.send_all("POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth +
                           "Transfer-Encoding: chunked\r\n\r\n"));
        REQUIRE(c.send_all("10000\r\n{\"seed\":1,\"pad\":\"" + std::string(0x10000 - 17, 'x') + "\r\n"));
        const std::string chunk = "10000\r\n" + std::string(0x10000, 'x') + "\r\n";
        std::size_t sent = 0x10000;
        while (sent < (32u << 20) && !c.readable(0ms) && c.send_all(chunk)) sent += 0x10000;
        auto response = c.read_response(5s);
        CHECK(sent < (32u << 20));  // refused while the body came (the kernel buffers a few MB of it), not after
        check_problem(response, 413, "body");
        CHECK(serve.get("/jobs")["total"] == 0);
    }
    SECTION("a Content-Length over the limit gets 413 before the body is sent") {
        test::RawConnection c(port);
        REQUIRE(c.send_all("POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth +
                           "Content-Length: 100000000\r\n\r\n"));
        REQUIRE(c.readable(2s));
        check_problem(c.read_response(2s), 413, "body");
    }
    SECTION("without the token a 50 MB body is refused 401 from its head alone, in either framing") {
        for (const std::string framing : {"Content-Length: 50000000\r\n", "Transfer-Encoding: chunked\r\n"}) {
            INFO(framing);
            test::RawConnection c(port);
            REQUIRE(c.send_all("POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + framing + "\r\n"));
            REQUIRE(c.readable(2s));
            auto response = c.read_response(2s);
            check_problem(response, 401);
            CHECK_THAT(test::header_of(response, "WWW-Authenticate"), Catch::StartsWith("Bearer"));
        }
    }
    SECTION("a chunked body within the limit is accepted like a Content-Length one") {
        std::string body = test::kSmallJob;
        std::string half = body.substr(0, body.size() / 2), rest = body.substr(body.size() / 2);
        auto hex = [](std::size_t n) {
            std::ostringstream o;
            o << std::hex << n;
            return o.str();
        };
        auto response = test::exchange(port, "POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth +
                                                 "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n" + hex(half.size()) +
                                                 "\r\n" + half + "\r\n" + hex(rest.size()) + "\r\n" + rest + "\r\n0\r\n\r\n");
        INFO(response);
        REQUIRE(test::status_of(response) == 202);
        CHECK(nlohmann::json::parse(test::body_of(response))["config"]["analysis"]["tc"] == 25);
    }
    CHECK(serve.alive());
}

TEST_CASE("200 keep-alive connections left idle hold no request thread: a new client is still served",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::ServeChild serve(db, dir / "serve.log", {"--threads", "4"});
    std::vector<test::RawConnection> idle;
    int served = 0;
    for (int k = 0; k < 200; ++k) {
        idle.emplace_back(serve.port());
        REQUIRE(idle.back().ok());
        idle.back().send_all("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");  // keep-alive (HTTP/1.1 default)
    }
    for (auto& c : idle) served += test::status_of(c.read_response(5s)) == 200;
    CHECK(served == 200);
    // All 200 stay open and idle; one more client must not wait for them to time out.
    auto c = serve.client();
    c.set_read_timeout(2s);
    auto res = c.Get("/healthz");
    REQUIRE(res);
    CHECK(res->status == 200);
    // And the idle ones are still open: each takes a second request.
    int again = 0;
    for (int k = 0; k < 200; k += 20) {
        idle[k].send_all("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
        again += test::status_of(idle[k].read_response(5s)) == 200;
    }
    CHECK(again == 10);
}

TEST_CASE("only the page's own files are served, NUL and encoded separators are refused, wrong methods get 405 with Allow",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::ServeChild serve(db, dir / "serve.log", {"--web", std::string(ROCKDEM_SOURCE_DIR) + "/web"});
    const int port = serve.port();
    auto c = serve.client();
    for (const char* page : {"/", "/index.html", "/style.css", "/js/app.js", "/vendor/uplot/uPlot.min.css"}) {
        INFO(page);
        auto res = c.Get(page);
        REQUIRE(res);
        CHECK(res->status == 200);
    }
    CHECK(c.Get("/js/app.js")->get_header_value("Content-Type") == "text/javascript");
    for (const char* other : {"/package.json", "/package-lock.json", "/README.md", "/node_modules/uplot/package.json",
                              "/node_modules/uplot/dist/uPlot.min.css", "/.gitignore"}) {
        INFO(other);
        auto res = c.Get(other);
        REQUIRE(res);
        CHECK(res->status == 404);
        CHECK(res->get_header_value("Content-Type") == "application/problem+json");
    }
    check_problem(test::exchange(port, get_request("/index.html%00.js")), 400, "path");
    check_problem(test::exchange(port, get_request("/js%2fapp.js")), 400, "path");
    check_problem(test::exchange(port, get_request("/js%5Capp.js")), 400, "path");

    struct Wrong {
        std::string method, path, allow;
    };
    for (const auto& w : std::vector<Wrong>{{"PUT", "/jobs", "GET, HEAD, POST"},
                                            {"DELETE", "/runs/1", "GET, HEAD"},
                                            {"PATCH", "/jobs/3", "GET, HEAD"},
                                            {"GET", "/jobs/3/cancel", "POST"},
                                            {"OPTIONS", "/healthz", "GET, HEAD"},
                                            {"DELETE", "/index.html", "GET, HEAD"}}) {
        INFO(w.method << " " << w.path);
        auto response = test::exchange(port, w.method + " " + w.path + " HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n"
                                                                       "Connection: close\r\n\r\n");
        check_problem(response, 405);
        CHECK(test::header_of(response, "Allow") == w.allow);
    }
    check_problem(test::exchange(port, "PUT /nothing HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n"), 404);
}

TEST_CASE("duplicate JSON keys are refused naming the field, a POST without a body is an empty body, the 202 shows the configuration",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::copy_prepared_store(db);
    test::ServeChild serve(db, dir / "serve.log");
    const int port = serve.port();
    check_problem(test::exchange(port, post_request("/jobs", R"({"seed":1,"seed":2})")), 422, "seed");
    check_problem(test::exchange(port, post_request("/jobs", R"({"sample":{"particles":300,"particles":400}})")), 422,
                  "sample.particles");
    CHECK(serve.get("/jobs")["total"] == 0);

    // `{}` runs the defaults; the answer says which (a 20000-particle sample), then it is cancelled.
    auto res = serve.client().Post("/jobs", "{}", "application/json");
    REQUIRE(res);
    REQUIRE(res->status == 202);
    auto accepted = nlohmann::json::parse(res->body);
    CHECK(accepted["config"]["sample"]["particles"] == 20000);
    CHECK(accepted["config"]["seed"].is_number_integer());
    // curl -X POST sends no Content-Length: that is an empty body, not a malformed request.
    auto id = std::to_string(accepted["id"].get<int64_t>());
    auto cancel = test::exchange(port, "POST /jobs/" + id + "/cancel HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    INFO(cancel);
    CHECK((test::status_of(cancel) == 200 || test::status_of(cancel) == 202));
    auto job = serve.wait_for_final(accepted["id"].get<int64_t>(), 30s);
    CHECK(job["state"] == "cancelled");
}

TEST_CASE("a non-loopback host needs a token, the token comes from a file or the environment, the bearer scheme is case-insensitive",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::copy_prepared_store(db);
    {
        test::ServeChild open(db, dir / "refused.log", {}, {}, false, "0.0.0.0");
        int status = open.wait_exit(10s);
        REQUIRE(status != -1);
        CHECK(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 2);
        CHECK_THAT(open.log(), Catch::Contains("token"));
    }
    const std::string token = "tok-" + std::to_string(::getpid());
    auto token_file = write_file(dir / "token", token + "\n");
    auto try_post = [&](const test::ServeChild& s, const std::string& authorization) {
        httplib::Headers h;
        if (!authorization.empty()) h.emplace("Authorization", authorization);
        auto res = s.client().Post("/jobs", h, test::kSmallJob, "application/json");
        return res ? res->status : 0;
    };
    {
        test::ServeChild serve(db, dir / "file.log", {"--token-file", token_file.string()});
        CHECK(try_post(serve, "") == 401);
        CHECK(try_post(serve, "Bearer wrong") == 401);
        CHECK(try_post(serve, "Basic " + token) == 401);
        CHECK(try_post(serve, "bearer " + token) == 202);
        CHECK(try_post(serve, "BEARER " + token) == 202);
        // The token is nowhere in the process's command line.
        auto cmdline = test::read_text("/proc/" + std::to_string(serve.pid()) + "/cmdline");
        CHECK(cmdline.find(token) == std::string::npos);
    }
    {
        test::ServeChild serve(db, dir / "env.log", {}, {"ROCKDEM_TOKEN=" + token});
        CHECK(try_post(serve, "") == 401);
        CHECK(try_post(serve, "Bearer " + token) == 202);
    }
}
