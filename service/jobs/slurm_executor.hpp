#pragma once
// The Slurm executor of ensembles: one `sbatch --array` job, one array task per member. Each
// task runs `rockdem ensemble task` (which runs `rockdem run`, or `rockdem run --resume` after
// a requeue) into the member's own SQLite file in the ensemble's work directory on shared
// storage, so no SQLite file ever has writers on two nodes. SIGTERM (preemption, the time
// limit's --signal, scancel --signal=TERM) makes the run checkpoint and exit; the task then
// asks Slurm to requeue it (--requeue), and the next start resumes from the checkpoint. A stop
// before the first checkpoint (during the sample preparation) leaves nothing to resume: the run
// (started as `rockdem run --stop-exit 75`) exits 75, the check passes that on as a requeue, and
// the next start runs the member again.
// `status` reads the tasks' states from Slurm (squeue, then sacct, then scontrol) and the
// member stores; `collect` copies finished members into the main store (Store::collect_run).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/ensemble.hpp"
#include "store/store.hpp"

namespace rockdem::jobs {

/// A Slurm command failed or answered what we cannot read (exit 1 in the CLI).
struct SlurmError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Exit code of `rockdem ensemble task --check` when the member was interrupted with a
/// checkpoint and should be requeued (EX_TEMPFAIL).
inline constexpr int kRequeueExitCode = 75;

/// Writes the work directory (member configurations, manifest, batch script, logs/), submits
/// the array with sbatch and records the ensemble with its array job id. The work directory
/// must not hold an ensemble already. Returns the ensemble id.
int64_t submit_slurm_ensemble(store::Store& store, const EnsemblePlan& plan, const std::filesystem::path& work_dir,
                              const std::filesystem::path& rockdem_binary);

/// The batch script for `n` members (exposed for tests and for `--dry-run`).
std::string batch_script(const SlurmOptions& options, const std::filesystem::path& work_dir,
                         const std::filesystem::path& rockdem_binary, std::size_t members);
/// The sbatch arguments (options before the script).
std::vector<std::string> sbatch_arguments(const SlurmOptions& options, const std::filesystem::path& script);

struct TaskState {
    int64_t index = 0;
    std::string state;                ///< Slurm's (PENDING, RUNNING, REQUEUED, COMPLETED, ...) or "" when unknown
    std::string source;               ///< squeue, sacct, scontrol or ""
    std::optional<int64_t> restarts;  ///< from scontrol
    std::string reason;
};

/// The states of the array's tasks as Slurm reports them now.
std::vector<TaskState> query_tasks(const std::string& array_job_id, std::size_t members);

/// What a member's own store holds: its last run's status, steps, breaks (null when the store
/// does not exist yet).
nlohmann::json member_store_summary(const std::filesystem::path& path);

/// `rockdem ensemble status`: Slurm's view and the member stores', recorded into the store.
nlohmann::json slurm_status(store::Store& store, const store::EnsembleRecord& e);

/// `rockdem ensemble collect`: every member whose store holds a succeeded run is copied (or
/// recognised as copied before); the others are listed with their state.
nlohmann::json collect_members(store::Store& store, const store::EnsembleRecord& e);

/// The member a task runs: its entry of the manifest in the work directory.
struct TaskMember {
    int64_t index = 0;
    int64_t seed = 0;
    std::filesystem::path config, store;
};
TaskMember read_task_member(const std::filesystem::path& manifest, int64_t index);

/// The last run in a member store and its status, if any (the store is opened read-only).
std::optional<store::RunRecord> last_member_run(const std::filesystem::path& store_path);

}  // namespace rockdem::jobs
