// The ensemble tables (schema/README.md "ensembles"): an ensemble and its members; local
// members are jobs of the queue, Slurm members have their own store files until collected.
#include <nlohmann/json.hpp>

#include "rockdem/enum_names.hpp"
#include "store/store_impl.hpp"

namespace rockdem {
template <>
struct EnumNames<store::Executor> {  // the ensembles.executor column's words
    static constexpr std::array<std::string_view, 2> names{"local", "slurm"};
};
}  // namespace rockdem

namespace rockdem::store {

const char* name(Executor e) { return c_name_of(e); }

Executor parse_executor(const std::string& text) {
    if (auto e = enum_from_name<Executor>(text)) return *e;
    throw std::invalid_argument("executor '" + text + "' is not local or slurm");
}

namespace {

void check_new_ensemble(const std::filesystem::path& path, const NewEnsemble& e) {
    if (e.members.empty()) throw StoreError(path, "create ensemble: no members");
    if (!(e.tc > 0) || !std::isfinite(e.tc))
        throw StoreError(path, "create ensemble: tc must be a finite number > 0");
}

int64_t insert_ensemble(Db& db, const NewEnsemble& e) {
    nlohmann::json seeds = nlohmann::json::array();
    for (const auto& m : e.members) seeds.push_back(m.seed);
    Stmt s(db,
           "INSERT INTO ensembles (config, seeds, executor, tc, work_dir, slurm_options, idempotency_key) "
           "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    s.bind(1, e.config_json).bind(2, seeds.dump()).bind(3, name(e.executor)).bind(4, e.tc).bind(5, e.work_dir)
        .bind(6, e.slurm_options_json).bind(7, e.idempotency_key).run();
    return sqlite3_last_insert_rowid(db.handle());
}

void insert_member(Db& db, int64_t ensemble_id, int64_t index, const NewEnsembleMember& m,
                   std::optional<int64_t> job_id) {
    Stmt s(db, "INSERT INTO ensemble_members (ensemble_id, idx, seed, job_id, store_path) VALUES (?1, ?2, ?3, ?4, ?5)");
    s.bind(1, ensemble_id).bind(2, index).bind(3, m.seed).bind(4, job_id).bind(5, m.store_path).run();
}

std::vector<EnsembleMemberRecord> select_members(Db& db, int64_t ensemble_id) {
    // A local member's run is its job's current run (recovery may give a re-queued job a new one).
    Stmt s(db,
           "SELECT m.idx, m.seed, m.job_id, COALESCE(j.run_id, m.run_id), m.store_path, m.slurm_state, "
           "m.slurm_restarts, m.slurm_checked_at, j.state, r.status "
           "FROM ensemble_members m LEFT JOIN jobs j ON j.id = m.job_id "
           "LEFT JOIN runs r ON r.id = COALESCE(j.run_id, m.run_id) "
           "WHERE m.ensemble_id = ?1 ORDER BY m.idx");
    s.bind(1, ensemble_id);
    std::vector<EnsembleMemberRecord> out;
    while (s.step()) {
        EnsembleMemberRecord m;
        m.index = s.int64(0);
        m.seed = s.int64(1);
        m.job_id = s.opt_int64(2);
        m.run_id = s.opt_int64(3);
        m.store_path = s.opt_text(4);
        m.slurm_state = s.opt_text(5);
        m.slurm_restarts = s.opt_int64(6);
        m.slurm_checked_at = s.opt_text(7);
        if (auto t = s.opt_text(8)) m.job_state = parse_job_state(*t);
        if (auto t = s.opt_text(9)) m.run_status = parse_run_status(*t);
        out.push_back(std::move(m));
    }
    return out;
}

constexpr const char* kEnsembleColumns =
    "id, config, seeds, executor, tc, work_dir, slurm_job_id, slurm_options, idempotency_key, created_at";

EnsembleRecord read_ensemble(Db& db, const Stmt& s) {
    EnsembleRecord e;
    e.id = s.int64(0);
    e.config_json = s.text(1);
    for (const auto& v : nlohmann::json::parse(s.text(2))) e.seeds.push_back(v.get<int64_t>());
    e.executor = parse_executor(s.text(3));
    e.tc = s.real(4);
    e.work_dir = s.opt_text(5);
    e.slurm_job_id = s.opt_text(6);
    e.slurm_options_json = s.opt_text(7);
    e.idempotency_key = s.opt_text(8);
    e.created_at = s.text(9);
    e.members = select_members(db, e.id);
    return e;
}

std::optional<EnsembleRecord> select_ensemble(Db& db, int64_t id) {
    std::string sql = std::string("SELECT ") + kEnsembleColumns + " FROM ensembles WHERE id = ?1";
    Stmt s(db, sql.c_str());
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_ensemble(db, s);
}

}  // namespace

EnsembleCreated Store::create_local_ensemble(const NewEnsemble& e, std::optional<int64_t> max_queued) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("create_local_ensemble");
    check_new_ensemble(impl_->path, e);
    Db& db = *impl_->db;
    Tx tx(db);
    if (e.idempotency_key) {
        Stmt s(db, "SELECT id FROM ensembles WHERE idempotency_key = ?1");
        s.bind(1, *e.idempotency_key);
        if (s.step()) return {*select_ensemble(db, s.int64(0)), false};
    }
    check_queue_room(db, static_cast<int64_t>(e.members.size()), max_queued);
    const int64_t id = insert_ensemble(db, e);
    int64_t index = 0;
    for (const auto& m : e.members) {
        // The same rows as enqueue_job: a queued run, then its job.
        const int64_t run_id = insert_queued_run(db, m.config_json, e.tc);
        Stmt ins(db, "INSERT INTO jobs (state, config, run_id) VALUES ('queued', ?1, ?2)");
        ins.bind(1, m.config_json).bind(2, run_id).run();
        insert_member(db, id, index++, m, sqlite3_last_insert_rowid(db.handle()));
    }
    auto record = *select_ensemble(db, id);
    tx.commit();
    return {std::move(record), true};
}

int64_t Store::create_slurm_ensemble(const NewEnsemble& e) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("create_slurm_ensemble");
    check_new_ensemble(impl_->path, e);
    if (!e.work_dir) throw StoreError(impl_->path, "create ensemble: a Slurm ensemble needs its work directory");
    Db& db = *impl_->db;
    Tx tx(db);
    const int64_t id = insert_ensemble(db, e);
    int64_t index = 0;
    for (const auto& m : e.members) insert_member(db, id, index++, m, std::nullopt);
    tx.commit();
    return id;
}

void Store::set_ensemble_slurm_job(int64_t ensemble_id, const std::string& slurm_job_id) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("set_ensemble_slurm_job");
    Stmt s(*impl_->db, "UPDATE ensembles SET slurm_job_id = ?2 WHERE id = ?1");
    s.bind(1, ensemble_id).bind(2, slurm_job_id).run();
    if (sqlite3_changes(impl_->db->handle()) == 0)
        throw StoreError(impl_->path, "no ensemble with id " + std::to_string(ensemble_id));
}

void Store::record_member_slurm_state(int64_t ensemble_id, int64_t index, const std::string& state,
                                      std::optional<int64_t> restarts) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("record_member_slurm_state");
    Stmt s(*impl_->db,
           "UPDATE ensemble_members SET slurm_state = ?3, slurm_restarts = COALESCE(?4, slurm_restarts), "
           "slurm_checked_at = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE ensemble_id = ?1 AND idx = ?2");
    s.bind(1, ensemble_id).bind(2, index).bind(3, state).bind(4, restarts).run();
}

std::optional<EnsembleRecord> Store::get_ensemble(int64_t ensemble_id) const {
    std::lock_guard lock(impl_->mutex);
    return select_ensemble(*impl_->db, ensemble_id);
}

std::vector<EnsembleRecord> Store::list_ensembles(Page page) const {
    std::lock_guard lock(impl_->mutex);
    Db& db = *impl_->db;
    std::string sql = std::string("SELECT ") + kEnsembleColumns + " FROM ensembles ORDER BY id DESC LIMIT ?1 OFFSET ?2";
    Stmt s(db, sql.c_str());
    s.bind(1, page.limit).bind(2, page.offset);
    std::vector<EnsembleRecord> out;
    while (s.step()) out.push_back(read_ensemble(db, s));
    return out;
}

int64_t Store::count_ensembles() const {
    std::lock_guard lock(impl_->mutex);
    return impl_->db->query_int("SELECT COUNT(*) FROM ensembles", "counting ensembles");
}

}  // namespace rockdem::store
