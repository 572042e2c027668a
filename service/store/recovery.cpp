// Start-up recovery (schema/README.md "Recovery"): work left 'running' by a process that is
// gone. A run becomes 'interrupted' (its events are a complete prefix). A job goes back to
// the queue if it was on its first attempt, and fails after its second; a job whose cancel
// was requested becomes 'cancelled'. A job's run that never started ('queued': the worker died
// preparing the sample) goes back to the queue with its job, or ends with it; a re-queued job
// whose run had started keeps that run when it has a checkpoint (the next attempt resumes it)
// and gets a new queued run otherwise (the interrupted one keeps its events).
#include <string>
#include <vector>

#include "store/store_impl.hpp"

namespace rockdem::store {

namespace {

constexpr int64_t kMaxJobAttempts = 2;

struct Orphan {
    int64_t id = 0;
    ProcessIdentity who;
    int64_t attempts = 0;
    bool cancel_requested = false;
};

std::string describe(const ProcessIdentity& who) {
    return "process " + std::to_string(who.pid) + " on host " + who.host;
}

/// The run a re-queued job's next attempt will write: its current one while that is still
/// queued, else a new queued run with the same configuration and tc. nullopt without a run.
std::optional<int64_t> run_for_next_attempt(Db& db, int64_t job_id) {
    Stmt s(db,
           "SELECT r.id, r.status, r.config, r.tc, r.checkpoint_path IS NOT NULL FROM jobs j JOIN runs r ON r.id = j.run_id "
           "WHERE j.id = ?1");
    s.bind(1, job_id);
    if (!s.step()) return std::nullopt;
    if (s.text(1) == name(RunStatus::queued)) return s.int64(0);
    // A run with a checkpoint is resumed by the next attempt rather than started over.
    if (s.text(1) == name(RunStatus::interrupted) && s.int64(4) != 0) return s.int64(0);
    const std::string config = s.text(2);
    const double tc = s.real(3);
    return insert_queued_run(db, config, tc);
}

std::vector<Orphan> dead_running_runs(Db& db) {
    Stmt s(db, "SELECT id, pid, host, process_token FROM runs WHERE status = 'running'");
    std::vector<Orphan> out;
    while (s.step()) {
        Orphan o{s.int64(0), {s.int64(1), s.text(2), s.text(3)}};
        if (!is_alive(o.who)) out.push_back(o);
    }
    return out;
}

std::vector<Orphan> dead_running_jobs(Db& db) {
    Stmt s(db,
           "SELECT id, worker_pid, worker_host, worker_token, attempts, cancel_requested FROM jobs "
           "WHERE state = 'running'");
    std::vector<Orphan> out;
    while (s.step()) {
        Orphan o{s.int64(0), {s.opt_int64(1).value_or(0), s.opt_text(2).value_or(""), s.opt_text(3).value_or("")},
                 s.int64(4), s.int64(5) != 0};
        if (!is_alive(o.who)) out.push_back(o);
    }
    return out;
}

}  // namespace

RecoveryReport recover_dead_writers(Db& db) {
    RecoveryReport report;
    Tx tx(db);
    {
        Stmt mark(db,
                  "UPDATE runs SET status = 'interrupted', reason = ?2, "
                  "finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
                  "breaks = (SELECT count(*) FROM break_events WHERE run_id = ?1), "
                  "steps = max(steps, coalesce((SELECT max(step) FROM curve_points WHERE run_id = ?1), 0)) "
                  "WHERE id = ?1 AND status = 'running'");
        for (const auto& o : dead_running_runs(db)) {
            mark.bind(1, o.id)
                .bind(2, "the writing " + describe(o.who) +
                             " ended without finishing the run (killed or crashed); the stored break events "
                             "are a complete prefix of the run")
                .run();
            report.interrupted_runs.push_back(o.id);
        }
    }
    {
        Stmt cancel(db,
                    "UPDATE jobs SET state = 'cancelled', finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
                    "error = ?2 WHERE id = ?1 AND state = 'running'");
        Stmt requeue(db,
                     "UPDATE jobs SET state = 'queued', started_at = NULL, run_id = ?3, worker_pid = NULL, "
                     "worker_host = NULL, worker_token = NULL, progress_phase = NULL, progress_step = 0, "
                     "progress_strain = 0, progress_fraction = 0, error = ?2 WHERE id = ?1 AND state = 'running'");
        Stmt fail(db,
                  "UPDATE jobs SET state = 'failed', finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
                  "error = ?2 WHERE id = ?1 AND state = 'running'");
        for (const auto& o : dead_running_jobs(db)) {
            std::string what = "worker " + describe(o.who) + " died during attempt " + std::to_string(o.attempts);
            if (o.cancel_requested) {
                const std::string error = what + " after a cancel was requested";
                cancel.bind(1, o.id).bind(2, error).run();
                settle_queued_run(db, o.id, RunStatus::cancelled, error + "; the run never started");
                report.cancelled_jobs.push_back(o.id);
            } else if (o.attempts < kMaxJobAttempts) {
                requeue.bind(1, o.id).bind(2, what + "; re-queued").bind(3, run_for_next_attempt(db, o.id)).run();
                report.requeued_jobs.push_back(o.id);
            } else {
                const std::string error = what + " of " + std::to_string(kMaxJobAttempts) + "; not retried again";
                fail.bind(1, o.id).bind(2, error).run();
                settle_queued_run(db, o.id, RunStatus::failed, error + "; the run never started");
                report.failed_jobs.push_back(o.id);
            }
        }
    }
    tx.commit();
    return report;
}

}  // namespace rockdem::store
