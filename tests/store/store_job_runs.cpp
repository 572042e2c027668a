// A job's run exists from the moment the job is enqueued (docs/model.md §15: POST /jobs answers with its
// run_id): it is 'queued' with no sample, is started by the worker once the sample is ready,
// and ends with its job when the job ends (or is recovered) before the run started.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

RunRecord run_of(const Store& store, const JobRecord& job) {
    REQUIRE(job.run_id);
    auto run = store.get_run(*job.run_id);
    REQUIRE(run);
    return *run;
}

int64_t a_sample(Store& store) { return store.save_sample("seed=1;sample={}", 1, R"({"particles":5})", tiny_sample(5)); }

/// A worker process that claims the oldest queued job, optionally starts its run, and dies
/// without finishing either. Returns the job id it claimed (-1 for none).
int64_t claim_and_die(const std::filesystem::path& path, bool start_the_run) {
    int fds[2];
    REQUIRE(pipe(fds) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        int64_t id = -1;
        try {
            auto store = Store::open(path);
            if (auto job = store.claim_job()) {
                id = job->id;
                if (start_the_run) store.start_run(*job->run_id, {a_sample(store), false, 1, 0.1});
            }
        } catch (...) {
            id = -2;
        }
        if (write(fds[1], &id, sizeof id) != sizeof id) _exit(2);
        _exit(0);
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

TEST_CASE("enqueue_job creates a queued run linked to the job, and a replay creates nothing", "[store][jobs][runs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto first = store.enqueue_job(R"({"seed":7,"analysis":{"tc":40}})", 40, std::string("k"));
    REQUIRE(first.created);
    auto run = run_of(store, first.job);
    CHECK(run.kind == RunKind::simulated);
    CHECK(run.status == RunStatus::queued);
    CHECK_FALSE(run.sample_id);
    CHECK(run.config_json == R"({"seed":7,"analysis":{"tc":40}})");
    CHECK(run.tc == 40);
    CHECK(run.writer.pid == getpid());
    CHECK_FALSE(run.provenance.version.empty());
    CHECK_FALSE(run.finished_at);
    CHECK(store.count_runs() == 1);

    auto replay = store.enqueue_job(R"({"seed":7,"analysis":{"tc":40}})", 40, std::string("k"));
    CHECK_FALSE(replay.created);
    CHECK(replay.job.id == first.job.id);
    CHECK(replay.job.run_id == first.job.run_id);
    CHECK(store.count_runs() == 1);
    CHECK(store.count_jobs() == 1);

    // A bad tc or configuration stores neither the job nor its run.
    CHECK_THROWS_WITH(store.enqueue_job("{}", 0), Catch::Contains("tc"));
    CHECK_THROWS_WITH(store.enqueue_job("{not json", 25), Catch::Contains("CHECK"));
    CHECK(store.count_runs() == 1);
    CHECK(store.count_jobs() == 1);
}

TEST_CASE("the schema lets only a queued or unstarted simulated run lack a sample", "[store][runs][schema]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    const int64_t run_id = *store.enqueue_job("{}", 25).job.run_id;
    RawDb raw(path);
    const std::string where = " WHERE id = " + std::to_string(run_id);
    CHECK_THAT(raw.exec("UPDATE runs SET status = 'running'" + where), Catch::Contains("CHECK"));
    CHECK_THAT(raw.exec("UPDATE runs SET status = 'succeeded'" + where), Catch::Contains("CHECK"));
    CHECK_THAT(raw.exec("UPDATE runs SET status = 'interrupted'" + where), Catch::Contains("CHECK"));
    CHECK_THAT(raw.exec("UPDATE runs SET kind = 'imported'" + where), Catch::Contains("CHECK"));  // imported never queued
    CHECK(raw.exec("UPDATE runs SET status = 'failed'" + where).empty());
    CHECK(raw.exec("UPDATE runs SET status = 'cancelled'" + where).empty());
}

TEST_CASE("start_run moves a queued run to running once, as this process", "[store][jobs][runs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto job = store.enqueue_job("{}", 25).job;
    const int64_t run_id = *job.run_id;
    const int64_t sample_id = a_sample(store);
    REQUIRE(store.claim_job());
    store.start_run(run_id, {sample_id, true, 3, 0.125});
    auto run = *store.get_run(run_id);
    CHECK(run.status == RunStatus::running);
    CHECK(run.sample_id == sample_id);
    CHECK(run.sample_reused);
    CHECK(run.provenance.threads == 3);
    CHECK(run.dt == 0.125);
    CHECK(run.writer.pid == getpid());

    CHECK_THROWS_WITH(store.start_run(run_id, {sample_id, false, 1, 0.1}), Catch::Contains("not 'queued'"));
    store.finish_run(run_id, {});
    CHECK_THROWS_WITH(store.start_run(run_id, {sample_id, false, 1, 0.1}), Catch::Contains("'succeeded', not 'queued'"));
    CHECK_THROWS_WITH(store.start_run(9999, {sample_id, false, 1, 0.1}), Catch::Contains("no run"));
    auto begun = begin_simulated_run(store, "seed=2;sample={}");
    CHECK_THROWS_WITH(store.start_run(begun, {sample_id, false, 1, 0.1}), Catch::Contains("'running', not 'queued'"));
    // An unknown sample is refused (foreign key), and the run stays queued.
    const int64_t other = *store.enqueue_job("{}", 25).job.run_id;
    CHECK_THROWS_AS(store.start_run(other, {424242, false, 1, 0.1}), StoreError);
    CHECK(store.get_run(other)->status == RunStatus::queued);
}

TEST_CASE("a job that ends before its run started takes the run with it", "[store][jobs][runs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto queued = store.enqueue_job("{}", 25).job;       // cancelled while queued
    auto preparing = store.enqueue_job("{}", 25).job;    // sample preparation fails
    auto cancelled = store.enqueue_job("{}", 25).job;    // cancelled while preparing
    auto started = store.enqueue_job("{}", 25).job;      // its run started: finish_job leaves it alone

    auto c = store.request_cancel(queued.id);
    CHECK(c->state == JobState::cancelled);
    auto r = run_of(store, *c);
    CHECK(r.status == RunStatus::cancelled);
    CHECK(r.finished_at);
    CHECK_THAT(r.reason.value_or(""), Catch::Contains("cancelled while queued"));

    REQUIRE(store.claim_job()->id == preparing.id);
    CHECK(store.finish_job(preparing.id, JobState::failed, std::string("deposition diverged")));
    r = run_of(store, preparing);
    CHECK(r.status == RunStatus::failed);
    CHECK(r.reason == "deposition diverged");
    CHECK(r.finished_at);

    REQUIRE(store.claim_job()->id == cancelled.id);
    store.request_cancel(cancelled.id);
    CHECK(run_of(store, cancelled).status == RunStatus::queued);  // the worker has not stopped yet
    CHECK(store.finish_job(cancelled.id, JobState::cancelled));
    CHECK(run_of(store, cancelled).status == RunStatus::cancelled);

    REQUIRE(store.claim_job()->id == started.id);
    store.start_run(*started.run_id, {a_sample(store), false, 1, 0.1});
    CHECK(store.finish_job(started.id, JobState::failed, std::string("engine failure")));
    CHECK(run_of(store, started).status == RunStatus::running);  // the pipeline finishes its own run
    RunFinish failed;
    failed.status = RunStatus::failed;
    failed.reason = "engine failure";
    store.finish_run(*started.run_id, failed);
    CHECK(run_of(store, started).status == RunStatus::failed);
}

TEST_CASE("recovery keeps a queued run with its re-queued job and settles it otherwise", "[store][jobs][runs][recovery]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t job_id = 0, run_id = 0, cancel_id = 0;
    {
        auto store = Store::open(path);
        auto job = store.enqueue_job("{}", 25).job;
        job_id = job.id;
        run_id = *job.run_id;
        cancel_id = store.enqueue_job("{}", 25).job.id;
    }
    // Died while preparing the sample (run still queued): the job is re-queued with the same run.
    REQUIRE(claim_and_die(path, false) == job_id);
    {
        auto store = Store::open(path);
        CHECK(store.recovery().requeued_jobs == std::vector<int64_t>{job_id});
        CHECK(store.recovery().interrupted_runs.empty());
        auto job = *store.get_job(job_id);
        CHECK(job.state == JobState::queued);
        CHECK(job.run_id == run_id);
        CHECK(store.get_run(run_id)->status == RunStatus::queued);
    }
    // Died again before starting it: the job fails after its second attempt, and its run with it.
    REQUIRE(claim_and_die(path, false) == job_id);
    {
        auto store = Store::open(path);
        CHECK(store.recovery().failed_jobs == std::vector<int64_t>{job_id});
        auto run = *store.get_run(run_id);
        CHECK(run.status == RunStatus::failed);
        CHECK_THAT(run.reason.value_or(""), Catch::Contains("attempt 2 of 2") && Catch::Contains("never started"));
        CHECK(store.count_runs() == 2);
    }
    // A cancel requested while the worker prepared: job and queued run end cancelled.
    REQUIRE(claim_and_die(path, false) == cancel_id);
    REQUIRE(RawDb(path).exec("UPDATE jobs SET cancel_requested = 1 WHERE id = " + std::to_string(cancel_id)).empty());
    {
        auto store = Store::open(path);
        CHECK(store.recovery().cancelled_jobs == std::vector<int64_t>{cancel_id});
        auto run = run_of(store, *store.get_job(cancel_id));
        CHECK(run.status == RunStatus::cancelled);
        CHECK_THAT(run.reason.value_or(""), Catch::Contains("cancel was requested"));
    }
}

TEST_CASE("a re-queued job whose run had started gets a new queued run", "[store][jobs][runs][recovery]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t job_id = 0, first_run = 0;
    {
        auto store = Store::open(path);
        auto job = store.enqueue_job(R"({"seed":3})", 17).job;
        job_id = job.id;
        first_run = *job.run_id;
    }
    REQUIRE(claim_and_die(path, true) == job_id);
    auto store = Store::open(path);
    CHECK(store.recovery().interrupted_runs == std::vector<int64_t>{first_run});
    CHECK(store.recovery().requeued_jobs == std::vector<int64_t>{job_id});
    CHECK(store.get_run(first_run)->status == RunStatus::interrupted);  // its events stay its own
    auto job = *store.get_job(job_id);
    REQUIRE(job.run_id);
    CHECK(*job.run_id != first_run);
    auto next = *store.get_run(*job.run_id);
    CHECK(next.status == RunStatus::queued);
    CHECK(next.config_json == R"({"seed":3})");
    CHECK(next.tc == 17);
    CHECK(store.count_runs() == 2);
}

TEST_CASE("a re-queued job whose started run has a checkpoint keeps that run, to be resumed", "[store][jobs][runs][recovery]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t job_id = 0, first_run = 0;
    {
        auto store = Store::open(path);
        auto job = store.enqueue_job(R"({"seed":3})", 17).job;
        job_id = job.id;
        first_run = *job.run_id;
    }
    REQUIRE(claim_and_die(path, true) == job_id);
    // The dead worker had recorded a checkpoint (as its StoreWriter does).
    REQUIRE(RawDb(path).exec("UPDATE runs SET checkpoint_step = 500, checkpoint_breaks = 3, checkpoint_path = 'c.ckpt' "
                             "WHERE id = " + std::to_string(first_run)).empty());
    auto store = Store::open(path);
    CHECK(store.recovery().interrupted_runs == std::vector<int64_t>{first_run});
    CHECK(store.recovery().requeued_jobs == std::vector<int64_t>{job_id});
    auto job = *store.get_job(job_id);
    CHECK(job.state == JobState::queued);
    CHECK(job.run_id == first_run);
    CHECK(store.get_run(first_run)->status == RunStatus::interrupted);
    CHECK(store.count_runs() == 1);
}
