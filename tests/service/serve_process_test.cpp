// The real `rockdem serve` binary as a child process: killed with SIGKILL during a job and
// started again, the job is settled as documented (its run interrupted, the job re-queued and
// taken again for its second attempt; with a checkpoint, the same run resumed to the result of
// an uninterrupted run); stopped with SIGTERM, it exits 0, the loading job writes a checkpoint
// and goes back to the queue with its interrupted run, resumed at the next start, and a queued
// job stays queued. Stores start from the prepared sample (service_fixture.hpp).
#include <catch2/catch.hpp>

#include <csignal>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>
#include <tuple>

#include "service_fixture.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

/// A port that was free a moment ago (the kernel's choice for port 0).
int free_port() {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    close(fd);
    return ntohs(a.sin_port);
}

class ServeProcess {
public:
    ServeProcess(const std::filesystem::path& db, const std::filesystem::path& log, int port) : port_(port) {
        pid_ = fork();
        if (pid_ == 0) {
            int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            std::string p = std::to_string(port);
            execl(ROCKDEM_BINARY, ROCKDEM_BINARY, "serve", "--db", db.c_str(), "--port", p.c_str(), "--workers", "1",
                  static_cast<char*>(nullptr));
            _exit(127);
        }
        REQUIRE(pid_ > 0);
        REQUIRE(test::wait_until([&] {
            auto res = client().Get("/healthz");
            return res && res->status == 200;
        }, 30s));
    }
    ~ServeProcess() {
        if (pid_ > 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port_);
        c.set_connection_timeout(1s);
        c.set_read_timeout(10s);
        return c;
    }
    nlohmann::json get(const std::string& path) const {
        auto res = client().Get(path.c_str());
        if (!res) throw std::runtime_error("GET " + path + ": " + httplib::to_string(res.error()));
        return nlohmann::json::parse(res->body);
    }
    /// Sends `sig` and waits for the exit; returns the wait status.
    int signal_and_wait(int sig) {
        kill(pid_, sig);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return status;
    }

private:
    pid_t pid_ = -1;
    int port_;
};

int64_t submit(const ServeProcess& p, const std::string& config) {
    auto res = p.client().Post("/jobs", config, "application/json");
    REQUIRE(res);
    INFO(res->body);
    REQUIRE(res->status == 202);
    return nlohmann::json::parse(res->body)["id"].get<int64_t>();
}

bool is_loading(const ServeProcess& p, int64_t job) {
    auto j = p.get("/jobs/" + std::to_string(job));
    return j["state"] == "running" && j["progress"]["phase"] == "loading";
}

/// Waits until job `id` is running its attempt `attempt` on a run other than `not_run`.
nlohmann::json wait_running(const ServeProcess& p, int64_t id, int attempt, std::chrono::milliseconds timeout) {
    nlohmann::json j;
    test::wait_until([&] {
        j = p.get("/jobs/" + std::to_string(id));
        return j["state"] == "running" && j["attempts"] == attempt && j["run_id"].is_number_integer();
    }, timeout);
    return j;
}

}  // namespace

TEST_CASE("serve killed with SIGKILL during a job: on restart its run is interrupted and the job re-queued and taken again",
          "[service][process]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    auto log = dir / "serve.log";
    test::copy_prepared_store(db);
    int64_t job = 0, first_run = 0;
    {
        ServeProcess serve(db, log, free_port());
        job = submit(serve, test::kSlowJob);
        REQUIRE(test::wait_until([&] { return is_loading(serve, job); }, 60s));
        first_run = serve.get("/jobs/" + std::to_string(job))["run_id"].get<int64_t>();
        int status = serve.signal_and_wait(SIGKILL);
        CHECK(WIFSIGNALED(status));
    }
    {
        // Nothing settled the job before the restart: the store still says running.
        auto s = store::Store::open_readonly(db);
        CHECK(s.get_job(job)->state == store::JobState::running);
        CHECK(s.get_run(first_run)->status == store::RunStatus::running);
    }
    ServeProcess again(db, log, free_port());
    auto run = again.get("/runs/" + std::to_string(first_run));
    CHECK(run["status"] == "interrupted");
    CHECK_THAT(run["reason"].get<std::string>(), Catch::Contains("prefix"));
    auto j = wait_running(again, job, 2, 30s);
    INFO(j.dump());
    CHECK(j["state"] == "running");
    CHECK(j["attempts"] == 2);
    CHECK(j["run_id"] != first_run);  // a fresh run; the interrupted one keeps its prefix
}

TEST_CASE("SIGTERM stops serve gracefully: the loading job checkpointed and re-queued, a queued job kept for the next start",
          "[service][process]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    auto log = dir / "serve.log";
    test::copy_prepared_store(db);
    int64_t running = 0, queued = 0, run_id = 0;
    {
        ServeProcess serve(db, log, free_port());
        running = submit(serve, test::kSlowJob);
        queued = submit(serve, test::kSmallJob);
        REQUIRE(test::wait_until([&] { return is_loading(serve, running); }, 60s));
        auto t0 = std::chrono::steady_clock::now();
        int status = serve.signal_and_wait(SIGTERM);
        CHECK(std::chrono::steady_clock::now() - t0 < 5s);
        REQUIRE(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 0);
    }
    {
        auto s = store::Store::open_readonly(db);
        auto r = *s.get_job(running);
        CHECK(r.state == store::JobState::queued);  // back in the queue with its checkpoint
        CHECK_THAT(r.error.value_or(""), Catch::Contains("resumes it from its checkpoint"));
        CHECK(r.attempts == 0);  // a stop is not a failed attempt
        REQUIRE(r.run_id);
        run_id = *r.run_id;
        auto run = *s.get_run(run_id);
        CHECK(run.status == store::RunStatus::interrupted);  // settled, not half-written
        REQUIRE(run.checkpoint);
        CHECK(run.checkpoint->path);
        CHECK(s.get_job(queued)->state == store::JobState::queued);
    }
    ServeProcess again(db, log, free_port());
    auto j = wait_running(again, running, 1, 30s);
    CHECK(j["state"] == "running");
    CHECK(j["run_id"] == run_id);  // the same run, resumed
    REQUIRE(test::wait_until([&] { return again.get("/runs/" + std::to_string(run_id))["status"] == "running"; }, 30s));
    CHECK(store::Store::open_readonly(db).get_run(run_id)->resumes == 1);
    CHECK(again.get("/jobs/" + std::to_string(queued))["state"] == "queued");
}

TEST_CASE("serve killed with SIGKILL during a checkpointed job: on restart the job resumes its run, which ends equal to an uninterrupted one",
          "[service][process][resume]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    auto log = dir / "serve.log";
    test::copy_prepared_store(db);
    const std::string config =
        R"({"preset":"literal","seed":1,"sample":{"particles":300},"loading":{"strain_rate_per_step":1e-6},"analysis":{"tc":25},)"
        R"("threads":2,"checkpoint":{"every_steps":500}})";
    int64_t job = 0, run_id = 0, killed_checkpoint = 0;
    {
        ServeProcess serve(db, log, free_port());
        job = submit(serve, config);
        REQUIRE(test::wait_until([&] {
            auto j = serve.get("/jobs/" + std::to_string(job));
            if (!j["run_id"].is_number_integer()) return false;
            run_id = j["run_id"].get<int64_t>();
            auto run = store::Store::open_readonly(db).get_run(run_id);
            return run && run->checkpoint && run->checkpoint->step >= 3000;
        }, 120s));
        killed_checkpoint = store::Store::open_readonly(db).get_run(run_id)->checkpoint->step;
        CHECK(WIFSIGNALED(serve.signal_and_wait(SIGKILL)));
    }
    INFO("killed after the checkpoint at step " << killed_checkpoint);
    {
        ServeProcess again(db, log, free_port());
        auto j = again.get("/jobs/" + std::to_string(job));
        for (int k = 0; k < 6000 && j["state"] != "succeeded" && j["state"] != "failed"; ++k) {
            std::this_thread::sleep_for(20ms);
            j = again.get("/jobs/" + std::to_string(job));
        }
        std::stringstream text;
        text << std::ifstream(log).rdbuf();
        INFO(j.dump() << "\n" << text.str());
        REQUIRE(j["state"] == "succeeded");
        CHECK(j["run_id"] == run_id);  // resumed, not started over
        CHECK(j["attempts"] == 2);
    }
    auto s = store::Store::open_readonly(db);
    const auto resumed = *s.get_run(run_id);
    CHECK(resumed.status == store::RunStatus::succeeded);
    CHECK(resumed.resumes == 1);
    REQUIRE(resumed.state_hash);

    // The same configuration uninterrupted, on the same stored sample.
    const auto file = dir / "run.json";
    std::ofstream(file) << config;
    const std::string cmd = std::string(ROCKDEM_BINARY) + " run " + file.string() + " --db " + db.string() + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p);
    char buf[64] = {};
    REQUIRE(fgets(buf, sizeof buf, p));
    REQUIRE(pclose(p) == 0);
    const int64_t plain = std::stoll(buf);
    const auto reference = *s.get_run(plain);
    CHECK(reference.state_hash == resumed.state_hash);
    auto key = [](const std::vector<store::StoredBreak>& v) {
        std::vector<std::tuple<int64_t, double, int32_t, double>> out;
        for (const auto& e : v) out.emplace_back(e.seq, e.t, e.beam_id.value_or(-1), e.strain.value_or(0));
        return out;
    };
    CHECK(key(s.load_events(run_id)) == key(s.load_events(plain)));
    auto curve = [](const std::vector<store::CurveRow>& v) {
        std::vector<std::tuple<int64_t, double, double>> out;
        for (const auto& c : v) out.emplace_back(c.step, c.strain, c.stress);
        return out;
    };
    CHECK(curve(s.load_curve(run_id)) == curve(s.load_curve(plain)));
}
