// Real jobs through the real server (in this process, real store file, real engine): a small
// run to `succeeded` while 50 concurrent readers poll, then its bursts and stats served;
// cancellation within a second. The sample is prepared once (service_fixture.hpp).
#include <catch2/catch.hpp>

#include <atomic>
#include <mutex>

#include "service_fixture.hpp"

using namespace rockdem;
using rockdem::test::hold_until_stopped;
using namespace std::chrono_literals;

namespace {

struct Submitted {
    int64_t job_id = 0;
    int64_t run_id = 0;
};

/// POST /jobs; the 202 carries the job's run id, and that run is served at once.
Submitted submit_job(const test::TestServer& server, const std::string& config) {
    auto c = server.client();
    auto res = c.Post("/jobs", config, "application/json");
    REQUIRE(res);
    REQUIRE(res->status == 202);
    auto body = nlohmann::json::parse(res->body);
    INFO(body.dump());
    CHECK(body["state"] == "queued");
    REQUIRE(body["run_id"].is_number_integer());
    Submitted out{body["id"].get<int64_t>(), body["run_id"].get<int64_t>()};
    auto run = c.Get(("/runs/" + std::to_string(out.run_id)).c_str());
    REQUIRE(run);
    CHECK(run->status == 200);
    CHECK(nlohmann::json::parse(run->body)["id"] == out.run_id);
    return out;
}

int64_t submit(const test::TestServer& server, const std::string& config) { return submit_job(server, config).job_id; }


/// Polls the API from `readers` threads (job, lists, the run and its projections once the
/// job has one) until the job is final; every answer must be a 200.
nlohmann::json read_concurrently_until_final(const test::TestServer& server, int64_t job_id, int readers_count,
                                             std::chrono::milliseconds timeout) {
    const std::string job_path = "/jobs/" + std::to_string(job_id);
    std::atomic<bool> done{false};
    std::atomic<int64_t> requests{0}, failures{0}, heavy_served{0}, heavy_refused{0};
    std::mutex log_mutex;
    std::string first_failure;
    std::vector<std::thread> readers;
    for (int r = 0; r < readers_count; ++r) {
        readers.emplace_back([&, r] {
            auto c = server.client();
            while (!done) {
                std::vector<std::string> paths = {job_path, "/jobs?limit=5", "/runs", "/healthz"};
                auto j = c.Get(job_path.c_str());
                ++requests;
                if (!j || j->status != 200) {
                    ++failures;
                } else {
                    auto body = nlohmann::json::parse(j->body);
                    if (body["run_id"].is_number_integer()) {
                        std::string run = "/runs/" + std::to_string(body["run_id"].get<int64_t>());
                        paths.insert(paths.end(), {run, run + "/curve", run + "/events?limit=50", run + "/bursts?limit=20"});
                    }
                }
                const auto& path = paths[static_cast<std::size_t>(r + requests.load()) % paths.size()];
                auto res = c.Get(path.c_str());
                ++requests;
                // Events and bursts take a heavy-read slot: past the slots the budget's 503 with
                // Retry-After is the answer, at once, and no failure.
                const bool heavy = path.find("/events") != std::string::npos || path.find("/bursts") != std::string::npos;
                if (heavy && res && res->status == 200) ++heavy_served;
                if (heavy && res && res->status == 503 && res->get_header_value("Retry-After") == "1") {
                    ++heavy_refused;
                } else if (!res || res->status != 200) {
                    ++failures;
                    std::lock_guard lock(log_mutex);
                    if (first_failure.empty())
                        first_failure = path + ": " + (res ? std::to_string(res->status) + " " + res->body : httplib::to_string(res.error()));
                }
            }
        });
    }
    auto job = server.wait_for_final(job_id, timeout);
    done = true;
    for (auto& t : readers) t.join();
    INFO(first_failure);
    CHECK(requests > 100);
    CHECK(failures == 0);
    CHECK(heavy_served > 0);
    INFO("heavy reads refused by the budget: " << heavy_refused.load());
    return job;
}

}  // namespace

TEST_CASE("POST /jobs answers with the job's queued run, served by GET /runs and cancelled with the job", "[service][http][jobs]") {
    test::ServerSetup setup;
    setup.run = hold_until_stopped;
    test::TestServer server(setup);
    auto busy = submit_job(server, test::kSmallJob);
    REQUIRE(test::wait_until([&] { return server.get_json("/jobs/" + std::to_string(busy.job_id))["state"] == "running"; }, 5s));
    auto waiting = submit_job(server, R"({"preset":"literal","seed":5,"sample":{"particles":300},"analysis":{"tc":40}})");
    CHECK(waiting.run_id != busy.run_id);

    auto job = server.get_json("/jobs/" + std::to_string(waiting.job_id));
    CHECK(job["state"] == "queued");
    CHECK(job["run_id"] == waiting.run_id);
    auto run = server.get_json("/runs/" + std::to_string(waiting.run_id));
    INFO(run.dump());
    CHECK(run["status"] == "queued");
    CHECK(run["kind"] == "simulated");
    CHECK(run["sample"].is_null());
    CHECK(run["tc"] == 40);
    CHECK(run["config"]["seed"] == 5);
    CHECK(run["bursts"].is_null());
    CHECK(run["break_events"] == 0);
    auto listed = server.get_json("/runs");
    CHECK(listed.dump().find("\"queued\"") != std::string::npos);

    auto c = server.client();
    auto res = c.Post(("/jobs/" + std::to_string(waiting.job_id) + "/cancel").c_str(), "", "application/json");
    REQUIRE(res);
    CHECK(res->status == 200);
    CHECK(server.get_json("/runs/" + std::to_string(waiting.run_id))["status"] == "cancelled");
    CHECK(server.get_json("/runs/" + std::to_string(busy.run_id))["status"] == "queued");  // its worker never started it
}

TEST_CASE("a small job runs to succeeded under 50 concurrent readers, and its run, curve, events, bursts and stats are served",
          "[service][http][run]") {
    test::ServerSetup setup;
    setup.prepared_sample = true;
    test::TestServer server(setup);
    auto submitted = submit_job(server, test::kSmallJob);
    auto job_id = submitted.job_id;
    auto job = read_concurrently_until_final(server, job_id, 50, 240s);
    INFO(job.dump());
    REQUIRE(job["state"] == "succeeded");
    CHECK(job["progress"]["fraction"] == Approx(1));
    CHECK(job["progress"]["phase"] == "done");
    CHECK(job["error"].is_null());
    REQUIRE(job["run_id"].is_number_integer());
    CHECK(job["run_id"] == submitted.run_id);  // the run announced at submission is the one that ran
    const std::string run_path = "/runs/" + std::to_string(job["run_id"].get<int64_t>());

    auto run = server.get_json(run_path);
    CHECK(run["status"] == "succeeded");
    CHECK(run["sample"]["particles"].get<int64_t>() > 200);
    CHECK(run["sample"]["beams"].get<int64_t>() > 0);
    CHECK(run["peak_stress"].get<double>() > 0);
    const int64_t breaks = run["break_events"].get<int64_t>();
    REQUIRE(breaks > 0);

    auto curve = server.get_json(run_path + "/curve");
    REQUIRE(curve.is_array());
    REQUIRE_FALSE(curve.empty());
    for (const char* k : {"step", "strain", "stress", "broken"}) CHECK(curve[0].contains(k));

    // Events: pages of 7 chained by next_after give every event once, in seq order.
    int64_t after = 0, seen = 0;
    while (true) {
        auto page = server.get_json(run_path + "/events?limit=7&after=" + std::to_string(after));
        for (const auto& e : page["events"]) CHECK(e["seq"].get<int64_t>() == ++seen);
        if (page["next_after"].is_null()) break;
        after = page["next_after"].get<int64_t>();
    }
    CHECK(seen == breaks);

    // Bursts at the run's tc: a partition of the events, fields as docs/model.md defines them.
    auto bursts = server.get_json(run_path + "/bursts");
    CHECK(bursts["tc"] == 25);
    const auto& list = bursts["bursts"];
    REQUIRE(list.size() == bursts["total"].get<std::size_t>());
    CHECK(run["bursts"] == bursts["total"]);
    int64_t total_size = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {
        const auto& b = list[k];
        total_size += b["size"].get<int64_t>();
        CHECK(b["index"] == k);
        CHECK(b["duration"].get<double>() == b["last_t"].get<double>() - b["first_t"].get<double>());
        CHECK((b["phase"] == "pre" || b["phase"] == "post"));
        if (k + 1 < list.size()) {
            double gap = list[k + 1]["first_t"].get<double>() - b["last_t"].get<double>();
            CHECK(gap >= 25);
            CHECK(b["wait_after"].get<double>() == gap);
            CHECK(list[k + 1]["wait_before"].get<double>() == gap);
        }
    }
    CHECK(total_size == breaks);
    CHECK(list.front()["wait_before"].is_null());
    CHECK(list.back()["wait_after"].is_null());
    auto pre = server.get_json(run_path + "/bursts?phase=pre");
    auto post = server.get_json(run_path + "/bursts?phase=post");
    CHECK(pre["total"].get<int64_t>() + post["total"].get<int64_t>() == bursts["total"].get<int64_t>());
    // A smaller tc can only split bursts.
    auto fine = server.get_json(run_path + "/bursts?tc=1");
    CHECK(fine["total"].get<int64_t>() >= bursts["total"].get<int64_t>());

    auto c = server.client();
    auto stats = c.Get((run_path + "/stats?phase=all").c_str());
    REQUIRE(stats);
    REQUIRE(stats->status == 200);
    auto s = nlohmann::json::parse(stats->body);
    CHECK(s.contains("phases"));
    CHECK(s["tc"] == 25);
    // clamped=exclude: the answer's breaks lose exactly the flagged ones it reports.
    auto ex = c.Get((run_path + "/stats?phase=all&clamped=exclude").c_str());
    REQUIRE(ex);
    REQUIRE(ex->status == 200);
    auto e = nlohmann::json::parse(ex->body);
    CHECK(e["clamped"] == "exclude");
    CHECK(e["phases"]["all"]["breaks"].get<int64_t>() + e["runs"][0]["clamped_excluded"].get<int64_t>() ==
          s["phases"]["all"]["breaks"].get<int64_t>());
    auto bad = c.Get((run_path + "/stats?clamped=maybe").c_str());
    REQUIRE(bad);
    CHECK(bad->status == 422);
}

TEST_CASE("cancelling a running job stops it within a second and its events stay", "[service][http][run]") {
    test::ServerSetup setup;
    setup.prepared_sample = true;
    test::TestServer server(setup);
    auto job_id = submit(server, test::kSlowJob);
    REQUIRE(test::wait_until([&] {
        auto j = server.get_json("/jobs/" + std::to_string(job_id));
        return j["state"] == "running" && j["progress"]["phase"] == "loading";
    }, 120s));
    auto c = server.client();
    auto t0 = std::chrono::steady_clock::now();
    auto res = c.Post(("/jobs/" + std::to_string(job_id) + "/cancel").c_str(), "", "application/json");
    REQUIRE(res);
    CHECK((res->status == 202 || res->status == 200));
    auto job = server.wait_for_final(job_id, 5s);
    auto elapsed = std::chrono::steady_clock::now() - t0;
    CHECK(job["state"] == "cancelled");
    CHECK(elapsed < 1s);
    REQUIRE(job["run_id"].is_number_integer());
    auto run = server.get_json("/runs/" + std::to_string(job["run_id"].get<int64_t>()));
    CHECK(run["status"] == "cancelled");
    // Cancelling again changes nothing.
    auto again = c.Post(("/jobs/" + std::to_string(job_id) + "/cancel").c_str(), "", "application/json");
    REQUIRE(again);
    CHECK(again->status == 200);
    CHECK(nlohmann::json::parse(again->body)["state"] == "cancelled");
}
