#pragma once
// The event store: one SQLite file (schema/README.md). A Store is one connection guarded by a
// mutex, so one Store may be shared by threads; for throughput give each thread its own.
// Streaming a run's events goes through StoreWriter (store_writer.hpp), which has its own
// connection and thread. Every failure is a StoreError naming the file and SQLite's message.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "store/ensemble_records.hpp"
#include "store/records.hpp"
#include "store/store_error.hpp"

namespace rockdem::store {

/// The job queue holds as many queued jobs as it was allowed: nothing was enqueued.
struct QueueFull : std::runtime_error {
    QueueFull(int64_t queued_, int64_t max_queued_)
        : std::runtime_error(std::to_string(queued_) + " jobs are queued, the limit is " + std::to_string(max_queued_)),
          queued(queued_), max_queued(max_queued_) {}
    int64_t queued, max_queued;
};

struct OpenOptions {
    int busy_timeout_ms = 5000;     ///< how long a statement waits for another writer's lock
};

/// Paging for the list functions: `limit` rows after skipping `offset`, newest first.
struct Page {
    int64_t limit = 100;
    int64_t offset = 0;
};

class Store {
public:
    /// Opens (creating if absent) read-write: verifies the file is a rockdem store of a schema
    /// version this build knows (before changing anything), enables WAL and verifies it, sets
    /// synchronous=NORMAL, busy_timeout and foreign keys, applies pending migrations (each in
    /// its own transaction) and recovers runs and jobs left 'running' by dead processes.
    static Store open(const std::filesystem::path& path, OpenOptions options = {});
    /// Opens an existing store for queries only (SQLITE_OPEN_READONLY, query_only); never
    /// migrates or recovers; refuses a file that is not an up-to-date rockdem store.
    static Store open_readonly(const std::filesystem::path& path, OpenOptions options = {});

    Store(Store&&) noexcept;
    Store& operator=(Store&&) noexcept;
    ~Store();

    const std::filesystem::path& path() const;
    bool read_only() const;
    /// PRAGMA user_version of the file.
    int schema_version() const;
    /// The number of migrations this build carries (= the version open() migrates to).
    static int latest_schema_version();
    /// What open() repaired; empty for read-only stores.
    const RecoveryReport& recovery() const;
    /// Runs recovery again (open() already did): for a long-lived service that wants to sweep.
    RecoveryReport recover();

    // --- samples -------------------------------------------------------------------------
    /// The stored sample with this key (canonical seed + sample configuration), if any.
    std::optional<SampleRecord> find_sample(const std::string& key) const;
    std::optional<SampleRecord> get_sample(int64_t sample_id) const;
    /// Particles, beams, container and figures of a stored sample, exactly as saved.
    Sample load_sample(int64_t sample_id) const;
    /// Stores a prepared sample in one transaction and returns its id. When a sample with the
    /// same key is already stored (another process prepared it meanwhile) nothing is written
    /// and the existing id is returned.
    int64_t save_sample(const std::string& key, int64_t seed, const std::string& config_json,
                        const Sample& sample);

    // --- runs ----------------------------------------------------------------------------
    /// Inserts a run with status 'running', stamped with this process (pid, host, token) and
    /// the provenance (version, git commit, host, threads). Returns its id.
    int64_t begin_run(const NewRun& run);
    /// Starts a 'queued' run (a job's, made by enqueue_job): status 'running', its sample,
    /// threads, dt and sample_reused, and this process as its writer. Throws StoreError when
    /// the run is unknown, not simulated or not 'queued' (a run starts once).
    void start_run(int64_t run_id, const RunStart& start);
    /// Records how a 'running' simulated run keeps time (mode, Δt, rate, wave speed, Q_H, the
    /// adiabatic hold; RunRecord::time_scale says which fields have columns); its tc_steps
    /// becomes the run's tc, its hold the driving. Throws StoreError when the run is not a
    /// running simulated one or tc_steps is not > 0 or hold_steps < 0.
    void record_time_scale(int64_t run_id, const TimeScale& time_scale);
    /// Ends a 'running' run: status, reason, timings and summary (see RunFinish). Close the
    /// run's StoreWriter first, so the counts include every event. Throws StoreError when the
    /// run is unknown or no longer running.
    void finish_run(int64_t run_id, const RunFinish& finish);
    /// Moves an 'interrupted' simulated run that has a checkpoint back to 'running' (reason and
    /// finished_at cleared, resumes + 1, this process as its writer). Its events stay; the
    /// resumed StoreWriter continues after them (WriterOptions::resume). Throws StoreError
    /// otherwise.
    void resume_run(int64_t run_id);
    std::optional<RunRecord> get_run(int64_t run_id) const;
    /// Newest first. Without `include_unstarted`, runs that were cancelled before they had a
    /// sample (their job was cancelled while queued or preparing: no data at all) are left out.
    std::vector<RunRecord> list_runs(Page page = {}, bool include_unstarted = true) const;
    int64_t count_runs(bool include_unstarted = true) const;

    // --- break events --------------------------------------------------------------------
    /// Events with seq > after_seq in seq order, at most `limit` (negative = all).
    std::vector<StoredBreak> load_events(int64_t run_id, int64_t after_seq = 0,
                                         int64_t limit = -1) const;
    /// All events of a run in seq order as columns (t, x, y, z, energy, strain): the compact
    /// form for burst projections over long runs.
    EventColumns load_event_columns(int64_t run_id) const;
    int64_t count_events(int64_t run_id) const;
    /// Appends an external catalogue's events to a run of kind 'imported' in one transaction,
    /// sorted stably by t, seq continuing after the stored ones. Rejects non-finite values
    /// (naming the row) and writes nothing then.
    void import_events(int64_t run_id, std::span<const ImportedEvent> rows);
    /// begin_run(kind imported) + import_events + finish_run(succeeded) in one transaction:
    /// either the whole catalogue is a run or nothing is stored. Returns the run id.
    int64_t create_imported_run(const NewRun& run, std::span<const ImportedEvent> rows);

    // --- curve ---------------------------------------------------------------------------
    std::vector<CurveRow> load_curve(int64_t run_id) const;

    // --- bursts (projection cache per run and tc) ----------------------------------------
    /// Replaces the cached bursts of (run_id, tc) in one transaction (zero rows is a valid
    /// cache entry: "this tc gives no bursts").
    void replace_bursts(int64_t run_id, double tc, std::span<const BurstRow> rows);
    /// The cached bursts in idx order, or nullopt when (run_id, tc) is not cached.
    std::optional<std::vector<BurstRow>> load_bursts(int64_t run_id, double tc) const;
    /// The number of cached bursts, or nullopt when (run_id, tc) is not cached.
    std::optional<int64_t> count_bursts(int64_t run_id, double tc) const;

    // --- jobs (the HTTP service's persistent queue) --------------------------------------
    struct Enqueued {
        JobRecord job;
        bool created = false;       ///< false: the idempotency key was known, `job` is that job
    };
    /// Adds a 'queued' job and, in the same transaction, its run: kind simulated, status
    /// 'queued', no sample yet, the configuration, `tc` (the configuration's analysis.tc) and
    /// this process's provenance; jobs.run_id points at it. With an idempotency key already
    /// used, returns that job unchanged and creates nothing.
    /// With `max_queued`, a new job that would make more than that many jobs queued throws
    /// QueueFull and writes nothing (a known idempotency key still returns its job).
    Enqueued enqueue_job(const std::string& config_json, double tc,
                         const std::optional<std::string>& idempotency_key = std::nullopt,
                         std::optional<int64_t> max_queued = std::nullopt);
    /// Atomically takes the oldest queued job: state 'running', started_at, worker = this
    /// process, attempts + 1. nullopt when the queue is empty.
    std::optional<JobRecord> claim_job();
    /// A running job whose worker stopped on request (service shutdown) and whose run is
    /// 'interrupted' with a checkpoint goes back to 'queued' with the same run, so the next
    /// worker resumes it. The stopped attempt is not counted (attempts − 1): it did not die.
    /// Returns false (and changes nothing) otherwise.
    bool requeue_stopped_job(int64_t job_id, const std::string& note);
    void attach_job_run(int64_t job_id, int64_t run_id);
    void update_job_progress(int64_t job_id, const Progress& progress);
    /// Ends a job: state succeeded, failed or cancelled (error recorded when given). Returns
    /// false (and changes nothing) if the job was already in a final state. A run of the job
    /// still 'queued' (it never started: the sample preparation failed or was cancelled) ends
    /// with it: 'cancelled' for a cancelled job, 'failed' otherwise, the reason saying why.
    bool finish_job(int64_t job_id, JobState state,
                    const std::optional<std::string>& error = std::nullopt);
    /// A queued job becomes 'cancelled' at once, and its queued run with it; a running one gets cancel_requested = 1 for
    /// its worker to see (get_job / cancel_requested) and finish as 'cancelled'; a finished
    /// one is unchanged. nullopt for an unknown id.
    std::optional<JobRecord> request_cancel(int64_t job_id);
    bool cancel_requested(int64_t job_id) const;
    std::optional<JobRecord> get_job(int64_t job_id) const;
    std::vector<JobRecord> list_jobs(Page page = {}) const;
    int64_t count_jobs() const;

    // --- ensembles (store_ensembles.cpp, store_collect.cpp) ----------------------------------
    /// A local ensemble: the ensemble, and for each member a queued job and its queued run
    /// (as enqueue_job), in one transaction. A known idempotency key returns that ensemble.
    /// With `max_queued`, members that would make more than that many jobs queued throw
    /// QueueFull and nothing is written.
    EnsembleCreated create_local_ensemble(const NewEnsemble& ensemble, std::optional<int64_t> max_queued = std::nullopt);
    /// Jobs in state 'queued'.
    int64_t count_queued_jobs() const;
    /// A Slurm ensemble: the ensemble and its members (seed, store path), no jobs or runs yet.
    int64_t create_slurm_ensemble(const NewEnsemble& ensemble);
    /// The array job id sbatch answered.
    void set_ensemble_slurm_job(int64_t ensemble_id, const std::string& slurm_job_id);
    /// What `rockdem ensemble status` saw of a member's array task.
    void record_member_slurm_state(int64_t ensemble_id, int64_t index, const std::string& state,
                                   std::optional<int64_t> restarts);
    std::optional<EnsembleRecord> get_ensemble(int64_t ensemble_id) const;
    std::vector<EnsembleRecord> list_ensembles(Page page = {}) const;
    int64_t count_ensembles() const;
    /// Copies run `source_run_id` of the store at `source` (opened read-only; never recovered
    /// or changed) into this store under a new run id: its sample (reused when this store holds
    /// the same key with the same particles and beams), the run row, every break event and curve
    /// point. One transaction; the copy is read back and must hash to the source's content hash,
    /// else nothing is kept. A run collected before is recognised (collected_runs) and only its
    /// hash re-checked. With `member` = (ensemble id, index) that member's run_id is set too.
    CollectedRun collect_run(const std::filesystem::path& source, int64_t source_run_id,
                             std::optional<std::pair<int64_t, int64_t>> member = std::nullopt);
    /// The content hash of a run of this store as collect_run computes it (events, curve,
    /// sample, the run row but its ids).
    std::string run_content_hash(int64_t run_id) const;

private:
    struct Impl;
    explicit Store(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace rockdem::store
