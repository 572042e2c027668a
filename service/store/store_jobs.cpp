// The HTTP service's persistent job queue (schema/README.md "jobs"). State changes are single
// guarded UPDATEs (`WHERE state = ...`), so two processes can never both move one job.
#include "store/store_impl.hpp"

namespace rockdem::store {

namespace {

constexpr const char* kJobColumns =
    "id, state, config, idempotency_key, created_at, started_at, finished_at, progress_phase, progress_step, "
    "progress_strain, progress_fraction, error, run_id, worker_pid, worker_host, worker_token, attempts, "
    "cancel_requested";

JobRecord read_job(const Stmt& s) {
    JobRecord j;
    j.id = s.int64(0);
    j.state = parse_job_state(s.text(1));
    j.config_json = s.text(2);
    j.idempotency_key = s.opt_text(3);
    j.created_at = s.text(4);
    j.started_at = s.opt_text(5);
    j.finished_at = s.opt_text(6);
    j.progress = {s.opt_text(7).value_or(""), s.int64(8), s.real(9), s.real(10)};
    j.error = s.opt_text(11);
    j.run_id = s.opt_int64(12);
    if (!s.is_null(13)) j.worker = ProcessIdentity{s.int64(13), s.opt_text(14).value_or(""), s.opt_text(15).value_or("")};
    j.attempts = s.int64(16);
    j.cancel_requested = s.int64(17) != 0;
    return j;
}

std::optional<JobRecord> select_job(Db& db, int64_t id) {
    std::string sql = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?1";
    Stmt s(db, sql.c_str());
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_job(s);
}

/// Runs a guarded UPDATE and tells whether it changed a row.
bool changed(Db& db, Stmt& s) {
    s.run();
    return sqlite3_changes(db.handle()) > 0;
}

}  // namespace

void settle_queued_run(Db& db, int64_t job_id, RunStatus status, const std::string& reason) {
    Stmt s(db,
           "UPDATE runs SET status = ?2, reason = ?3, finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now') "
           "WHERE id = (SELECT run_id FROM jobs WHERE id = ?1) AND status = 'queued'");
    s.bind(1, job_id).bind(2, name(status)).bind(3, reason).run();
}

void check_queue_room(Db& db, int64_t adding, std::optional<int64_t> max_queued) {
    if (!max_queued) return;
    const int64_t queued = db.query_int("SELECT count(*) FROM jobs WHERE state = 'queued'", "counting queued jobs");
    if (queued + adding > *max_queued) throw QueueFull(queued, *max_queued);
}

Store::Enqueued Store::enqueue_job(const std::string& config_json, double tc, const std::optional<std::string>& key,
                                   std::optional<int64_t> max_queued) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("enqueue_job");
    Db& db = *impl_->db;
    Tx tx(db);
    if (key) {
        Stmt s(db, "SELECT id FROM jobs WHERE idempotency_key = ?1");
        s.bind(1, *key);
        if (s.step()) return {*select_job(db, s.int64(0)), false};
    }
    check_queue_room(db, 1, max_queued);
    // The job's run exists from now on, so the client gets its id with the 202.
    const int64_t run_id = insert_queued_run(db, config_json, tc);
    Stmt ins(db, "INSERT INTO jobs (state, config, idempotency_key, run_id) VALUES ('queued', ?1, ?2, ?3)");
    ins.bind(1, config_json).bind(2, key).bind(3, run_id).run();
    auto job = *select_job(db, sqlite3_last_insert_rowid(db.handle()));
    tx.commit();
    return {std::move(job), true};
}

std::optional<JobRecord> Store::claim_job() {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("claim_job");
    Db& db = *impl_->db;
    auto me = current_process();
    Tx tx(db);
    Stmt s(db,
           "UPDATE jobs SET state = 'running', started_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
           "worker_pid = ?1, worker_host = ?2, worker_token = ?3, attempts = attempts + 1 "
           "WHERE id = (SELECT id FROM jobs WHERE state = 'queued' ORDER BY id LIMIT 1) RETURNING id");
    s.bind(1, me.pid).bind(2, me.host).bind(3, me.token);
    if (!s.step()) return std::nullopt;
    int64_t id = s.int64(0);
    while (s.step()) {
    }
    auto job = select_job(db, id);
    tx.commit();
    return job;
}

bool Store::requeue_stopped_job(int64_t job_id, const std::string& note) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("requeue_stopped_job");
    Stmt s(*impl_->db,
           "UPDATE jobs SET state = 'queued', started_at = NULL, worker_pid = NULL, worker_host = NULL, "
           "worker_token = NULL, attempts = max(attempts - 1, 0), error = ?2 "
           "WHERE id = ?1 AND state = 'running' AND cancel_requested = 0 AND EXISTS (SELECT 1 FROM runs r "
           "WHERE r.id = jobs.run_id AND r.status = 'interrupted' AND r.checkpoint_path IS NOT NULL)");
    s.bind(1, job_id).bind(2, note);
    return changed(*impl_->db, s);
}

void Store::attach_job_run(int64_t job_id, int64_t run_id) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("attach_job_run");
    Stmt s(*impl_->db, "UPDATE jobs SET run_id = ?2 WHERE id = ?1");
    s.bind(1, job_id).bind(2, run_id);
    if (!changed(*impl_->db, s)) throw StoreError(impl_->path, "attach_job_run: no job with id " + std::to_string(job_id));
}

void Store::update_job_progress(int64_t job_id, const Progress& p) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("update_job_progress");
    Stmt s(*impl_->db,
           "UPDATE jobs SET progress_phase = ?2, progress_step = ?3, progress_strain = ?4, progress_fraction = ?5 "
           "WHERE id = ?1");
    s.bind(1, job_id).bind(2, phase_name(p.phase)).bind(3, p.step).bind(4, p.strain).bind(5, p.fraction);
    if (!changed(*impl_->db, s))
        throw StoreError(impl_->path, "update_job_progress: no job with id " + std::to_string(job_id));
}

bool Store::finish_job(int64_t job_id, JobState state, const std::optional<std::string>& error) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("finish_job");
    if (state == JobState::queued || state == JobState::running)
        throw StoreError(impl_->path, std::string("finish_job: '") + name(state) + "' is not a final state");
    Db& db = *impl_->db;
    Tx tx(db);
    if (!select_job(db, job_id)) throw StoreError(impl_->path, "finish_job: no job with id " + std::to_string(job_id));
    Stmt s(db,
           "UPDATE jobs SET state = ?2, error = ?3, finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now') "
           "WHERE id = ?1 AND state IN ('queued', 'running')");
    s.bind(1, job_id).bind(2, name(state)).bind(3, error);
    bool done = changed(db, s);
    if (done) {
        const std::string what = "job " + std::to_string(job_id) + " ended '" + name(state) + "'";
        if (state == JobState::cancelled)
            settle_queued_run(db, job_id, RunStatus::cancelled, error.value_or(what + " before its run started"));
        else if (state == JobState::failed)
            settle_queued_run(db, job_id, RunStatus::failed, error.value_or(what + " before its run started"));
        else  // succeeded without ever starting its run: nothing of it was computed
            settle_queued_run(db, job_id, RunStatus::failed, what + " without starting this run");
    }
    tx.commit();
    return done;
}

std::optional<JobRecord> Store::request_cancel(int64_t job_id) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("request_cancel");
    Db& db = *impl_->db;
    Tx tx(db);
    Stmt queued(db,
                "UPDATE jobs SET state = 'cancelled', cancel_requested = 1, "
                "finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE id = ?1 AND state = 'queued'");
    queued.bind(1, job_id).run();
    if (sqlite3_changes(db.handle()) > 0)
        settle_queued_run(db, job_id, RunStatus::cancelled, "the job was cancelled while queued");
    Stmt running(db, "UPDATE jobs SET cancel_requested = 1 WHERE id = ?1 AND state = 'running'");
    running.bind(1, job_id).run();
    auto job = select_job(db, job_id);
    tx.commit();
    return job;
}

bool Store::cancel_requested(int64_t job_id) const {
    std::lock_guard lock(impl_->mutex);
    Stmt s(*impl_->db, "SELECT cancel_requested FROM jobs WHERE id = ?1");
    s.bind(1, job_id);
    if (!s.step()) throw StoreError(impl_->path, "cancel_requested: no job with id " + std::to_string(job_id));
    return s.int64(0) != 0;
}

std::optional<JobRecord> Store::get_job(int64_t job_id) const {
    std::lock_guard lock(impl_->mutex);
    return select_job(*impl_->db, job_id);
}

std::vector<JobRecord> Store::list_jobs(Page page) const {
    std::lock_guard lock(impl_->mutex);
    std::string sql = std::string("SELECT ") + kJobColumns + " FROM jobs ORDER BY id DESC LIMIT ?1 OFFSET ?2";
    Stmt s(*impl_->db, sql.c_str());
    s.bind(1, page.limit).bind(2, page.offset);
    std::vector<JobRecord> out;
    while (s.step()) out.push_back(read_job(s));
    return out;
}

int64_t Store::count_queued_jobs() const {
    std::lock_guard lock(impl_->mutex);
    return impl_->db->query_int("SELECT count(*) FROM jobs WHERE state = 'queued'", "counting queued jobs");
}

int64_t Store::count_jobs() const {
    std::lock_guard lock(impl_->mutex);
    return impl_->db->query_int("SELECT count(*) FROM jobs", "counting jobs");
}

}  // namespace rockdem::store
