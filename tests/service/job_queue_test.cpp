// The worker pool's own behaviour, with a scripted run function in place of the engine so
// that timing is exact: claiming, settling by outcome, cancellation through the in-process
// flag and through the store, the graceful stop, several workers.
#include <catch2/catch.hpp>

#include <atomic>

#include "service_fixture.hpp"

using namespace rockdem;
using namespace rockdem::jobs;
using namespace std::chrono_literals;

namespace {

/// A run of `steps` steps of 2 ms each that honours the cancel flag between steps, as the
/// engine does; `fail_with` makes it throw instead of finishing.
struct ScriptedRun {
    int steps = 50;
    Phase phase = Phase::loading;   ///< the phase it reports
    std::string fail_with;
    std::shared_ptr<std::atomic<int>> started = std::make_shared<std::atomic<int>>(0);
    std::shared_ptr<std::atomic<int>> concurrent = std::make_shared<std::atomic<int>>(0);
    std::shared_ptr<std::atomic<int>> max_concurrent = std::make_shared<std::atomic<int>>(0);

    RunOutcome operator()(const std::filesystem::path&, const RunConfig&, const std::string&, const RunHooks& hooks) const {
        ++*started;
        int now = ++*concurrent;
        int seen = *max_concurrent;
        while (now > seen && !max_concurrent->compare_exchange_weak(seen, now)) {
        }
        RunOutcome out;
        out.run_id = 42;
        out.status = store::RunStatus::succeeded;
        for (int s = 0; s < steps; ++s) {
            if (hooks.cancel && *hooks.cancel) {
                out.status = store::RunStatus::cancelled;
                out.reason = "cancelled";
                break;
            }
            std::this_thread::sleep_for(2ms);
            if (hooks.on_progress) hooks.on_progress(Progress{phase, s, 0, double(s) / steps});
        }
        --*concurrent;
        if (!fail_with.empty() && out.status == store::RunStatus::succeeded) throw std::runtime_error(fail_with);
        return out;
    }
};

QueueOptions fast_options(int workers = 1) {
    QueueOptions o;
    o.workers = workers;
    o.idle_poll = 20ms;
    o.cancel_poll = 10ms;
    return o;
}

store::JobRecord wait_final(store::Store& s, int64_t id, std::chrono::milliseconds timeout = 5000ms) {
    test::wait_until([&] {
        auto st = s.get_job(id)->state;
        return st != store::JobState::queued && st != store::JobState::running;
    }, timeout);
    return *s.get_job(id);
}

}  // namespace

TEST_CASE("workers take queued jobs and settle them by the run's outcome", "[service][queue]") {
    test::TempDir dir;
    auto db = dir / "q.sqlite";
    auto store = store::Store::open(db);
    auto good = store.enqueue_job(R"({"sample":{"particles":300}})", 25).job.id;
    auto invalid = store.enqueue_job(R"({"sample":{"particles":-1}})", 25).job.id;  // bypassed the API
    ScriptedRun ok;
    ok.steps = 5;
    JobQueue queue(db, fast_options(), ok);
    queue.start();
    CHECK(wait_final(store, good).state == store::JobState::succeeded);
    auto bad = wait_final(store, invalid);
    CHECK(bad.state == store::JobState::failed);
    CHECK_THAT(bad.error.value_or(""), Catch::Contains("sample.particles"));
    queue.stop();

    ScriptedRun throws;
    throws.steps = 3;
    throws.fail_with = "engine exploded at step 3";
    auto doomed = store.enqueue_job("{}", 25).job.id;
    JobQueue q2(db, fast_options(), throws);
    q2.start();
    q2.wake();
    auto failed = wait_final(store, doomed);
    CHECK(failed.state == store::JobState::failed);
    CHECK(failed.error == "engine exploded at step 3");
}

TEST_CASE("cancel stops a running job at its next step, in-process or through the store", "[service][queue]") {
    test::TempDir dir;
    auto db = dir / "q.sqlite";
    auto store = store::Store::open(db);
    ScriptedRun slow;
    slow.steps = 100000;  // 200 s unless cancelled
    slow.phase = Phase::preparing;
    JobQueue queue(db, fast_options(), slow);
    queue.start();

    auto a = store.enqueue_job("{}", 25).job.id;
    queue.wake();
    REQUIRE(test::wait_until([&] { return queue.running_jobs() == std::vector<int64_t>{a}; }, 2000ms));
    // Preparation has no run (and no run writer) yet: the pool keeps the job's progress current.
    CHECK(test::wait_until([&] {
        auto p = store.get_job(a)->progress;
        return p.phase == "preparing" && p.step > 0;
    }, 2000ms));
    auto t0 = std::chrono::steady_clock::now();
    store.request_cancel(a);
    queue.cancel(a);
    auto ended = wait_final(store, a);
    CHECK(ended.state == store::JobState::cancelled);
    CHECK(std::chrono::steady_clock::now() - t0 < 1s);

    // Another process's cancel is only in the store: the worker's poll finds it.
    auto b = store.enqueue_job("{}", 25).job.id;
    queue.wake();
    REQUIRE(test::wait_until([&] { return queue.running_jobs() == std::vector<int64_t>{b}; }, 2000ms));
    t0 = std::chrono::steady_clock::now();
    store::Store::open(db).request_cancel(b);
    CHECK(wait_final(store, b).state == store::JobState::cancelled);
    CHECK(std::chrono::steady_clock::now() - t0 < 1s);
}

TEST_CASE("stop interrupts running jobs, settles them as failed and leaves queued ones queued", "[service][queue]") {
    test::TempDir dir;
    auto db = dir / "q.sqlite";
    auto store = store::Store::open(db);
    ScriptedRun slow;
    slow.steps = 100000;
    auto running = store.enqueue_job("{}", 25).job.id;
    auto waiting = store.enqueue_job("{}", 25).job.id;
    {
        JobQueue queue(db, fast_options(), slow);
        queue.start();
        REQUIRE(test::wait_until([&] { return !queue.running_jobs().empty(); }, 2000ms));
        auto t0 = std::chrono::steady_clock::now();
        queue.stop();
        CHECK(std::chrono::steady_clock::now() - t0 < 1s);
    }
    auto r = *store.get_job(running);
    CHECK(r.state == store::JobState::failed);
    CHECK_THAT(r.error.value_or(""), Catch::StartsWith("interrupted: the service was stopped"));
    CHECK(store.get_job(waiting)->state == store::JobState::queued);
    CHECK(*slow.started == 1);
}

TEST_CASE("several workers run jobs at once, each job exactly once", "[service][queue]") {
    test::TempDir dir;
    auto db = dir / "q.sqlite";
    auto store = store::Store::open(db);
    std::vector<int64_t> ids;
    for (int k = 0; k < 6; ++k) ids.push_back(store.enqueue_job("{}", 25).job.id);
    ScriptedRun run;
    run.steps = 50;  // 100 ms each
    JobQueue queue(db, fast_options(3), run);
    queue.start();
    for (auto id : ids) CHECK(wait_final(store, id).state == store::JobState::succeeded);
    CHECK(*run.started == 6);
    CHECK(*run.max_concurrent == 3);
    for (auto id : ids) CHECK(store.get_job(id)->attempts == 1);
    CHECK_THROWS_AS(JobQueue(db, fast_options(0), run).start(), std::invalid_argument);
}
