#pragma once
// Shared pieces of the service tests: a temporary directory, a real server in this process on
// a free loopback port (Api + HttpServer + JobQueue over a real store file), polling helpers.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "config/run_config.hpp"
#include "http/http_server.hpp"
#include "jobs/run_pipeline.hpp"
#include "rockdem/prepare.hpp"
#include "jobs/api.hpp"
#include "jobs/job_queue.hpp"
#include "store/store.hpp"

namespace rockdem::test {

/// A small job: N ≈ 300 and a fast strain rate. Every job of these tests uses seed 1 and this
/// sample, so they all reuse the one prepared by prepared_store_template().
inline const char* kSmallJob =
    R"({"preset":"literal","seed":1,"sample":{"particles":300},"loading":{"strain_rate_per_step":1e-6},"analysis":{"tc":25}})";
/// The same sample loaded so slowly that the job is still running whenever a test acts on it.
inline const char* kSlowJob = R"({"preset":"literal","seed":1,"sample":{"particles":300},"loading":{"strain_rate_per_step":1e-9}})";

/// A worker's run that holds its job 'running' until the pool stops it, so jobs behind it stay queued.
inline jobs::RunOutcome hold_until_stopped(const std::filesystem::path&, const RunConfig&, const std::string&,
                                    const jobs::RunHooks& hooks) {
    while (!(hooks.cancel && *hooks.cancel)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    jobs::RunOutcome out;
    out.run_id = hooks.run_id.value_or(0);
    out.status = store::RunStatus::cancelled;
    out.reason = "cancelled";
    return out;
}

class TempDir {
public:
    TempDir() {
        std::random_device rd;
        path_ = std::filesystem::temp_directory_path() / ("rockdem-service-" + std::to_string(rd()) + std::to_string(rd()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

/// Polls `done` every 20 ms until it holds or `timeout` passes; returns whether it held.
inline bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return done();
}

/// A store file holding the sample of kSmallJob, prepared once per test process (preparation
/// is most of a small job's time); tests copy it so that their jobs start loading at once.
inline const std::filesystem::path& prepared_store_template() {
    static TempDir dir;
    static const std::filesystem::path db = [] {
        auto path = dir / "template.sqlite";
        auto config = config::parse_run_config_text(kSmallJob);
        auto sample = prepare_sample(config.sample, config.beams, config.seed);
        auto store = store::Store::open(path);
        store.save_sample(jobs::stored_sample_key(config), static_cast<int64_t>(config.seed),
                          config::to_json(config)["sample"].dump(), sample);
        return path;
    }();
    return db;
}

/// Copies the template store to `db` (after its connection closed: the file is complete).
inline void copy_prepared_store(const std::filesystem::path& db) {
    std::filesystem::copy_file(prepared_store_template(), db, std::filesystem::copy_options::overwrite_existing);
}

struct ServerSetup {
    bool prepared_sample = false;   ///< start from the template store (sample already stored)
    int workers = 1;
    std::optional<std::string> token;
    std::size_t max_body_bytes = 64 * 1024;
    jobs::RunFunction run = jobs::execute_run;
    int64_t max_particles = 5000;
    /// Adjusts the API's budgets (queue length, work slots, export size) before it starts.
    std::function<void(jobs::ApiOptions&)> api_options;
};

/// The real service in this process: store file, worker pool, API and HTTP listener.
class TestServer {
public:
    explicit TestServer(ServerSetup setup = {}) : db_(dir_ / "rockdem.sqlite") {
        if (setup.prepared_sample) copy_prepared_store(db_);
        store::Store::open(db_);  // migrate, as `rockdem serve` does first
        jobs::QueueOptions q;
        q.workers = setup.workers;
        q.idle_poll = std::chrono::milliseconds(100);
        q.cancel_poll = std::chrono::milliseconds(50);
        q.limits = {setup.max_particles, false};
        queue_ = std::make_unique<jobs::JobQueue>(db_, q, setup.run);
        jobs::ApiOptions a;
        a.limits = {setup.max_particles, false};
        if (setup.api_options) setup.api_options(a);
        api_ = std::make_unique<jobs::Api>(db_, queue_.get(), a);
        http::ServerOptions h;
        h.port = 0;
        h.token = setup.token;
        h.max_body_bytes = setup.max_body_bytes;
        h.head_timeout = std::chrono::seconds(2);
        http_ = std::make_unique<http::HttpServer>(*api_, h);
        http_->bind();
        queue_->start();
        thread_ = std::thread([this] { http_->serve(); });
    }
    ~TestServer() {
        http_->stop();
        thread_.join();
        queue_->stop();
    }

    int port() const { return http_->bound_port(); }
    const std::filesystem::path& db() const { return db_; }
    const std::filesystem::path& dir() const { return dir_.path(); }
    jobs::JobQueue& queue() { return *queue_; }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port());
        c.set_read_timeout(std::chrono::seconds(30));
        return c;
    }
    /// GET path → parsed JSON; fails the test on a transport error.
    nlohmann::json get_json(const std::string& path) const {
        auto c = client();
        auto res = c.Get(path.c_str());
        if (!res) throw std::runtime_error("GET " + path + ": " + httplib::to_string(res.error()));
        return nlohmann::json::parse(res->body);
    }
    /// Polls GET /jobs/<id> until the job reaches a final state or `timeout` passes.
    nlohmann::json wait_for_final(int64_t job, std::chrono::milliseconds timeout) const {
        nlohmann::json j;
        wait_until([&] {
            j = get_json("/jobs/" + std::to_string(job));
            std::string s = j.value("state", "");
            return s == "succeeded" || s == "failed" || s == "cancelled";
        }, timeout);
        return j;
    }

private:
    TempDir dir_;
    std::filesystem::path db_;
    std::unique_ptr<jobs::JobQueue> queue_;
    std::unique_ptr<jobs::Api> api_;
    std::unique_ptr<http::HttpServer> http_;
    std::thread thread_;
};

}  // namespace rockdem::test
