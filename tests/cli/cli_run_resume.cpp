// Checkpoint and resume through the real `rockdem run` binary (docs/model.md §6.6): a run killed
// with SIGKILL at random steps (several times, also during a resumed run) and continued with
// `rockdem run --resume` ends with the same break events (step, beam, strain), curve and final
// state hash as an uninterrupted run of the same configuration; SIGTERM writes a checkpoint,
// marks the run interrupted and exits 1 (during the sample preparation it exits 1 too, or 75 as
// an ensemble task asks with --stop-exit, and an
// ensemble task's next attempt runs the member again, as after a kill before the first
// checkpoint); bad checkpoints (truncated, a flipped byte, another sample, configuration or
// binary, none at all) exit 2 with the reason and change nothing.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "checkpoint/checkpoint_file.hpp"
#include "store/store.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

/// N = 300, about 25 000 steps, checkpoints every 500 steps, two threads.
const char* kConfig =
    R"({"preset":"literal","seed":1,"sample":{"particles":300},"loading":{"strain_rate_per_step":1e-6},"threads":2,)"
    R"("checkpoint":{"every_steps":500}})";

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        char templ[] = "/tmp/rockdem-resume-XXXXXX";
        path = mkdtemp(templ);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// `rockdem ARGS...` as a child; its stdout and stderr go to `log`.
class Child {
public:
    Child(const std::vector<std::string>& args, const std::filesystem::path& log) {
        pid_ = fork();
        if (pid_ == 0) {
            int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            std::vector<std::string> a = {ROCKDEM_BINARY};
            a.insert(a.end(), args.begin(), args.end());
            std::vector<char*> argv;
            for (auto& s : a) argv.push_back(s.data());
            argv.push_back(nullptr);
            execv(ROCKDEM_BINARY, argv.data());
            _exit(127);
        }
        REQUIRE(pid_ > 0);
    }
    ~Child() {
        if (pid_ > 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    bool alive() {
        if (pid_ <= 0) return false;
        if (waitpid(pid_, &status_, WNOHANG) == 0) return true;
        pid_ = -1;
        return false;
    }
    /// Sends `sig` (0: none) and waits; the wait status.
    int finish(int sig = 0) {
        if (pid_ <= 0) return status_;
        if (sig) kill(pid_, sig);
        waitpid(pid_, &status_, 0);
        pid_ = -1;
        return status_;
    }

private:
    pid_t pid_ = -1;
    int status_ = 0;
};

struct Result {
    int code = -1;
    std::string out;
};

Result run_rockdem(const std::vector<std::string>& args, const std::filesystem::path& log) {
    Child c(args, log);
    int status = c.finish();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(log)};
}

/// The run as a reader sees it.
struct Snapshot {
    std::vector<std::tuple<int64_t, double, int32_t, double>> events;  // seq, t, beam, strain
    std::vector<std::tuple<int64_t, double, double, double>> curve;    // step, strain, stress, kinetic energy
    std::optional<std::string> state_hash;
};

Snapshot snapshot(const std::filesystem::path& db, int64_t run) {
    auto s = store::Store::open_readonly(db);
    Snapshot out;
    for (const auto& e : s.load_events(run)) out.events.emplace_back(e.seq, e.t, e.beam_id.value_or(-1), e.strain.value_or(0));
    for (const auto& c : s.load_curve(run)) out.curve.emplace_back(c.step, c.strain, c.stress, c.kinetic_energy);
    out.state_hash = s.get_run(run)->state_hash;
    return out;
}

/// Same events and curve with the run's own seq numbering.
void check_equal(const Snapshot& a, const Snapshot& b) {
    CHECK(a.events.size() == b.events.size());
    CHECK(a.events == b.events);
    CHECK(a.curve.size() == b.curve.size());
    CHECK(a.curve == b.curve);
    REQUIRE(a.state_hash);
    CHECK(a.state_hash == b.state_hash);
}

std::optional<store::RunRecord> run_record(const std::filesystem::path& db, int64_t run) {
    try {
        return store::Store::open_readonly(db).get_run(run);
    } catch (const std::exception&) {
        return std::nullopt;  // not created yet
    }
}

/// Waits until run `run` is being written and `done` holds for its record.
bool wait_for(const std::filesystem::path& db, int64_t run, const std::function<bool(const store::RunRecord&)>& done,
              Child& child, std::chrono::seconds timeout = 300s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (auto r = run_record(db, run); r && done(*r)) return true;
        if (!child.alive()) return false;
        std::this_thread::sleep_for(15ms);
    }
    return false;
}

/// A store with the sample prepared and run 1 finished uninterrupted: the reference.
struct Prepared {
    TempDir dir;
    std::filesystem::path db = dir.path / "rockdem.sqlite";
    std::filesystem::path config = dir.path / "run.json";
    Snapshot reference;
    Prepared() {
        std::ofstream(config) << kConfig;
        Result r = run_rockdem({"run", config.string(), "--db", db.string()}, dir.path / "reference.log");
        INFO(r.out);
        REQUIRE(r.code == 0);
        reference = snapshot(db, 1);
        REQUIRE(reference.events.size() > 100);
    }
};

/// Starts run `run` (a new one, or --resume), kills it with SIGKILL once its checkpoint is at
/// step >= `after` plus a random 0-40 ms; returns the step the store had reached.
int64_t kill_during(Prepared& p, int64_t run, bool resume, int64_t after, std::mt19937& rng) {
    std::vector<std::string> args = {"run"};
    if (resume)
        args.insert(args.end(), {"--resume", std::to_string(run)});
    else
        args.push_back(p.config.string());
    args.insert(args.end(), {"--db", p.db.string()});
    Child child(args, p.dir.path / ("kill-" + std::to_string(after) + ".log"));
    const bool reached = wait_for(p.db, run, [&](const store::RunRecord& r) {
        return r.status == store::RunStatus::running && r.checkpoint && r.checkpoint->step >= after;
    }, child);
    INFO(read_text(p.dir.path / ("kill-" + std::to_string(after) + ".log")));
    REQUIRE(reached);
    // A few checkpoint intervals more (500 steps ≈ 8 ms), so the kill falls at a random step
    // between checkpoints; short against what is left of the run at every `after` used here.
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 40)(rng)));
    const int status = child.finish(SIGKILL);
    REQUIRE(WIFSIGNALED(status));
    return run_record(p.db, run)->steps;
}

/// Sends SIGTERM to `child` once it has made its store `db` and so is preparing the sample (which
/// takes seconds); returns the exit status of a normal exit.
int stop_while_preparing(Child& child, const std::filesystem::path& db, const std::filesystem::path& log) {
    const auto end = std::chrono::steady_clock::now() + 60s;
    while (!std::filesystem::exists(db) && child.alive() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(5ms);
    REQUIRE(std::filesystem::exists(db));
    const int status = child.finish(SIGTERM);
    INFO(read_text(log));
    REQUIRE(WIFEXITED(status));
    return WEXITSTATUS(status);
}

}  // namespace

TEST_CASE("rockdem run killed with SIGKILL at random steps and resumed equals the uninterrupted run", "[cli][resume]") {
    Prepared p;
    std::random_device seed;
    const unsigned s = seed();
    std::mt19937 rng(s);
    INFO("random seed " << s);
    const int64_t end = std::get<0>(p.reference.curve.back());

    // Run 2: killed three times, twice while it was already resumed. Each sitting's loading time
    // up to its last checkpoint carries over into the next: the checkpoints' loading time grows
    // from sitting to sitting by at most the sitting's own wall time.
    auto checkpoint_seconds = [&] { return run_record(p.db, 2)->checkpoint->load_seconds.value_or(-1); };
    auto t = std::chrono::steady_clock::now();
    auto sitting = [&] {
        const auto now = std::chrono::steady_clock::now();
        return std::chrono::duration<double>(now - std::exchange(t, now)).count();
    };
    int64_t killed_at = kill_during(p, 2, false, 1500, rng);
    double before = checkpoint_seconds();
    CHECK(before > 0);
    CHECK(before <= sitting());
    for (int64_t after : {int64_t{9000}, int64_t{16000}}) {
        INFO("killed at step " << killed_at);
        killed_at = kill_during(p, 2, true, after, rng);
        const double now = checkpoint_seconds();
        CHECK(now > before);
        CHECK(now - before <= sitting());
        before = now;
    }
    INFO("last kill at step " << killed_at << ", loading time to its checkpoint " << before << " s");
    Result r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "resume2.log");
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("run 2 succeeded"));
    check_equal(snapshot(p.db, 2), p.reference);
    auto run2 = *run_record(p.db, 2);
    CHECK(run2.status == store::RunStatus::succeeded);
    CHECK(run2.resumes == 3);
    CHECK(run2.breaks == static_cast<int64_t>(p.reference.events.size()));
    // The whole run's loading time: the killed sittings' up to the last checkpoint, plus the last.
    REQUIRE(run2.load_seconds);
    CHECK(*run2.load_seconds > before);
    CHECK(*run2.load_seconds - before <= sitting());
    REQUIRE(run2.checkpoint);
    CHECK(!run2.checkpoint->path);  // a finished run keeps no checkpoint file
    for (const auto& f : std::filesystem::directory_iterator(p.db.string() + ".checkpoints"))
        CHECK(f.path().filename().string().rfind("run-2-", 0) != 0);

    // Run 3: killed once at a random step anywhere in the run but its last 8000 steps: the run
    // takes 11-15 µs a step, so nearer the end it could finish within a 15 ms poll and the
    // 40 ms of kill_during, before the kill.
    const int64_t at = std::uniform_int_distribution<int64_t>(600, end - 8000)(rng);
    INFO("run 3 killed after its checkpoint passed step " << at);
    kill_during(p, 3, false, at, rng);
    r = run_rockdem({"run", "--resume", "3", "--db", p.db.string()}, p.dir.path / "resume3.log");
    INFO(r.out);
    REQUIRE(r.code == 0);
    check_equal(snapshot(p.db, 3), p.reference);
}

TEST_CASE("SIGTERM during rockdem run writes a checkpoint, exits 1 with the resume command, and the resumed run is equal",
          "[cli][resume]") {
    Prepared p;
    const auto log = p.dir.path / "term.log";
    Child child({"run", p.config.string(), "--db", p.db.string()}, log);
    REQUIRE(wait_for(p.db, 2, [](const store::RunRecord& r) { return r.steps >= 3000; }, child));
    const int status = child.finish(SIGTERM);
    const std::string out = read_text(log);
    INFO(out);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    CHECK_THAT(out, Catch::Contains("rockdem run --resume 2 --db " + p.db.string()));
    auto run = *run_record(p.db, 2);
    CHECK(run.status == store::RunStatus::interrupted);
    REQUIRE(run.checkpoint);
    CHECK(run.checkpoint->step >= 3000);
    CHECK(run.steps == run.checkpoint->step);
    REQUIRE(run.checkpoint->path);
    CHECK(std::filesystem::exists(*run.checkpoint->path));
    CHECK(std::filesystem::file_size(*run.checkpoint->path) == static_cast<uintmax_t>(run.checkpoint->bytes));
    CHECK_THAT(run.reason.value_or(""), Catch::Contains("step " + std::to_string(run.checkpoint->step)));
    // The store holds exactly the events up to the checkpoint's step.
    const Snapshot part = snapshot(p.db, 2);
    CHECK(static_cast<int64_t>(part.events.size()) == run.checkpoint->breaks);
    for (const auto& e : part.events) CHECK(std::get<1>(e) <= run.checkpoint->step);

    Result r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "resume.log");
    INFO(r.out);
    REQUIRE(r.code == 0);
    check_equal(snapshot(p.db, 2), p.reference);
    CHECK(run_record(p.db, 2)->resumes == 1);
    // Finished: nothing more to resume.
    r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "again.log");
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("run 2 is 'succeeded'; only an interrupted run can be resumed"));
}

TEST_CASE("rockdem run --resume refuses bad checkpoints with exit 2 and leaves the store and the file untouched",
          "[cli][resume]") {
    Prepared p;
    const auto log = p.dir.path / "term.log";
    {
        Child child({"run", p.config.string(), "--db", p.db.string()}, log);
        REQUIRE(wait_for(p.db, 2, [](const store::RunRecord& r) { return r.steps >= 2000; }, child));
        REQUIRE(WEXITSTATUS(child.finish(SIGTERM)) == 1);
    }
    const auto before = *run_record(p.db, 2);
    REQUIRE(before.checkpoint);
    const std::filesystem::path file = *before.checkpoint->path;
    const std::string good = read_text(file);
    const checkpoint::CheckpointContents contents = checkpoint::read_checkpoint_file(file);
    const Snapshot events_before = snapshot(p.db, 2);

    auto refused = [&](const std::string& bytes, const std::string& reason) {
        std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
        Result r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "refused.log");
        INFO(r.out);
        CHECK(r.code == 2);
        CHECK_THAT(r.out, Catch::Contains("run 2 cannot be resumed") && Catch::Contains(reason));
        auto after = *run_record(p.db, 2);
        CHECK(after.status == store::RunStatus::interrupted);
        CHECK(after.resumes == before.resumes);
        CHECK(after.reason == before.reason);
        CHECK(after.checkpoint->step == before.checkpoint->step);
        CHECK(after.checkpoint->path == before.checkpoint->path);
        CHECK(snapshot(p.db, 2).events == events_before.events);
        CHECK(read_text(file) == bytes);  // the file is not touched either
    };
    refused(good.substr(0, good.size() / 3), "truncated");
    std::string flipped = good;
    flipped[good.size() - good.size() / 4] ^= 0x04;
    refused(flipped, "corrupted");
    auto rewritten = [&](auto change) {
        CheckpointHeader h = contents.header;
        change(h);
        const auto tmp = p.dir.path / "rewritten.ckpt";
        checkpoint::write_checkpoint_file(tmp, h, contents.payload);
        return read_text(tmp);
    };
    refused(rewritten([](CheckpointHeader& h) { h.sample_hash ^= 1; }), "another sample");
    refused(rewritten([](CheckpointHeader& h) { h.config_hash ^= 1; }), "another configuration");
    refused(rewritten([](CheckpointHeader& h) { h.product = "rockdem 0.0.0 commit 1234567 built other"; }),
            "another binary");
    std::string format = good;
    format[8] = 9;
    refused(format, "format version 9");

    // The good file back: the run resumes and ends as the uninterrupted one.
    std::ofstream(file, std::ios::binary | std::ios::trunc) << good;
    Result r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "resume.log");
    INFO(r.out);
    REQUIRE(r.code == 0);
    check_equal(snapshot(p.db, 2), p.reference);
}

TEST_CASE("rockdem run --resume without a usable checkpoint exits 2 saying why", "[cli][resume]") {
    Prepared p;
    Result r = run_rockdem({"run", "--resume", "1", "--db", p.db.string()}, p.dir.path / "a.log");
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("run 1 is 'succeeded'"));
    r = run_rockdem({"run", "--resume", "77", "--db", p.db.string()}, p.dir.path / "b.log");
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("no run 77"));
    r = run_rockdem({"run", "--resume", "1", "--db", (p.dir.path / "absent.sqlite").string()}, p.dir.path / "c.log");
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("no store at"));
    r = run_rockdem({"run", p.config.string(), "--resume", "1", "--db", p.db.string()}, p.dir.path / "d.log");
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("--resume takes a run id"));

    // Killed before its first checkpoint (none configured): interrupted, and nothing to resume from.
    const auto config = p.dir.path / "none.json";
    std::ofstream(config) << R"({"preset":"literal","seed":1,"sample":{"particles":300},"loading":{"strain_rate_per_step":1e-6},"threads":2,)"
                             R"("checkpoint":{"every_steps":null,"every_seconds":0}})";
    {
        Child child({"run", config.string(), "--db", p.db.string()}, p.dir.path / "none.log");
        REQUIRE(wait_for(p.db, 2, [](const store::RunRecord& r) { return r.steps >= 1000; }, child));
        child.finish(SIGKILL);
    }
    r = run_rockdem({"run", "--resume", "2", "--db", p.db.string()}, p.dir.path / "e.log");
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("run 2 has no checkpoint"));
    CHECK(run_record(p.db, 2)->status == store::RunStatus::interrupted);  // recovered, not resumed
}

TEST_CASE("rockdem run stopped while preparing its sample stores nothing and exits 1, the documented runtime failure",
          "[cli][resume]") {
    TempDir dir;
    const auto config = dir.path / "run.json", db = dir.path / "rockdem.sqlite", log = dir.path / "run.log";
    std::ofstream(config) << kConfig;
    Child run({"run", config.string(), "--db", db.string()}, log);
    CHECK(stop_while_preparing(run, db, log) == 1);
    CHECK_THAT(read_text(log), Catch::Contains("stopped while preparing the sample: nothing of the run was stored"));
    CHECK(store::Store::open_readonly(db).count_runs() == 0);
}

TEST_CASE("SIGTERM while an ensemble task prepares its sample exits 75, the check asks for a requeue, and the next "
          "attempt runs the member to the uninterrupted run's events",
          "[cli][resume][ensemble]") {
    Prepared p;
    // The work directory of a one-member Slurm ensemble, as rockdem ensemble --executor slurm writes it.
    const auto member_store = p.dir.path / "member-0-seed-1.sqlite";
    const auto manifest = p.dir.path / "ensemble.json";
    std::ofstream(manifest) << nlohmann::json{{"store", (p.dir.path / "main.sqlite").string()},
                                              {"members", {{{"index", 0}, {"seed", 1}, {"config", p.config.string()},
                                                            {"store", member_store.string()}}}}}
                                   .dump();
    const auto log = p.dir.path / "task-0.log";
    {
        Child task({"ensemble", "task", manifest.string(), "0"}, log);
        CHECK(stop_while_preparing(task, member_store, log) == 75);
        CHECK_THAT(read_text(log), Catch::Contains("stopped while preparing the sample: nothing of the run was stored"));
    }
    {
        // Nothing half-written: no sample, no run; the next attempt starts from nothing.
        auto s = store::Store::open_readonly(member_store);
        CHECK(s.count_runs() == 0);
        CHECK_FALSE(s.get_sample(1));
    }
    auto check = [&](const std::vector<std::string>& extra) {
        std::vector<std::string> args = {"ensemble", "task", manifest.string(), "0", "--check"};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_rockdem(args, p.dir.path / "check.log").code;
    };
    CHECK(check({"--step-exit", "75"}) == 75);  // what the batch script passes on: requeue
    CHECK(check({"--step-exit", "1"}) == 1);    // a run that failed while preparing is not retried
    CHECK(check({}) == 1);

    // The requeued task: a fresh run of the member, equal to the uninterrupted one.
    Result again = run_rockdem({"ensemble", "task", manifest.string(), "0"}, p.dir.path / "task-0-again.log");
    INFO(again.out);
    REQUIRE(again.code == 0);
    CHECK(store::Store::open_readonly(member_store).count_runs() == 1);
    check_equal(snapshot(member_store, 1), p.reference);
    CHECK(check({"--step-exit", "0"}) == 0);
}

TEST_CASE("an ensemble task whose last run was killed before its first checkpoint runs the member again, the new run "
          "superseding the old",
          "[cli][resume][ensemble]") {
    Prepared p;
    // The member's configuration without a step trigger: no checkpoint within its first seconds.
    auto config = nlohmann::json::parse(kConfig);
    config.erase("checkpoint");
    const auto member_config = p.dir.path / "member-0.json";
    std::ofstream(member_config) << config.dump();
    const auto member_store = p.dir.path / "member-0-seed-1.sqlite";
    const auto manifest = p.dir.path / "ensemble.json";
    std::ofstream(manifest) << nlohmann::json{{"store", (p.dir.path / "main.sqlite").string()},
                                              {"members", {{{"index", 0}, {"seed", 1}, {"config", member_config.string()},
                                                            {"store", member_store.string()}}}}}
                                   .dump();
    {
        Child task({"ensemble", "task", manifest.string(), "0"}, p.dir.path / "task-0.log");
        REQUIRE(wait_for(member_store, 1, [](const store::RunRecord& r) { return r.steps >= 2000; }, task));
        REQUIRE(WIFSIGNALED(task.finish(SIGKILL)));
    }
    auto check = [&](const std::string& step_exit) {
        return run_rockdem({"ensemble", "task", manifest.string(), "0", "--check", "--step-exit", step_exit},
                           p.dir.path / "check.log")
            .code;
    };
    CHECK(check("137") == 1);  // killed without a checkpoint: a failure to this check (Slurm requeues a node failure itself)

    Result again = run_rockdem({"ensemble", "task", manifest.string(), "0"}, p.dir.path / "task-0-again.log");
    INFO(again.out);
    REQUIRE(again.code == 0);
    CHECK_THAT(again.out, Catch::Contains("run again: run 1 is interrupted without a checkpoint; the new run supersedes it"));
    auto s = store::Store::open_readonly(member_store);
    CHECK(s.count_runs() == 2);
    CHECK(s.get_run(1)->status == store::RunStatus::interrupted);
    CHECK_FALSE(s.get_run(1)->checkpoint);
    CHECK(s.get_run(2)->status == store::RunStatus::succeeded);
    CHECK(s.get_run(2)->sample_reused);  // the sample the killed attempt stored
    check_equal(snapshot(member_store, 2), p.reference);
    // The member's run is the new one: the check (and collect, and status) read the last run.
    CHECK(check("0") == 0);
    Result done = run_rockdem({"ensemble", "task", manifest.string(), "0"}, p.dir.path / "task-0-done.log");
    CHECK(done.code == 0);
    CHECK_THAT(done.out, Catch::Contains("has finished: run 2"));
}
