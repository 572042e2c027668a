// Every request costs at most what the operator allows, checked before the work: seed lists
// counted before they are expanded, error lists and echoed values bounded, the job queue's
// length, the ParaView export's frames (by the run's events and by a size budget), and the
// exports and heavy reads that may run at once. Large answers are streamed. Through the real
// server in this process on loopback, with raw sockets where a client must misbehave.
#include <catch2/catch.hpp>

#include <sys/socket.h>

#include <algorithm>

#include "export/export_fixture.hpp"
#include "jobs/problem.hpp"
#include "serve_child.hpp"
#include "service_fixture.hpp"

using namespace rockdem;
using rockdem::test::hold_until_stopped;
using namespace std::chrono_literals;

namespace {


bool names_field(const nlohmann::json& problem, const std::string& field) {
    for (const auto& e : problem["errors"])
        if (e["field"] == field) return true;
    return false;
}

std::string message_of(const nlohmann::json& problem, const std::string& field) {
    for (const auto& e : problem["errors"])
        if (e["field"] == field) return e["message"];
    return {};
}

/// A simulated run on the planted lattice (tests/export) with `events` break events, one per
/// step at strain step·2^-18, beams taken in turn (a beam breaking again counts once for its
/// fate, and every event is a frame row). Returns the run id.
int64_t make_long_run(const std::filesystem::path& db, int64_t events) {
    using namespace exporter::test;
    auto st = store::Store::open(db);
    const Sample sample = lattice_sample();
    const int64_t sample_id = st.save_sample("lattice", 1, R"({"particles":54})", sample);
    store::NewRun run;
    run.sample_id = sample_id;
    run.config_json = R"({"seed":1})";
    run.tc = 0.5;  // every event its own burst
    run.threads = 1;
    run.dt = 0.1;
    const int64_t run_id = st.begin_run(run);
    {
        store::StoreWriter w(db, run_id);
        for (int64_t step = 1; step <= events; ++step) {
            PlantedEvent p{step, static_cast<int32_t>(step % static_cast<int64_t>(sample.bonds.size())), 0};
            w.on_breaks(std::vector<BreakEvent>{planted_break(sample, p)});
        }
        w.close();
    }
    st.finish_run(run_id, {});
    return run_id;
}

/// An imported catalogue of `rows` events, written straight into the store.
int64_t make_catalogue(const std::filesystem::path& db, int64_t rows) {
    auto st = store::Store::open(db);
    std::vector<store::ImportedEvent> events;
    for (int64_t k = 0; k < rows; ++k) events.push_back({static_cast<double>(k), 1.0 * (k % 7), 2.0, 3.0, 0.5});
    store::NewRun run;
    run.kind = store::RunKind::imported;
    run.config_json = R"({"analysis":{"tc":0.5}})";
    run.tc = 0.5;
    run.source = "test";
    run.time_unit = "catalogue";
    return st.create_imported_run(run, events);
}

int scratch_dirs() {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
        n += e.path().filename().string().rfind("rockdem-export-", 0) == 0 ? 1 : 0;
    return n;
}

/// Sends a GET and reads only the first bytes of its answer, then reads nothing more: the
/// server's answer stalls once the socket buffers are full. The connection is returned open.
test::RawConnection stalled_get(int port, const std::string& target) {
    test::RawConnection c(port);
    int small = 4096;
    setsockopt(c.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    REQUIRE(c.send_all("GET " + target + " HTTP/1.1\r\nHost: x\r\n\r\n"));
    REQUIRE(c.readable(20s));  // the answer began: the work holds its slot
    char head[64];
    REQUIRE(::recv(c.fd(), head, sizeof head, 0) > 0);
    return c;
}

}  // namespace

TEST_CASE("POST /ensembles counts seeds before expanding them: a megabyte of ranges is a small 422 at once",
          "[service][http][budget]") {
    test::ServerSetup setup;
    setup.max_body_bytes = 2 << 20;
    test::TestServer server(setup);
    std::string seeds;
    while (seeds.size() < (1u << 20)) seeds += "0-998,";
    seeds.pop_back();
    const std::string body = R"({"config":{"sample":{"particles":300}},"seeds":")" + seeds + "\"}";
    auto c = server.client();
    const auto start = std::chrono::steady_clock::now();
    auto res = c.Post("/ensembles", body, "application/json");
    const auto took = std::chrono::steady_clock::now() - start;
    REQUIRE(res);
    CHECK(res->status == 422);
    CHECK(took < 2s);
    CHECK(res->body.size() < 2048);  // not the megabyte echoed back
    auto problem = nlohmann::json::parse(res->body);
    REQUIRE(names_field(problem, "seeds"));
    CHECK_THAT(message_of(problem, "seeds"), Catch::Contains("more than 1000 seeds"));
    CHECK(store::Store::open_readonly(server.db()).count_jobs() == 0);
}

TEST_CASE("error lists and echoed values are bounded: 90 000 unknown keys answer kilobytes, a range names no 309-digit bound",
          "[service][http][budget]") {
    test::ServerSetup setup;
    setup.max_body_bytes = 2 << 20;
    test::TestServer server(setup);
    std::string body = "{";
    for (int k = 0; k < 90000; ++k) body += (k ? ",\"k" : "\"k") + std::to_string(k) + "\":1";
    body += "}";
    auto c = server.client();
    auto res = c.Post("/jobs", body, "application/json");
    REQUIRE(res);
    CHECK(res->status == 422);
    CHECK(res->body.size() < 16384);
    auto problem = nlohmann::json::parse(res->body);
    REQUIRE(problem["errors"].size() == jobs::kMaxListedErrors + 1);
    CHECK(problem["errors"].back()["field"] == "errors");
    CHECK_THAT(problem["errors"].back()["message"].get<std::string>(), Catch::StartsWith("and 8995"));

    auto range = c.Get("/runs/1/bursts?tc=-1");
    REQUIRE(range);
    CHECK(range->status == 422);
    const std::string message = message_of(nlohmann::json::parse(range->body), "tc");
    CHECK(message == "must be > 0, got -1");
    auto long_value = c.Get(("/runs/1/bursts?tc=" + std::string(5000, '9') + "x").c_str());
    REQUIRE(long_value);
    CHECK(message_of(nlohmann::json::parse(long_value->body), "tc").size() < 120);
}

TEST_CASE("POST /runs/import with a negative energy is a 422 naming its line, and no answer shows the store's path",
          "[service][http][budget]") {
    test::TestServer server;
    auto c = server.client();
    auto res = c.Post("/runs/import?tc=5", "t,x,y,z,energy\n1,0,0,0,1\n2,0,0,0,-1\n", "text/csv");
    REQUIRE(res);
    CHECK(res->status == 422);
    CHECK(res->get_header_value("Content-Type") == "application/problem+json");
    auto problem = nlohmann::json::parse(res->body);
    CHECK(names_field(problem, "line 3"));
    CHECK(res->body.find(server.dir().string()) == std::string::npos);
    CHECK(store::Store::open_readonly(server.db()).count_runs() == 0);
}

TEST_CASE("the job queue is bounded: past its length POST /jobs and /ensembles get 503 with Retry-After and store nothing",
          "[service][http][budget]") {
    test::ServerSetup setup;
    setup.run = hold_until_stopped;
    setup.api_options = [](jobs::ApiOptions& a) { a.max_queued_jobs = 2; };
    test::TestServer server(setup);
    auto c = server.client();
    auto post = [&](const std::string& config, httplib::Headers headers = {}) {
        auto res = c.Post("/jobs", headers, config, "application/json");
        REQUIRE(res);
        return res;
    };
    auto config = [](int seed) {
        return R"({"preset":"literal","seed":)" + std::to_string(seed) + R"(,"sample":{"particles":300}})";
    };
    auto first = post(config(1));
    REQUIRE(first->status == 202);
    const auto first_id = nlohmann::json::parse(first->body)["id"].get<int64_t>();
    REQUIRE(test::wait_until([&] { return server.get_json("/jobs/" + std::to_string(first_id))["state"] == "running"; }, 5s));
    CHECK(post(config(2), {{"Idempotency-Key", "two"}})->status == 202);
    auto third = post(config(3));
    CHECK(third->status == 202);
    auto full = post(config(4));
    CHECK(full->status == 503);
    CHECK(full->get_header_value("Retry-After") == "60");
    CHECK(full->get_header_value("Content-Type") == "application/problem+json");
    auto ensemble = c.Post("/ensembles", R"({"config":{"sample":{"particles":300}},"seeds":"1-2"})", "application/json");
    REQUIRE(ensemble);
    CHECK(ensemble->status == 503);
    CHECK(ensemble->get_header_value("Retry-After") == "60");
    // A replay of a key already queued is no new job: it is answered even with the queue full.
    auto replay = post(config(2), {{"Idempotency-Key", "two"}});
    CHECK(replay->status == 202);
    CHECK(replay->get_header_value("Idempotent-Replayed") == "true");
    CHECK(store::Store::open_readonly(server.db()).count_jobs() == 3);
    CHECK(store::Store::open_readonly(server.db()).count_runs() == 3);
    // Room again once a queued job is gone.
    const auto third_id = nlohmann::json::parse(third->body)["id"].get<int64_t>();
    auto cancel = c.Post(("/jobs/" + std::to_string(third_id) + "/cancel").c_str(), "", "application/json");
    REQUIRE(cancel);
    CHECK(cancel->status == 200);
    CHECK(post(config(5))->status == 202);
}

TEST_CASE("a job cancelled while queued leaves no empty run in GET /runs, and its run id is still served", "[service][http][budget]") {
    test::ServerSetup setup;
    setup.run = hold_until_stopped;
    test::TestServer server(setup);
    auto c = server.client();
    auto busy = c.Post("/jobs", R"({"preset":"literal","seed":1,"sample":{"particles":300}})", "application/json");
    REQUIRE(busy);
    REQUIRE(busy->status == 202);
    const auto busy_job = nlohmann::json::parse(busy->body)["id"].get<int64_t>();
    REQUIRE(test::wait_until([&] { return server.get_json("/jobs/" + std::to_string(busy_job))["state"] == "running"; }, 5s));
    auto waiting = c.Post("/jobs", R"({"preset":"literal","seed":2,"sample":{"particles":300}})", "application/json");
    REQUIRE(waiting);
    const auto w = nlohmann::json::parse(waiting->body);
    const int64_t run_id = w["run_id"];
    CHECK(server.get_json("/runs")["total"] == 2);
    auto cancel = c.Post(("/jobs/" + std::to_string(w["id"].get<int64_t>()) + "/cancel").c_str(), "", "application/json");
    REQUIRE(cancel);
    REQUIRE(cancel->status == 200);
    auto listed = server.get_json("/runs");
    CHECK(listed["total"] == 1);
    for (const auto& r : listed["runs"]) CHECK(r["id"] != run_id);
    auto run = server.get_json("/runs/" + std::to_string(run_id));
    CHECK(run["status"] == "cancelled");
}

TEST_CASE("GET /runs/<id>/paraview: frames bounded by the run's events and by the export budget, refused before any is written",
          "[service][http][budget][export]") {
    test::ServerSetup setup;
    setup.api_options = [](jobs::ApiOptions& a) { a.max_export_bytes = 40000; };
    test::TestServer server(setup);
    const int64_t run = exporter::test::make_planted_store(server.db());  // 14 break events
    const std::string path = "/runs/" + std::to_string(run) + "/paraview";
    auto c = server.client();
    const int before = scratch_dirs();
    auto too_many = c.Get((path + "?frames=15").c_str());
    REQUIRE(too_many);
    CHECK(too_many->status == 422);
    auto problem = nlohmann::json::parse(too_many->body);
    CHECK_THAT(message_of(problem, "frames"), Catch::Contains("at most 14"));
    // 14 frames of the 14 events are each a few kB of XML: more than the 40 000 bytes allowed.
    auto over_budget = c.Get((path + "?frames=14").c_str());
    REQUIRE(over_budget);
    CHECK(over_budget->status == 422);
    CHECK_THAT(message_of(nlohmann::json::parse(over_budget->body), "frames"), Catch::Contains("ask for fewer frames"));
    CHECK(scratch_dirs() == before);
    auto two = c.Get((path + "?frames=2").c_str());
    REQUIRE(two);
    CHECK(two->status == 200);
    CHECK(two->get_header_value("Content-Length") == std::to_string(two->body.size()));
    CHECK(two->body.find("breaks_0001.vtu") != std::string::npos);
    CHECK(two->body.find("breaks_0002.vtu") == std::string::npos);
    CHECK(scratch_dirs() == before);
}

TEST_CASE("exports and heavy reads past their slots get 503 with Retry-After while light reads go on, and a slot frees with its answer",
          "[service][http][budget]") {
    test::ServerSetup setup;
    setup.api_options = [](jobs::ApiOptions& a) {
        a.max_exports = 1;
        a.max_heavy_reads = 1;
    };
    test::TestServer server(setup);
    const int64_t catalogue = make_catalogue(server.db(), 200000);
    const int64_t long_run = make_long_run(server.db(), 20000);
    const std::string events = "/runs/" + std::to_string(catalogue) + "/events?limit=100000";
    const std::string paraview = "/runs/" + std::to_string(long_run) + "/paraview?frames=20";
    // One connection for the requests that follow each other: a slot is free once its answer
    // is written, and the next request on the same connection is read only after that (a
    // client on a new connection may come a moment sooner and be told to retry).
    auto c = server.client();
    c.set_keep_alive(true);

    {
        auto stalled = stalled_get(server.port(), events);
        auto refused = c.Get(("/runs/" + std::to_string(catalogue) + "/bursts?limit=5").c_str());
        REQUIRE(refused);
        CHECK(refused->status == 503);
        CHECK(refused->get_header_value("Retry-After") == "1");
        // The precursors answer is a statistics answer too: it waits for a heavy-read slot.
        auto precursors = c.Get(("/runs/" + std::to_string(catalogue) + "/precursors").c_str());
        REQUIRE(precursors);
        CHECK(precursors->status == 503);
        auto health = c.Get("/healthz");
        REQUIRE(health);
        CHECK(health->status == 200);
        CHECK(c.Get(("/runs/" + std::to_string(catalogue)).c_str())->status == 200);
    }
    // The stalled client hung up: its answer ends and its slot is free.
    REQUIRE(test::wait_until([&] { return c.Get(("/runs/" + std::to_string(catalogue) + "/bursts?limit=5").c_str())->status == 200; }, 10s));

    {
        auto stalled = stalled_get(server.port(), paraview);
        auto refused = c.Get(paraview.c_str());
        REQUIRE(refused);
        CHECK(refused->status == 503);
        CHECK(refused->get_header_value("Retry-After") == "1");
        CHECK(c.Get("/healthz")->status == 200);
    }
    REQUIRE(test::wait_until([&] { return c.Get(paraview.c_str())->status == 200; }, 20s));

    // Streamed answers are whole: the page of events as JSON, ended by its envelope.
    auto page = c.Get(events.c_str());
    REQUIRE(page);
    REQUIRE(page->status == 200);
    auto body = nlohmann::json::parse(page->body);
    CHECK(body["events"].size() == 100000);
    CHECK(body["events"][99999]["seq"] == 100000);
    CHECK(body["next_after"] == 100000);
    CHECK(body["total"] == 200000);
    CHECK(body["limit"] == 100000);
    CHECK(body["run_id"] == catalogue);
    auto last = nlohmann::json::parse(c.Get(("/runs/" + std::to_string(catalogue) + "/events?after=199990&limit=50").c_str())->body);
    CHECK(last["events"].size() == 10);
    CHECK(last["next_after"].is_null());
    auto csv = c.Get(("/runs/" + std::to_string(catalogue) + "/bursts?format=csv&offset=10&limit=3").c_str());
    REQUIRE(csv);
    CHECK(csv->get_header_value("X-Total-Count") == "200000");
    CHECK(std::count(csv->body.begin(), csv->body.end(), '\n') == 4);
    CHECK(csv->body.find("\n10,10,10,1,") != std::string::npos);
}

TEST_CASE("HTTP as the RFCs say: 431, 415, one Host, one Authorization, close after an unknown method, a blank key refused",
          "[service][http][budget]") {
    test::TestServer server;
    const int port = server.port();
    auto problem = [](const std::string& response, int status, const std::string& field) {
        INFO(response.substr(0, 400));
        REQUIRE(test::status_of(response) == status);
        auto body = nlohmann::json::parse(test::body_of(response), nullptr, false);
        REQUIRE(body.is_object());
        CHECK(names_field(body, field));
    };
    problem(test::exchange(port, "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Pad: " + std::string(9000, 'p') + "\r\n\r\n"), 431,
            "headers");
    const std::string multipart = "--b\r\nContent-Disposition: form-data; name=\"a\"\r\n\r\n1\r\n--b--\r\n";
    problem(test::exchange(port, "POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=b\r\n"
                                 "Content-Length: " + std::to_string(multipart.size()) + "\r\n\r\n" + multipart),
            415, "Content-Type");
    problem(test::exchange(port, "GET /healthz HTTP/1.1\r\n\r\n"), 400, "Host");
    problem(test::exchange(port, "GET /healthz HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n"), 400, "Host");
    CHECK(test::status_of(test::exchange(port, "GET /healthz HTTP/1.0\r\n\r\n")) == 200);
    problem(test::exchange(port, "GET /healthz HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer a\r\nAuthorization: Bearer b\r\n\r\n"),
            400, "Authorization");
    problem(test::exchange(port, "POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nIdempotency-Key: \r\n"
                                 "Content-Length: 2\r\n\r\n{}"),
            400, "Idempotency-Key");
    {
        test::RawConnection c(port);
        REQUIRE(c.send_all("BREW /jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello"));
        problem(c.read_response(5s), 400, "method");
        REQUIRE(c.readable(3s));
        char byte;
        CHECK(::recv(c.fd(), &byte, 1, 0) == 0);  // closed after the answer
    }
    CHECK(store::Store::open_readonly(server.db()).count_jobs() == 0);
}

TEST_CASE("a body over the limit sent whole before reading gets its 413, not a reset", "[service][http][budget]") {
    test::TestServer server;  // 64 KiB bodies at most
    test::RawConnection c(server.port());
    const std::size_t size = 64u << 20;
    REQUIRE(c.send_all("POST /jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: " +
                       std::to_string(size) + "\r\n\r\n"));
    const std::string block(1 << 20, ' ');
    bool sent = true;
    for (std::size_t k = 0; k < size / block.size() && sent; ++k) sent = c.send_all(block);
    CHECK(sent);
    auto response = c.read_response(5s);
    CHECK(test::status_of(response) == 413);
}

TEST_CASE("rockdem serve: heavy requests past their slots are refused at once and never hold the request threads cheap routes need",
          "[service][http][budget]") {
    test::TempDir dir;
    const auto db = dir / "rockdem.sqlite";
    store::Store::open(db);  // migrated, as serve does first
    const int64_t catalogue = make_catalogue(db, 200000);
    const int64_t long_run = make_long_run(db, 20000);
    const std::string cat = "/runs/" + std::to_string(catalogue);
    // Three slots and four threads: the fourth is the one cheap routes are left.
    test::ServeChild serve(db, dir / "serve.log", {"--threads", "4", "--max-exports", "1", "--max-heavy-reads", "2"});
    const int port = serve.port();
    // Every slot held by a client that reads nothing: two pages of events (19 MB each, far more
    // than the socket buffers take) and an export.
    std::vector<test::RawConnection> holders;
    holders.push_back(stalled_get(port, cat + "/events?limit=100000"));
    holders.push_back(stalled_get(port, cat + "/events?after=100000&limit=100000"));
    holders.push_back(stalled_get(port, "/runs/" + std::to_string(long_run) + "/paraview?frames=20"));
    // Twenty more heavy requests, all sent before the cheap ones: each would hold the last
    // thread while it waited for a slot, and /healthz would come after all of them.
    std::vector<test::RawConnection> heavy;
    for (int k = 0; k < 20; ++k) {
        heavy.emplace_back(port);
        const std::string target = k % 2 ? cat + "/bursts?limit=5" : "/runs/" + std::to_string(long_run) + "/paraview";
        REQUIRE(heavy.back().send_all("GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"));
    }
    // Answered while the twenty are still in line or refused, not after them (each would wait
    // a second for a slot that never frees); the bound only keeps a failing run short.
    const auto health = test::exchange(port, "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 8s);
    CHECK(test::status_of(health) == 200);
    const auto light = test::exchange(port, "GET " + cat + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 8s);
    CHECK(test::status_of(light) == 200);
    for (auto& h : heavy) {
        const auto answer = h.read_response(30s);
        CHECK(test::status_of(answer) == 503);
        CHECK(test::header_of(answer, "Retry-After") == "1");
    }
    // The holders were never cut off: each still has its answer to give.
    for (auto& h : holders) {
        REQUIRE(h.readable(10s));
        char chunk[4096];
        CHECK(::recv(h.fd(), chunk, sizeof chunk, 0) > 0);
    }
    // Hung up, their answers end; a graceful stop then leaves no export's scratch files behind.
    holders.clear();
    CHECK(serve.kill_and_wait(SIGTERM) == 0);
}

TEST_CASE("rockdem serve: exports and heavy reads that would take every request thread are refused at start, naming --threads",
          "[service][http][budget]") {
    test::TempDir dir;
    const auto db = dir / "rockdem.sqlite";
    for (const std::vector<std::string>& args : {std::vector<std::string>{"--threads", "4", "--max-exports", "1", "--max-heavy-reads", "3"},
                                                 std::vector<std::string>{"--threads", "2"}}) {
        test::ServeChild serve(db, dir / "serve.log", args, {}, false);
        const int status = serve.wait_exit(20s);
        REQUIRE(status != -1);
        CHECK(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 2);
    }
    const std::string log = test::read_text(dir / "serve.log");
    CHECK(log.find("--threads 4: the slots of --max-exports (1) and --max-heavy-reads (3) would take every request thread") !=
          std::string::npos);
    CHECK(log.find("--threads 2: the slots of --max-exports (1) and --max-heavy-reads (1)") != std::string::npos);
    // Defaults scale with the threads: four threads leave one beside one export and two reads.
    test::ServeChild fits(db, dir / "fits.log", {"--threads", "4"});
    CHECK(fits.get("/healthz")["status"] == "ok");
}
