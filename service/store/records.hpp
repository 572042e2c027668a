#pragma once
// The rows of the store as plain values (schema/README.md documents every column).
// Nullable columns are std::optional; timestamps are ISO 8601 UTC text as SQLite's
// strftime('%Y-%m-%dT%H:%M:%fZ') writes them, so `sqlite3` users can compare them as text.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/sample.hpp"
#include "rockdem/time_scale.hpp"

namespace rockdem::store {

enum class RunKind { simulated, imported };
/// queued: a job's run, created with the job (POST /jobs), not yet started by a worker.
enum class RunStatus { queued, running, succeeded, failed, cancelled, interrupted };
enum class JobState { queued, running, succeeded, failed, cancelled };

/// The text stored in the database ("simulated", "succeeded", "queued", ...).
const char* name(RunKind kind);
const char* name(RunStatus status);
const char* name(JobState state);
/// The inverse of name(); throws std::invalid_argument naming the text and the valid set.
RunKind parse_run_kind(std::string_view text);
RunStatus parse_run_status(std::string_view text);
JobState parse_job_state(std::string_view text);

/// Who wrote a run or works a job. `token` identifies the process beyond its pid (boot id and
/// start time from /proc), so a reused pid is not mistaken for the original writer.
struct ProcessIdentity {
    int64_t pid = 0;
    std::string host;
    std::string token;
};
/// This process.
ProcessIdentity current_process();
/// Whether `who` is still running. A process on another host is treated as dead: a WAL store
/// cannot be shared between hosts, so nothing elsewhere can still be writing to it.
bool is_alive(const ProcessIdentity& who);

/// Where a run's results came from (runs.version, git_commit, host, pid, threads, build_flags).
struct Provenance {
    std::string version;            ///< rockdem::version()
    std::string git_commit;         ///< rockdem::git_commit(), "unknown" outside a checkout
    std::string host;
    int64_t pid = 0;
    int threads = 0;                ///< engine threads (0 for imported runs)
    std::string build_flags;        ///< rockdem::build_flags() of the writer; empty for older runs
};

/// What begin_run needs; the store adds the id, status 'running', timestamps and provenance.
struct NewRun {
    RunKind kind = RunKind::simulated;
    std::optional<int64_t> sample_id;   ///< required for simulated runs, absent for imported
    std::string config_json = "{}";     ///< the run configuration as given (canonical JSON)
    double tc = 0;                      ///< correlation time, in steps (imported: catalogue unit)
    bool sample_reused = false;         ///< the sample was loaded from the store, not prepared
    int threads = 0;
    std::optional<double> dt;           ///< Δt in τ0
    std::string source;                 ///< imported: the catalogue's name; else empty
    std::string time_unit = "step";     ///< unit of t, tc, durations ("step" when simulated)
};

/// What start_run needs to move a queued run to 'running': the figures known once its sample
/// is ready. The store stamps this process as the writer (pid, host, token) and provenance.
struct RunStart {
    int64_t sample_id = 0;
    bool sample_reused = false;         ///< the sample was loaded from the store, not prepared
    int threads = 0;
    std::optional<double> dt;           ///< Δt in τ0
};

/// Figures of a run known only at its end. Absent peak fields are computed by finish_run
/// from the stored curve_points; breaks is always counted from break_events.
/// A run's last recorded checkpoint: every event and curve point up to `step` is stored.
struct RunCheckpoint {
    int64_t step = 0;                   ///< loading steps done at the checkpoint
    int64_t breaks = 0;                 ///< break events up to it (the seq of its step's last one)
    std::optional<std::string> path;    ///< its file; absent once the run ended otherwise than interrupted
    int64_t bytes = 0;
    std::string at;                     ///< when it was recorded, UTC
    /// Loading time of every sitting up to it, s (null for checkpoints before migration 7).
    std::optional<double> load_seconds;
};

struct RunFinish {
    RunStatus status = RunStatus::succeeded;
    std::string reason;                 ///< why failed/cancelled; empty = none
    std::optional<int64_t> steps;       ///< loading steps done; absent = last curve step
    std::optional<double> peak_stress, peak_strain;
    std::optional<int64_t> peak_step;
    std::optional<double> final_strain;
    /// This sitting's preparation and wall time (a resumed run's add up over its sittings) and the
    /// whole run's loading time (StoreWriter::loading_seconds: it continues from the checkpoint).
    std::optional<double> prepare_seconds, load_seconds, wall_seconds;
    std::optional<uint64_t> state_hash;  ///< the engine's final state hash (succeeded runs)
    std::optional<int64_t> held_steps;   ///< steps the platen stood still (adiabatic driving)
};

struct RunRecord {
    int64_t id = 0;
    std::optional<int64_t> sample_id;
    RunKind kind = RunKind::simulated;
    std::string config_json;
    double tc = 0;
    std::string time_unit = "step";
    RunStatus status = RunStatus::running;
    std::optional<std::string> reason;
    std::string created_at;
    std::optional<std::string> finished_at;
    bool sample_reused = false;
    std::string source;
    Provenance provenance;
    ProcessIdentity writer;             ///< the process that writes (wrote) it
    std::optional<double> dt;
    std::optional<double> prepare_seconds, load_seconds, wall_seconds;
    std::optional<double> peak_stress, peak_strain;   ///< stress in E_b, strain dimensionless
    std::optional<int64_t> peak_step;
    std::optional<double> first_break_strain, final_strain;
    int64_t breaks = 0;                 ///< break events stored (kept current while running)
    int64_t steps = 0;                  ///< last step reported (kept current while running)
    /// How the run kept time (Store::record_time_scale); absent for imported runs and runs before
    /// migration 3. The store keeps mode, dt, strain_per_step, tc_steps (= tc), wave_speed,
    /// wave_speed_affine, crossing_steps, q_h and hold_steps; ramp_steps and the measurement
    /// (`wave`) are not stored and read back as 0.
    std::optional<TimeScale> time_scale;
    std::optional<RunCheckpoint> checkpoint;  ///< the last checkpoint the store vouches for (migration 4)
    int64_t resumes = 0;                      ///< times the run was resumed from a checkpoint
    std::optional<std::string> state_hash;    ///< final state hash, 16 hex digits (succeeded runs)
    std::optional<int64_t> held_steps;        ///< steps the platen stood still (migration 006; set at the end)
};

/// A sample as listed (no particles or beams; load_sample gives those).
struct SampleRecord {
    int64_t id = 0;
    std::string key;                    ///< canonical seed + sample configuration (find_sample)
    int64_t seed = 0;
    std::string config_json;
    double diameter = 0, height = 0;    ///< container D, H in R_min
    SampleFigures figures;
    std::string created_at;
};

/// One stored break event. Columns only simulated runs have are optional (imported: absent).
struct StoredBreak {
    int64_t run_id = 0;
    int64_t seq = 0;                    ///< 1, 2, 3, ... within the run, in time order
    double t = 0;                       ///< step (simulated) or catalogue time (imported)
    double x = 0, y = 0, z = 0;         ///< position in R_min (imported: catalogue unit)
    double energy = 0;                  ///< released energy U in E_b R_min³
    std::optional<int32_t> beam_id, i, j;
    std::optional<double> energy_axial, energy_bend, energy_torsion;
    std::optional<double> axial_strain, theta_i, theta_j, psi;
    std::optional<double> stretch_term, bend_term;
    std::optional<BreakMode> mode;
    std::optional<bool> clamped;
    std::optional<double> strain;       ///< the sample's strain at that moment
};

/// A run's events as columns, for projections over many events (load_event_columns): the
/// i-th entry of each vector belongs to event seq[i]. `strain` is empty for imported runs.
struct EventColumns {
    std::vector<int64_t> seq;
    std::vector<double> t, x, y, z, energy;
    std::vector<double> strain;
    std::size_t size() const { return seq.size(); }
};

/// One row of an external catalogue (import_events).
struct ImportedEvent {
    double t = 0, x = 0, y = 0, z = 0, energy = 0;
};

struct CurveRow {
    int64_t step = 0;
    double strain = 0;
    double stress = 0;                  ///< (σ_top + σ_bottom)/2, compression-positive, E_b
    double stress_top = 0, stress_bottom = 0;
    int64_t broken = 0;
    double kinetic_energy = 0, beam_energy = 0;
};

/// One burst of the projection cache (the burst fields of docs/model.md).
struct BurstRow {
    int64_t idx = 0;                    ///< 0-based, in time order
    double first_t = 0, last_t = 0;
    int64_t size = 0;
    double energy = 0;
    double duration = 0;
    std::optional<double> wait_before, wait_after;  ///< absent for the first / last burst
    double x = 0, y = 0, z = 0;
    std::optional<double> strain;       ///< absent for imported runs
    std::optional<std::string> phase;   ///< "pre" | "post"; absent for imported runs
};

struct JobProgress {
    std::string phase;                  ///< phase_name(Phase), empty before the first report
    int64_t step = 0;
    double strain = 0;
    double fraction = 0;
};

struct JobRecord {
    int64_t id = 0;
    JobState state = JobState::queued;
    std::string config_json;
    std::optional<std::string> idempotency_key;
    std::string created_at;
    std::optional<std::string> started_at, finished_at;
    JobProgress progress;
    std::optional<std::string> error;   ///< why it failed/was cancelled; on a re-queued job a note
                                        ///< saying why (show it to users only when failed)
    std::optional<int64_t> run_id;
    std::optional<ProcessIdentity> worker;  ///< while running (and after, for the record)
    int64_t attempts = 0;               ///< times claimed
    bool cancel_requested = false;
};

/// What opening a store read-write repaired (the recovery policy is in schema/README.md).
struct RecoveryReport {
    std::vector<int64_t> interrupted_runs;  ///< 'running' runs whose writer was dead
    std::vector<int64_t> requeued_jobs;     ///< 'running' jobs put back in the queue
    std::vector<int64_t> failed_jobs;       ///< 'running' jobs failed (already retried)
    std::vector<int64_t> cancelled_jobs;    ///< 'running' jobs whose cancel was requested
};

}  // namespace rockdem::store
