#pragma once
// Ensembles: one run configuration run once per seed (docs/model.md §14, §15). This file
// turns a request into members (seeds, their configurations, the executor's options) and
// answers what the CLI and the HTTP API say about an ensemble: its members with their states,
// and its statistics — pooled over the members by the same code as `rockdem stats --run a,b,c`,
// beside the spread of the members' own exponents.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/stats.hpp"
#include "config/run_config.hpp"
#include "store/store.hpp"

namespace rockdem::jobs {

/// Most members one ensemble may have.
inline constexpr std::size_t kMaxEnsembleMembers = 1000;

/// "1-10", "1,3,5", "1-3,7" or a JSON array's values: distinct seeds ≥ 0 in the order given.
/// Throws std::invalid_argument with a message saying what is wrong.
std::vector<int64_t> parse_seeds(const std::string& text);
std::vector<int64_t> parse_seeds(const nlohmann::json& value);

/// What a cluster needs for the array job (configuration section `slurm`, or the command line).
struct SlurmOptions {
    std::optional<std::string> partition, account, time_limit, qos;
    std::optional<int64_t> cpus_per_task;
    std::optional<std::string> memory;              ///< --mem, e.g. "4G"
    std::vector<std::string> extra_args;            ///< further sbatch flags, verbatim
    std::optional<std::string> work_dir;            ///< shared directory for member stores and logs
    std::optional<std::string> rockdem;             ///< the rockdem binary the tasks run
    int64_t signal_seconds = 120;                   ///< SIGTERM this long before the time limit
};

/// Reads a `slurm` object; unknown fields and wrong types are FieldErrors named `slurm.X`.
SlurmOptions parse_slurm_options(const nlohmann::json& value, std::vector<config::FieldError>& errors);
nlohmann::json to_json(const SlurmOptions& o);

/// An ensemble request checked: the configuration without `seed` and without `slurm`, each
/// member's configuration (validated like POST /jobs), the tc of the members.
struct EnsemblePlan {
    nlohmann::json base_config;
    std::vector<int64_t> seeds;
    std::vector<std::string> member_configs;  ///< canonical JSON text, seed included
    double tc = 0;
    SlurmOptions slurm;
};

/// Validates `config` (a run configuration, optionally with a `slurm` object) for every seed.
/// Throws config::ValidationError naming fields (a seed's own errors as `seeds[k]`).
EnsemblePlan plan_ensemble(nlohmann::json config, const std::vector<int64_t>& seeds, const config::Limits& limits);

/// One word for a member: local members the job's state; Slurm members `collected` once their
/// run is in this store, else the last Slurm state seen (lower case) or `submitted`.
std::string member_state(const store::EnsembleRecord& e, const store::EnsembleMemberRecord& m);

/// The ensemble as the API and the CLI show it.
nlohmann::json ensemble_json(const store::EnsembleRecord& e);

/// {"ensemble", "tc", "members": [{index, seed, run, state, exponents}], "pooled": the stats
/// answer of `rockdem stats --run <the members' runs>`, "spread": per phase and quantity the
/// mean and standard deviation of the members' exponents beside the pooled fit}. Only members
/// whose run succeeded count. Throws std::invalid_argument when none has.
nlohmann::json ensemble_stats(store::Store& store, const store::EnsembleRecord& e, std::optional<double> tc,
                              const analysis::StatsOptions& options);

/// The members' runs that ensemble_stats uses, in member order.
std::vector<int64_t> finished_member_runs(const store::EnsembleRecord& e);

}  // namespace rockdem::jobs
