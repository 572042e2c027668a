// The persistent job queue of the HTTP service, and its start-up recovery policy.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("jobs are enqueued idempotently and claimed oldest first", "[store][jobs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto a = store.enqueue_job(R"({"seed":1})", 25, std::string("key-a"));
    CHECK(a.created);
    CHECK(a.job.state == JobState::queued);
    CHECK(a.job.idempotency_key == "key-a");
    auto again = store.enqueue_job(R"({"seed":99})", 25, std::string("key-a"));
    CHECK_FALSE(again.created);
    CHECK(again.job.id == a.job.id);
    CHECK(again.job.config_json == R"({"seed":1})");  // the first request stands
    auto b = store.enqueue_job(R"({"seed":2})", 25);
    auto c = store.enqueue_job(R"({"seed":3})", 25);
    CHECK(b.created);
    CHECK(store.count_jobs() == 3);
    CHECK_THROWS_WITH(store.enqueue_job("{not json", 25), Catch::Contains("CHECK"));
    CHECK(store.count_jobs() == 3);

    auto first = store.claim_job();
    REQUIRE(first);
    CHECK(first->id == a.job.id);
    CHECK(first->state == JobState::running);
    CHECK(first->attempts == 1);
    CHECK(first->started_at);
    REQUIRE(first->worker);
    CHECK(first->worker->pid == getpid());
    CHECK(store.claim_job()->id == b.job.id);
    CHECK(store.claim_job()->id == c.job.id);
    CHECK_FALSE(store.claim_job());

    store.update_job_progress(a.job.id, {Phase::loading, 10, 1e-6, 0.5});
    CHECK(store.get_job(a.job.id)->progress.phase == "loading");
    CHECK(store.finish_job(a.job.id, JobState::succeeded));
    CHECK_FALSE(store.finish_job(a.job.id, JobState::failed, std::string("late")));  // already final
    CHECK(store.get_job(a.job.id)->state == JobState::succeeded);
    CHECK(store.finish_job(b.job.id, JobState::failed, std::string("boom")));
    CHECK(store.get_job(b.job.id)->error == "boom");
    CHECK(store.get_job(b.job.id)->finished_at);
    CHECK_THROWS_AS(store.finish_job(c.job.id, JobState::running), StoreError);
    CHECK_THROWS_WITH(store.finish_job(77, JobState::failed), Catch::Contains("no job"));

    auto page = store.list_jobs({2, 0});
    REQUIRE(page.size() == 2);
    CHECK(page[0].id == c.job.id);  // newest first
    CHECK(store.list_jobs({2, 2}).size() == 1);
    CHECK_FALSE(store.get_job(77));
}

TEST_CASE("cancelling: queued at once, running by request, finished unchanged", "[store][jobs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto running = store.enqueue_job("{}", 25).job;
    auto queued = store.enqueue_job("{}", 25).job;
    REQUIRE(store.claim_job()->id == running.id);

    auto q = store.request_cancel(queued.id);
    CHECK(q->state == JobState::cancelled);
    CHECK(q->finished_at);
    CHECK_FALSE(store.claim_job());  // a cancelled job is never claimed

    CHECK_FALSE(store.cancel_requested(running.id));
    auto r = store.request_cancel(running.id);
    CHECK(r->state == JobState::running);
    CHECK(r->cancel_requested);
    CHECK(store.cancel_requested(running.id));
    CHECK(store.finish_job(running.id, JobState::cancelled));
    CHECK(store.request_cancel(running.id)->state == JobState::cancelled);
    CHECK_FALSE(store.request_cancel(12345));
}

namespace {
/// A worker process that claims one job and dies without finishing it.
int64_t claim_in_dying_child(const std::filesystem::path& path) {
    int fds[2];
    REQUIRE(pipe(fds) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        int64_t id = -1;
        try {
            auto store = Store::open(path);
            if (auto job = store.claim_job()) id = job->id;
        } catch (...) {
        }
        if (write(fds[1], &id, sizeof id) != sizeof id) _exit(2);
        _exit(0);  // no finish_job: the worker "crashed"
    }
    close(fds[1]);
    int64_t id = -1;
    REQUIRE(read(fds[0], &id, sizeof id) == sizeof id);
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return id;
}
}  // namespace

TEST_CASE("jobs of a dead worker are re-queued once, then failed", "[store][jobs][recovery]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t job_id = 0, cancelled_id = 0;
    {
        auto store = Store::open(path);
        job_id = store.enqueue_job("{}", 25).job.id;
        cancelled_id = store.enqueue_job("{}", 25).job.id;
    }
    REQUIRE(claim_in_dying_child(path) == job_id);
    {
        auto store = Store::open(path);
        CHECK(store.recovery().requeued_jobs == std::vector<int64_t>{job_id});
        auto job = store.get_job(job_id);
        CHECK(job->state == JobState::queued);
        CHECK(job->attempts == 1);
        CHECK_FALSE(job->worker);
        CHECK_THAT(job->error.value_or(""), Catch::Contains("re-queued"));
    }
    REQUIRE(claim_in_dying_child(path) == job_id);  // the oldest queued job again
    {
        auto store = Store::open(path);
        CHECK(store.recovery().failed_jobs == std::vector<int64_t>{job_id});
        auto job = store.get_job(job_id);
        CHECK(job->state == JobState::failed);
        CHECK(job->attempts == 2);
        CHECK(job->finished_at);
        CHECK_THAT(job->error.value_or(""), Catch::Contains("attempt 2 of 2"));
    }
    REQUIRE(claim_in_dying_child(path) == cancelled_id);
    // A cancel that was requested while the worker still ran (as POST /jobs/<id>/cancel does):
    REQUIRE(RawDb(path).exec("UPDATE jobs SET cancel_requested = 1 WHERE id = " + std::to_string(cancelled_id)).empty());
    {
        auto store = Store::open(path);
        CHECK(store.recovery().cancelled_jobs == std::vector<int64_t>{cancelled_id});
        CHECK(store.recovery().requeued_jobs.empty());
        auto job = store.get_job(cancelled_id);
        CHECK(job->state == JobState::cancelled);
        CHECK_THAT(job->error.value_or(""), Catch::Contains("cancel was requested"));
    }
}
