#pragma once
// The worker pool behind POST /jobs: `workers` threads take queued jobs from the store
// (Store::claim_job, so several processes may share one queue), run each through
// execute_run off the HTTP threads, and settle the job from the run's outcome.
//
// Cancellation: cancel(id) sets the running job's CancelFlag at once; a worker also polls the
// store's cancel_requested flag (at most every `cancel_poll`) so a cancel recorded by another
// process is seen too. Either way the engine stops at the next step boundary.
//
// Graceful stop (stop(), on SIGTERM/SIGINT): no job is claimed any more; every running job is
// interrupted at its next step boundary. A job in its loading phase writes a checkpoint there,
// its run ends 'interrupted' with it, and the job goes back to the queue with that run: the
// next start resumes it where it stopped (nothing is recomputed, so re-queuing costs nothing).
// A job stopped before its loading began has no checkpoint; its run ends 'interrupted' with the
// events already written and the job `failed`, saying so: re-running a sample preparation
// nobody asked for again is not the stop's business.
// (A process that dies without stopping — SIGKILL, a crash — leaves its job 'running'; the
// store's recovery re-queues it once (with its run when that has a checkpoint, to be resumed)
// and fails it after a second death, schema/README.md. The
// pool runs that recovery every `sweep_interval`, so a live server takes over the jobs of a dead
// one on the same store without waiting for a restart or a new job.)
//
// A job whose end cannot be recorded (the disk is full, the store locked past its timeout) is
// not forgotten: its outcome is kept in memory, shown by unrecorded_ends(), and recorded at the
// next sweep that succeeds — the job's run, if still 'running', ends 'failed' with the reason.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "config/run_config.hpp"
#include "jobs/run_pipeline.hpp"
#include "store/store.hpp"

namespace rockdem::jobs {

struct QueueOptions {
    int workers = 1;
    /// How often an idle worker looks for work enqueued without wake() (e.g. by another process).
    std::chrono::milliseconds idle_poll{500};
    /// How often a running job re-reads its cancel_requested flag from the store (and, while
    /// its sample is prepared, writes its progress to the job row).
    std::chrono::milliseconds cancel_poll{250};
    /// Bounds applied again when a job is taken (its configuration was validated on submit).
    config::Limits limits{200000, false};
    /// How often the pool retries unrecorded job ends and sweeps for jobs of dead processes.
    std::chrono::milliseconds sweep_interval{10000};
};

/// A job that ended here whose end the store has not taken yet.
struct UnrecordedEnd {
    int64_t job_id = 0;
    std::optional<int64_t> run_id;
    store::JobState state = store::JobState::failed;  ///< the outcome to record
    std::optional<std::string> error;                 ///< the job's error to record
    std::string store_error;                          ///< why recording failed (the last try)
};

/// execute_run's signature: the pool runs jobs through it (tests may pass their own).
using RunFunction = std::function<RunOutcome(const std::filesystem::path&, const RunConfig&, const std::string&,
                                             const RunHooks&)>;

class JobQueue {
public:
    JobQueue(std::filesystem::path db_path, QueueOptions options, RunFunction run = execute_run);
    JobQueue(const JobQueue&) = delete;
    JobQueue& operator=(const JobQueue&) = delete;
    /// stop().
    ~JobQueue();

    /// Starts the workers. Throws std::invalid_argument for workers < 1.
    void start();
    /// A job was enqueued: an idle worker claims it now instead of at its next poll.
    void wake();
    /// Stops job `job_id` at its next step boundary if a worker of this pool runs it. The
    /// caller records the request in the store first (Store::request_cancel).
    void cancel(int64_t job_id);
    /// Graceful stop (see above); blocks until every worker has settled its job and exited.
    void stop();

    /// Ids of the jobs the workers are running now.
    std::vector<int64_t> running_jobs() const;
    /// Jobs that ended but whose end is not recorded yet (retried every sweep_interval).
    std::vector<UnrecordedEnd> unrecorded_ends() const;
    std::optional<UnrecordedEnd> unrecorded_end(int64_t job_id) const;

private:
    struct Running {
        CancelFlag flag{false};
        std::atomic<bool> user_cancel{false};
        std::atomic<bool> service_stopping{false};  ///< set with flag by stop(): the run ends interrupted
    };

    void work_loop(int worker);
    void run_job(store::Store& store, const store::JobRecord& job);
    void sweep_loop();
    /// One sweep: retry unrecorded ends, then recover jobs of dead processes.
    void sweep(std::optional<store::Store>& store);
    /// Records a job's end; on failure keeps it for the sweep. Returns whether it was recorded.
    bool record_end(store::Store& store, UnrecordedEnd end);
    std::shared_ptr<Running> enter(int64_t job_id);
    void leave(int64_t job_id);

    std::filesystem::path db_path_;
    QueueOptions options_;
    RunFunction run_;

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    bool stopping_ = false;
    bool woken_ = false;
    std::map<int64_t, std::shared_ptr<Running>> running_;
    std::map<int64_t, UnrecordedEnd> unrecorded_;
    std::vector<std::thread> threads_;
    std::thread sweeper_;
};

}  // namespace rockdem::jobs
