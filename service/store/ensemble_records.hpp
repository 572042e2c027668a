#pragma once
// Plain values of the store's ensemble tables (schema/README.md "ensembles").
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/records.hpp"

namespace rockdem::store {

enum class Executor { local, slurm };
const char* name(Executor e);
/// Throws std::invalid_argument for a name that is not local or slurm.
Executor parse_executor(const std::string& text);

struct EnsembleMemberRecord {
    int64_t index = 0;                       ///< 0-based: the Slurm array task index
    int64_t seed = 0;
    std::optional<int64_t> job_id;           ///< local: the member's job
    std::optional<int64_t> run_id;           ///< local: the job's (current) run; slurm: the collected run
    std::optional<std::string> store_path;   ///< slurm: the member's own store file
    std::optional<std::string> slurm_state;  ///< slurm: last state seen by `rockdem ensemble status`
    std::optional<int64_t> slurm_restarts;
    std::optional<std::string> slurm_checked_at;
    std::optional<JobState> job_state;       ///< local: the job's state
    std::optional<RunStatus> run_status;     ///< the run's status, when there is a run
};

struct EnsembleRecord {
    int64_t id = 0;
    std::string config_json;                 ///< the members' configuration, without `seed`
    std::vector<int64_t> seeds;
    Executor executor = Executor::local;
    double tc = 0;
    std::optional<std::string> work_dir;     ///< slurm: manifest, script, member stores, logs
    std::optional<std::string> slurm_job_id;
    std::optional<std::string> slurm_options_json;
    std::optional<std::string> idempotency_key;
    std::string created_at;
    std::vector<EnsembleMemberRecord> members;
};

/// One member of a new ensemble: its seed and its whole configuration (seed included).
struct NewEnsembleMember {
    int64_t seed = 0;
    std::string config_json;
    std::optional<std::string> store_path;   ///< slurm only
};

struct NewEnsemble {
    std::string config_json;
    double tc = 0;
    Executor executor = Executor::local;
    std::optional<std::string> work_dir;
    std::optional<std::string> slurm_options_json;
    std::optional<std::string> idempotency_key;
    std::vector<NewEnsembleMember> members;
};

struct EnsembleCreated {
    EnsembleRecord ensemble;
    bool created = false;  ///< false: the idempotency key was known and `ensemble` is that one
};

/// What copying one run from another store did (Store::collect_run).
struct CollectedRun {
    int64_t source_run_id = 0;
    int64_t run_id = 0;            ///< the run's id in this store
    std::optional<int64_t> sample_id;
    bool sample_reused = false;    ///< the sample was already in this store (same key and content)
    bool already = false;          ///< collected before: nothing was copied this time
    int64_t events = 0;
    int64_t curve_points = 0;
    std::string content_hash;      ///< of the source's rows, equal to the copy's
};

}  // namespace rockdem::store
