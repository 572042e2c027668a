// The real `rockdem serve` when the store misbehaves or another server dies: reads never write
// (any number of burst queries leaves the store as it was, and reads work on a full disk), a
// job whose end cannot be recorded on a full disk is shown, refuses a cancel, and is recorded
// with its true reason once space returns, and a live server sweeps the job of a dead one on
// the same store without being given work of its own.
#include <catch2/catch.hpp>

#include <sched.h>
#include <sqlite3.h>
#include <sys/mount.h>

#include <cmath>

#include "serve_child.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

int64_t query_int(const std::filesystem::path& db, const std::string& sql) {
    sqlite3* h = nullptr;
    REQUIRE(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    REQUIRE(sqlite3_prepare_v2(h, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
    REQUIRE(sqlite3_step(s) == SQLITE_ROW);
    int64_t v = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    sqlite3_close(h);
    return v;
}

/// A catalogue of `n` events in groups of 1, 2, 3, ... events 1 time unit apart, groups 50
/// units apart: tc between 1 and 50 cuts it into its groups, tc below 1 into single events.
std::vector<store::ImportedEvent> grouped_catalogue(int groups) {
    std::vector<store::ImportedEvent> rows;
    double t = 0;
    for (int g = 1; g <= groups; ++g) {
        for (int k = 0; k < g; ++k) rows.push_back({t + k, 0.1 * g, 0.2, 0.3, 1.0 + k});
        t += g + 50;
    }
    return rows;
}

std::string csv_of(const std::vector<store::ImportedEvent>& rows) {
    std::string csv = "t,x,y,z,energy\n";
    for (const auto& r : rows)
        csv += std::to_string(r.t) + "," + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
               std::to_string(r.z) + "," + std::to_string(r.energy) + "\n";
    return csv;
}

/// An imported run stored directly, without its burst catalogue (as a store written before
/// catalogues were stored at the end of a run).
int64_t store_uncatalogued_run(const std::filesystem::path& db, int groups) {
    auto s = store::Store::open(db);
    store::NewRun run;
    run.kind = store::RunKind::imported;
    run.config_json = R"({"analysis":{"tc":5}})";
    run.tc = 5;
    run.source = "test";
    run.time_unit = "catalogue";
    auto rows = grouped_catalogue(groups);
    return s.create_imported_run(run, rows);
}

/// A private mount namespace with a small tmpfs at `dir`: a disk the test can fill.
class SmallDisk {
public:
    SmallDisk(const std::filesystem::path& dir, const std::string& size) : dir_(dir) {
        INFO("filling a disk needs a private tmpfs: run as root (CI does)");
        REQUIRE(unshare(CLONE_NEWNS) == 0);
        REQUIRE(mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0);
        REQUIRE(mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0);
    }
    ~SmallDisk() { umount2(dir_.c_str(), MNT_DETACH); }
    /// Writes a file until the disk is full.
    void fill() {
        std::FILE* f = std::fopen((dir_ / "filler").c_str(), "wb");
        REQUIRE(f);
        std::string block(1 << 16, 'f');
        while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
        }
        std::fclose(f);
    }
    void free_space() { std::filesystem::remove(dir_ / "filler"); }

private:
    std::filesystem::path dir_;
};

}  // namespace

TEST_CASE("reads never write: bursts for 40 different tc leave the store's catalogues as they were",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::ServeChild serve(db, dir / "serve.log");
    auto rows = grouped_catalogue(30);
    auto res = serve.client().Post("/runs/import?tc=5", csv_of(rows), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 201);
    auto run = nlohmann::json::parse(res->body)["id"].get<int64_t>();
    const std::string q = "SELECT count(*) FROM (SELECT DISTINCT run_id, tc FROM bursts)";
    const int64_t catalogues = query_int(db, q);
    CHECK(catalogues == 1);  // the import stored its own tc's
    const int64_t rows_before = query_int(db, "SELECT count(*) FROM bursts");
    for (int k = 0; k < 40; ++k) {
        // Below 1 (the gap inside a group) every event is a burst; between 1 and 50, every group.
        double tc = k < 20 ? 0.2 + 0.03 * k : 1.5 + 0.1 * (k - 20);
        auto j = serve.get("/runs/" + std::to_string(run) + "/bursts?tc=" + std::to_string(tc) + "&limit=1");
        INFO("tc " << tc);
        CHECK(j["total"] == (tc < 1 ? static_cast<int64_t>(rows.size()) : 30));
    }
    CHECK(query_int(db, q) == catalogues);
    CHECK(query_int(db, "SELECT count(*) FROM bursts") == rows_before);
    // A run whose catalogue is not stored is served all the same, and still nothing is written.
    auto bare = store_uncatalogued_run(db, 12);
    auto j = serve.get("/runs/" + std::to_string(bare));
    CHECK(j["bursts"] == 12);
    CHECK(query_int(db, q) == catalogues);
}

TEST_CASE("on a full disk reads still answer, a job that cannot record its end says so, and its end is recorded once space returns",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto disk_dir = dir / "disk";
    std::filesystem::create_directories(disk_dir);
    SmallDisk disk(disk_dir, "24m");
    auto db = disk_dir / "rockdem.sqlite";
    test::copy_prepared_store(db);
    auto bare = store_uncatalogued_run(db, 12);
    test::ServeChild serve(db, dir / "serve.log", {"--sweep-interval", "1"});
    int64_t job = test::submit_job(serve, test::kSlowJob);
    REQUIRE(test::wait_until([&] { return test::job_loading(serve, job); }, 60s));

    disk.fill();
    // The running job's writes fail; it ends, and cannot record that.
    nlohmann::json health;
    REQUIRE(test::wait_until([&] {
        health = serve.get("/healthz");
        return !health["unrecorded_job_ends"].empty();
    }, 60s));
    INFO(health.dump());
    CHECK(health["status"] == "degraded");
    CHECK(health["running_jobs"].empty());
    CHECK(health["unrecorded_job_ends"][0]["id"] == job);
    CHECK(health["unrecorded_job_ends"][0]["state"] == "failed");
    CHECK_FALSE(health["unrecorded_job_ends"][0]["store_error"].get<std::string>().empty());
    CHECK(health.dump().find(disk_dir.string()) == std::string::npos);  // no path on disk in an answer

    // Reads need no space, including a run whose catalogue was never stored.
    auto c = serve.client();
    for (const std::string& path : std::vector<std::string>{"/runs", "/runs/" + std::to_string(bare), "/runs/" + std::to_string(bare) + "/bursts?tc=7",
                                   "/jobs/" + std::to_string(job)}) {
        INFO(path);
        auto res = c.Get(path.c_str());
        REQUIRE(res);
        CHECK(res->status == 200);
    }
    CHECK(serve.get("/runs/" + std::to_string(bare))["bursts"] == 12);

    // A write the full disk refuses is the machine's trouble, not the client's nor a bug: 503
    // with Retry-After, no path on disk in the answer, the request and its cause in the log.
    auto import = c.Post("/runs/import?tc=1", csv_of(grouped_catalogue(100)), "text/csv");
    REQUIRE(import);
    CHECK(import->status == 503);
    CHECK(import->get_header_value("Retry-After") == "10");
    CHECK(import->body.find(disk_dir.string()) == std::string::npos);
    CHECK(import->body.find("rockdem.sqlite") == std::string::npos);
    CHECK_THAT(serve.log(), Catch::Contains("POST /runs/import failed: " + db.string()));

    // A cancel cannot undo an end: it says what happened instead of a 202 that does nothing.
    auto cancel = c.Post(("/jobs/" + std::to_string(job) + "/cancel").c_str(), "", "application/json");
    REQUIRE(cancel);
    CHECK(cancel->status == 409);
    CHECK_THAT(cancel->body, Catch::Contains("could not record"));

    disk.free_space();
    nlohmann::json j;
    REQUIRE(test::wait_until([&] {
        j = serve.get("/jobs/" + std::to_string(job));
        return j["state"] != "running";
    }, 20s));
    INFO(j.dump());
    CHECK(j["state"] == "failed");
    CHECK_THAT(j["error"].get<std::string>(), Catch::Contains("full") || Catch::Contains("disk"));
    auto run = serve.get("/runs/" + std::to_string(j["run_id"].get<int64_t>()));
    CHECK(run["status"] == "failed");
    CHECK(serve.get("/healthz")["unrecorded_job_ends"].empty());
    CHECK(serve.get("/healthz")["status"] == "ok");
}

TEST_CASE("a live server sweeps the job of a dead server on the same store without being given a job",
          "[service][process][hardening]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    test::copy_prepared_store(db);
    auto a = std::make_unique<test::ServeChild>(db, dir / "a.log", std::vector<std::string>{"--sweep-interval", "1"});
    int64_t job = test::submit_job(*a, test::kSlowJob);
    REQUIRE(test::wait_until([&] { return test::job_loading(*a, job); }, 60s));
    test::ServeChild b(db, dir / "b.log", {"--sweep-interval", "1"});
    CHECK(b.get("/jobs/" + std::to_string(job))["attempts"] == 1);
    a->kill_and_wait(SIGKILL);
    a.reset();
    nlohmann::json j;
    REQUIRE(test::wait_until([&] {
        j = b.get("/jobs/" + std::to_string(job));
        return j["attempts"] == 2 && j["state"] == "running";
    }, 15s));
    CHECK(b.get("/healthz")["running_jobs"] == nlohmann::json::array({job}));
    CHECK_THAT(b.log(), Catch::Contains("sweep: jobs of a dead process put back in the queue: " + std::to_string(job)));
}
