#pragma once
// One run configuration executed end to end against a store: the sample is reused when the
// store holds one with the same key (seed + sample configuration) and prepared (or loaded from
// files) otherwise; the run is begun (or, for a job, its queued run started), its events stream through a StoreWriter, and the run is
// finished with its status and summary. `rockdem run` and the job workers both call this.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/simulation.hpp"
#include "store/records.hpp"

namespace rockdem::jobs {

struct RunHooks {
    std::function<void(const Progress&)> on_progress;  ///< called from the stepping thread
    const CancelFlag* cancel = nullptr;
    /// Set (before `cancel`) when the service is stopping rather than the user cancelling: the
    /// run is then recorded 'interrupted' (a consistent prefix), not 'cancelled'.
    const std::atomic<bool>* stopping = nullptr;
    std::optional<int64_t> job_id;  ///< mirror progress into this job's row; attach the run to it
    /// An existing 'queued' run (the job's, made at enqueue) to start instead of beginning a
    /// new one (Store::start_run). Absent for `rockdem run`.
    std::optional<int64_t> run_id;
    /// With run_id: the run is 'interrupted' with a checkpoint; continue it (resume_run)
    /// instead of starting it. execute_run then ignores its configuration arguments.
    bool resume = false;
};

/// A checkpoint that cannot be resumed (none recorded, file missing, corrupted, truncated, or
/// of another sample, configuration or binary): nothing was changed in the store.
struct ResumeRefused : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RunOutcome {
    /// hooks.run_id when given; else 0 when the run never began (cancelled while preparing).
    int64_t run_id = 0;
    int64_t sample_id = 0;
    bool sample_reused = false;
    store::RunStatus status = store::RunStatus::succeeded;
    std::string reason;
    LoadingResult loading;
};

/// Executes `config` (whose canonical JSON is `config_json`) against the store at `db_path`.
/// Cancellation (hooks.cancel) ends with status cancelled and does not throw. An engine or
/// store failure finishes the run as failed with the reason, then rethrows.
RunOutcome execute_run(const std::filesystem::path& db_path, const RunConfig& config,
                       const std::string& config_json, const RunHooks& hooks = {});

/// Continues the interrupted run `run_id` from its last checkpoint (docs/model.md §6.6) and
/// finishes it like execute_run. The checkpoint is read and verified against the run's sample,
/// configuration and this binary before the store is touched: ResumeRefused otherwise.
RunOutcome resume_run(const std::filesystem::path& db_path, int64_t run_id, const RunHooks& hooks = {});

/// Where the checkpoints of the store at `db_path` live: `<db_path>.checkpoints/`.
std::filesystem::path checkpoint_directory(const std::filesystem::path& db_path);

/// The hash a checkpoint's configuration is checked against: the canonical configuration with
/// `threads` set to the run's lanes and without the `checkpoint` section (when checkpoints
/// are written does not change the trajectory).
uint64_t configuration_hash(const RunConfig& effective);

/// The key under which a configuration's sample is stored: config::sample_key, plus a hash of
/// the files' contents for samples loaded from files (so an edited file is not mistaken for
/// the stored one).
std::string stored_sample_key(const RunConfig& config);

}  // namespace rockdem::jobs
