// Crash safety on real processes: a child streams a run through StoreWriter and is killed
// with SIGKILL at some moment; the store must be intact, its events a gap-free prefix of that
// run, and the next open must mark the run 'interrupted' with a reason.
#include <catch2/catch.hpp>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

/// The child: opens the store, begins a run, reports its id through `fd`, streams until killed.
[[noreturn]] void stream_until_killed(const std::filesystem::path& path, int fd) {
    try {
        auto store = Store::open(path);
        int64_t run_id = begin_simulated_run(store);
        if (write(fd, &run_id, sizeof run_id) != sizeof run_id) _exit(4);
        WriterOptions options;
        options.max_latency = std::chrono::milliseconds(2);
        options.batch_events = 256;
        StoreWriter writer(path, run_id, options);
        std::vector<BreakEvent> batch;
        for (int64_t k = 1;;) {
            batch.clear();
            for (int64_t c = 0, n = 1 + k % 37; c < n; ++c) batch.push_back(synthetic_event(k++));
            writer.on_breaks(batch);
            CurvePoint p;
            p.step = k;
            p.stress = 1.0;
            writer.on_curve(p);
        }
    } catch (...) {
        _exit(3);
    }
}

struct Killed {
    int64_t run_id = 0;
    pid_t pid = 0;
};

/// Forks the streaming child, waits until at least `events` are committed, kills it -9.
Killed run_and_kill(const std::filesystem::path& path, int64_t events) {
    int fds[2];
    REQUIRE(pipe(fds) == 0);
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        close(fds[0]);
        stream_until_killed(path, fds[1]);
    }
    close(fds[1]);
    Killed k{0, pid};
    REQUIRE(read(fds[0], &k.run_id, sizeof k.run_id) == sizeof k.run_id);
    close(fds[0]);
    {
        RawDb reader(path, true);
        auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (reader.one("SELECT count(*) FROM break_events WHERE run_id = " + std::to_string(k.run_id)) < events) {
            REQUIRE(std::chrono::steady_clock::now() < deadline);
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    }
    kill(pid, SIGKILL);
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFSIGNALED(status));  // it was streaming, not dead of an error, when killed
    REQUIRE(WTERMSIG(status) == SIGKILL);
    return k;
}

}  // namespace

TEST_CASE("a run killed with SIGKILL leaves an intact store with a gap-free prefix", "[store][crash]") {
    TempDir dir;
    auto path = dir / "crash.sqlite";
    Store::open(path);  // created and migrated before the children race for it
    std::vector<int64_t> killed_runs;
    for (int64_t threshold : {1, 500, 5000, 20000}) {
        auto k = run_and_kill(path, threshold);
        INFO("run " << k.run_id << " killed after >= " << threshold << " events");
        killed_runs.push_back(k.run_id);
        {
            RawDb raw(path, true);  // before any recovery: exactly what the kill left
            CHECK(raw.text("PRAGMA integrity_check") == "ok");
            auto rid = std::to_string(k.run_id);
            auto row = raw.ints("SELECT count(*), min(seq), max(seq) FROM break_events WHERE run_id = " + rid);
            CHECK(row[0] >= threshold);
            CHECK(row[1] == 1);
            CHECK(row[2] == row[0]);  // no gaps: 1..n
            CHECK(raw.one("SELECT status = 'running' FROM runs WHERE id = " + rid) == 1);
        }
        auto store = Store::open(path);
        const auto& report = store.recovery();
        REQUIRE(report.interrupted_runs == std::vector<int64_t>{k.run_id});
        auto run = store.get_run(k.run_id);
        REQUIRE(run);
        CHECK(run->status == RunStatus::interrupted);
        REQUIRE(run->reason);
        CHECK_THAT(*run->reason, Catch::Contains("process " + std::to_string(k.pid)) && Catch::Contains("prefix"));
        CHECK(run->finished_at);
        CHECK(run->writer.pid == k.pid);
        // The prefix is of *that* run: each stored event is the one the child sent with that seq.
        auto events = store.load_events(k.run_id);
        CHECK(run->breaks == static_cast<int64_t>(events.size()));
        int64_t mismatched = 0, first_mismatch = 0;
        for (const auto& e : events) {
            auto want = synthetic_event(e.seq);
            bool same = e.beam_id == want.beam_id && e.energy == want.energy &&
                        e.t == static_cast<double>(want.step) && e.x == want.midpoint.x;
            if (!same && mismatched++ == 0) first_mismatch = e.seq;
        }
        INFO("first mismatch at seq " << first_mismatch);
        CHECK(mismatched == 0);
    }
    // Opening again finds nothing more to repair, and earlier runs keep their events.
    auto store = Store::open(path);
    CHECK(store.recovery().interrupted_runs.empty());
    for (auto id : killed_runs) CHECK(store.get_run(id)->status == RunStatus::interrupted);
    RawDb raw(path, true);
    CHECK(raw.text("PRAGMA integrity_check") == "ok");
}

TEST_CASE("a running run of a live process is not interrupted by another open", "[store][crash]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto first = Store::open(path);
    auto run_id = begin_simulated_run(first);
    auto second = Store::open(path);
    CHECK(second.recovery().interrupted_runs.empty());
    CHECK(second.get_run(run_id)->status == RunStatus::running);
    CHECK(is_alive(current_process()));
    // A pid that is alive but is another process (token differs) counts as dead.
    auto impostor = current_process();
    impostor.token += "-other";
    CHECK_FALSE(is_alive(impostor));
    auto elsewhere = current_process();
    elsewhere.host += ".elsewhere";
    CHECK_FALSE(is_alive(elsewhere));
}
