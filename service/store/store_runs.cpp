// Runs, their break events and their curve (schema/README.md "runs", "break_events",
// "curve_points"). Simulated runs' events arrive through StoreWriter; imported ones here.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <numeric>

#include "rockdem/enum_names.hpp"
#include "rockdem/peak.hpp"
#include "rockdem/version.hpp"
#include "store/store_impl.hpp"

namespace rockdem::store {

namespace {

constexpr const char* kRunColumns =
    "id, sample_id, kind, config, tc, time_unit, status, reason, created_at, finished_at, sample_reused, "
    "source, version, git_commit, host, pid, process_token, threads, dt, prepare_seconds, load_seconds, "
    "wall_seconds, peak_stress, peak_strain, peak_step, first_break_strain, final_strain, breaks, steps, build_flags, "
    "time_mode, strain_per_step, wave_speed, wave_speed_affine, crossing_steps, q_h, checkpoint_step, checkpoint_breaks, "
    "checkpoint_path, checkpoint_bytes, checkpoint_at, resumes, state_hash, driving, hold_steps, held_steps, checkpoint_load_seconds";

RunRecord read_run(const Stmt& s) {
    RunRecord r;
    r.id = s.int64(0);
    r.sample_id = s.opt_int64(1);
    r.kind = parse_run_kind(s.text(2));
    r.config_json = s.text(3);
    r.tc = s.real(4);
    r.time_unit = s.text(5);
    r.status = parse_run_status(s.text(6));
    r.reason = s.opt_text(7);
    r.created_at = s.text(8);
    r.finished_at = s.opt_text(9);
    r.sample_reused = s.int64(10) != 0;
    r.source = s.opt_text(11).value_or("");
    r.provenance = {s.text(12), s.text(13), s.text(14), s.int64(15), static_cast<int>(s.int64(17)),
                    s.opt_text(29).value_or("")};
    r.writer = {s.int64(15), s.text(14), s.text(16)};
    r.dt = s.opt_real(18);
    r.prepare_seconds = s.opt_real(19);
    r.load_seconds = s.opt_real(20);
    r.wall_seconds = s.opt_real(21);
    r.peak_stress = s.opt_real(22);
    r.peak_strain = s.opt_real(23);
    r.peak_step = s.opt_int64(24);
    r.first_break_strain = s.opt_real(25);
    r.final_strain = s.opt_real(26);
    r.breaks = s.int64(27);
    r.steps = s.int64(28);
    if (auto mode = s.opt_text(30)) {
        // The driving column (43) is the hold's: TimeScale::driving() (record_time_scale).
        TimeScale t;
        t.mode = enum_from_name<TimeMode>(*mode).value();  // the column's CHECK admits only the table's words
        t.dt = r.dt.value_or(0);
        t.strain_per_step = s.opt_real(31).value_or(0);
        t.tc_steps = r.tc;
        t.wave_speed = s.opt_real(32).value_or(0);
        t.wave_speed_affine = s.opt_real(33).value_or(0);
        t.crossing_steps = s.opt_real(34).value_or(0);
        t.q_h = s.opt_real(35).value_or(0);
        t.hold_steps = s.opt_int64(44).value_or(0);
        r.time_scale = t;
    }
    if (auto step = s.opt_int64(36)) {
        RunCheckpoint c;
        c.step = *step;
        c.breaks = s.opt_int64(37).value_or(0);
        c.path = s.opt_text(38);
        c.bytes = s.opt_int64(39).value_or(0);
        c.at = s.opt_text(40).value_or("");
        c.load_seconds = s.opt_real(46);
        r.checkpoint = c;
    }
    r.resumes = s.int64(41);
    r.state_hash = s.opt_text(42);
    r.held_steps = s.opt_int64(45);
    return r;
}

constexpr const char* kEventColumns =
    "run_id, seq, t, x, y, z, energy, beam_id, i, j, energy_axial, energy_bend, energy_torsion, axial_strain, "
    "theta_i, theta_j, psi, stretch_term, bend_term, mode, clamped, strain";

StoredBreak read_event(const Stmt& s) {
    StoredBreak e;
    e.run_id = s.int64(0);
    e.seq = s.int64(1);
    e.t = s.real(2);
    e.x = s.real(3);
    e.y = s.real(4);
    e.z = s.real(5);
    e.energy = s.real(6);
    auto opt_i32 = [&](int c) {
        auto v = s.opt_int64(c);
        return v ? std::optional<int32_t>(static_cast<int32_t>(*v)) : std::nullopt;
    };
    e.beam_id = opt_i32(7);
    e.i = opt_i32(8);
    e.j = opt_i32(9);
    e.energy_axial = s.opt_real(10);
    e.energy_bend = s.opt_real(11);
    e.energy_torsion = s.opt_real(12);
    e.axial_strain = s.opt_real(13);
    e.theta_i = s.opt_real(14);
    e.theta_j = s.opt_real(15);
    e.psi = s.opt_real(16);
    e.stretch_term = s.opt_real(17);
    e.bend_term = s.opt_real(18);
    if (auto m = s.opt_text(19)) e.mode = enum_from_name<BreakMode>(*m).value_or(BreakMode::stretch);
    if (auto c = s.opt_int64(20)) e.clamped = *c != 0;
    e.strain = s.opt_real(21);
    return e;
}

void check_new_run(const std::filesystem::path& path, const NewRun& run) {
    if (!(run.tc > 0) || !std::isfinite(run.tc))
        throw StoreError(path, "begin_run: tc must be a finite number > 0, got " + std::to_string(run.tc));
    if (run.kind == RunKind::simulated && !run.sample_id)
        throw StoreError(path, "begin_run: a simulated run needs a sample_id");
    if (run.kind == RunKind::imported && run.sample_id)
        throw StoreError(path, "begin_run: an imported run has no sample_id");
}

int64_t insert_run(Db& db, const NewRun& run, RunStatus status) {
    auto me = current_process();
    Stmt s(db,
           "INSERT INTO runs (sample_id, kind, config, tc, time_unit, status, sample_reused, source, version, "
           "git_commit, host, pid, process_token, threads, dt, build_flags) "
           "VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16)");
    s.bind(1, run.sample_id)
        .bind(2, name(run.kind))
        .bind(3, run.config_json)
        .bind(4, run.tc)
        .bind(5, run.time_unit)
        .bind(6, name(status))
        .bind(7, int64_t{run.sample_reused})
        .bind(8, run.source.empty() ? std::optional<std::string>() : run.source)
        .bind(9, version())
        .bind(10, git_commit())
        .bind(11, me.host)
        .bind(12, me.pid)
        .bind(13, me.token)
        .bind(14, run.threads)
        .bind(15, run.dt)
        .bind(16, std::string(build_flags()));
    s.run();
    return sqlite3_last_insert_rowid(db.handle());
}

/// Appends rows (already validated) after the run's last seq, in stable t order.
void insert_imported(Db& db, int64_t run_id, std::span<const ImportedEvent> rows) {
    std::vector<std::size_t> order(rows.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return rows[a].t < rows[b].t; });
    Stmt last(db, "SELECT coalesce(max(seq), 0) FROM break_events WHERE run_id = ?1");
    last.bind(1, run_id);
    last.step();
    int64_t seq = last.int64(0);
    Stmt ins(db, "INSERT INTO break_events (run_id, seq, t, x, y, z, energy) VALUES (?1,?2,?3,?4,?5,?6,?7)");
    for (auto k : order) {
        const auto& r = rows[k];
        ins.bind(1, run_id).bind(2, ++seq).bind(3, r.t).bind(4, r.x).bind(5, r.y).bind(6, r.z).bind(7, r.energy).run();
    }
    Stmt count(db, "UPDATE runs SET breaks = ?2 WHERE id = ?1");
    count.bind(1, run_id).bind(2, seq).run();
}

void check_imported(const std::filesystem::path& path, std::span<const ImportedEvent> rows) {
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const auto& r = rows[k];
        const double v[] = {r.t, r.x, r.y, r.z, r.energy};
        const char* names[] = {"t", "x", "y", "z", "energy"};
        for (int c = 0; c < 5; ++c)
            if (!std::isfinite(v[c]))
                throw StoreError(path, "import: row " + std::to_string(k + 1) + ": " + names[c] +
                                           " is not a finite number");
        if (r.energy < 0)
            throw StoreError(path, "import: row " + std::to_string(k + 1) + ": energy " + std::to_string(r.energy) +
                                       " is negative");
    }
}

std::string hex16(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

RunStatus status_of(Db& db, const std::filesystem::path& path, int64_t run_id, std::string& kind) {
    Stmt s(db, "SELECT status, kind FROM runs WHERE id = ?1");
    s.bind(1, run_id);
    if (!s.step()) throw StoreError(path, "no run with id " + std::to_string(run_id));
    kind = s.text(1);
    return parse_run_status(s.text(0));
}

}  // namespace

int64_t insert_queued_run(Db& db, const std::string& config_json, double tc) {
    NewRun run;
    run.kind = RunKind::simulated;
    run.config_json = config_json;
    run.tc = tc;
    if (!(tc > 0) || !std::isfinite(tc))
        throw StoreError(db.path(), "enqueue_job: tc must be a finite number > 0, got " + std::to_string(tc));
    return insert_run(db, run, RunStatus::queued);
}

int64_t Store::begin_run(const NewRun& run) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("begin_run");
    check_new_run(impl_->path, run);
    Tx tx(*impl_->db);
    auto id = insert_run(*impl_->db, run, RunStatus::running);
    tx.commit();
    return id;
}

void Store::start_run(int64_t run_id, const RunStart& start) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("start_run");
    Db& db = *impl_->db;
    Tx tx(db);
    std::string kind;
    auto status = status_of(db, impl_->path, run_id, kind);
    if (kind != name(RunKind::simulated))
        throw StoreError(impl_->path, "start_run: run " + std::to_string(run_id) + " is '" + kind +
                                          "', not 'simulated'");
    if (status != RunStatus::queued)
        throw StoreError(impl_->path, "start_run: run " + std::to_string(run_id) + " is '" + name(status) +
                                          "', not 'queued'");
    // The worker, not the process that enqueued the job, writes the run from now on: recovery
    // judges a 'running' run by this process's liveness.
    auto me = current_process();
    Stmt u(db,
           "UPDATE runs SET status = 'running', sample_id = ?2, sample_reused = ?3, threads = ?4, dt = ?5, "
           "version = ?6, git_commit = ?7, host = ?8, pid = ?9, process_token = ?10, build_flags = ?11 "
           "WHERE id = ?1 AND status = 'queued'");
    u.bind(1, run_id)
        .bind(2, start.sample_id)
        .bind(3, int64_t{start.sample_reused})
        .bind(4, start.threads)
        .bind(5, start.dt)
        .bind(6, version())
        .bind(7, git_commit())
        .bind(8, me.host)
        .bind(9, me.pid)
        .bind(10, me.token)
        .bind(11, std::string(build_flags()))
        .run();
    tx.commit();
}

void Store::record_time_scale(int64_t run_id, const TimeScale& t) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("record_time_scale");
    if (!(t.tc_steps > 0)) throw StoreError(impl_->path, "record_time_scale: tc must be > 0");
    if (t.hold_steps < 0) throw StoreError(impl_->path, "record_time_scale: hold_steps must be >= 0");
    Db& db = *impl_->db;
    Tx tx(db);
    std::string kind;
    auto status = status_of(db, impl_->path, run_id, kind);
    if (kind != name(RunKind::simulated) || status != RunStatus::running)
        throw StoreError(impl_->path, "record_time_scale: run " + std::to_string(run_id) + " is not a running simulated run");
    Stmt u(db,
           "UPDATE runs SET time_mode = ?2, dt = ?3, strain_per_step = ?4, tc = ?5, wave_speed = ?6, "
           "wave_speed_affine = ?7, crossing_steps = ?8, q_h = ?9, driving = ?10, hold_steps = ?11 WHERE id = ?1");
    u.bind(1, run_id)
        .bind(2, name_of(t.mode))
        .bind(3, t.dt)
        .bind(4, t.strain_per_step)
        .bind(5, t.tc_steps)
        .bind(6, t.wave_speed)
        .bind(7, t.wave_speed_affine)
        .bind(8, t.crossing_steps)
        .bind(9, t.q_h)
        .bind(10, name_of(t.driving()))
        .bind(11, t.hold_steps)
        .run();
    tx.commit();
}

void Store::finish_run(int64_t run_id, const RunFinish& f) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("finish_run");
    if (f.status == RunStatus::running)
        throw StoreError(impl_->path, "finish_run: the final status cannot be 'running'");
    Db& db = *impl_->db;
    Tx tx(db);
    std::string kind;
    auto status = status_of(db, impl_->path, run_id, kind);
    if (status != RunStatus::running)
        throw StoreError(impl_->path, "finish_run: run " + std::to_string(run_id) + " is '" + name(status) +
                                          "', not 'running'");
    // Explicit values (the engine's) win; otherwise the peak of the stored curve by the same
    // definition (rockdem/peak.hpp), e.g. for a run whose loading ended in an error.
    std::optional<double> peak_stress = f.peak_stress, peak_strain = f.peak_strain;
    std::optional<int64_t> peak_step = f.peak_step;
    if (!peak_stress) {
        Stmt p(db, "SELECT step, strain, stress FROM curve_points WHERE run_id = ?1 ORDER BY step");
        p.bind(1, run_id);
        PeakTracker tracker;
        while (p.step()) tracker.push(p.int64(0), p.real(1), p.real(2));
        if (const auto& found = tracker.peak()) {
            peak_stress = found->stress;
            if (!peak_strain) peak_strain = found->strain;
            if (!peak_step) peak_step = found->step;
        }
    }
    Stmt u(db,
           "UPDATE runs SET status = ?2, reason = ?3, finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
           "steps = coalesce(?4, (SELECT max(step) FROM curve_points WHERE run_id = ?1), steps), "
           "peak_stress = ?5, peak_strain = ?6, peak_step = ?7, "
           "final_strain = coalesce(?8, (SELECT strain FROM curve_points WHERE run_id = ?1 ORDER BY step DESC LIMIT 1)), "
           // A resumed run's times add up over its segments.
           "prepare_seconds = CASE WHEN resumes > 0 THEN coalesce(prepare_seconds, 0) + ?9 ELSE ?9 END, "
           // load_seconds is the whole run's already (RunFinish): the sittings up to the checkpoint
           // the last one continued from, plus the last.
           "load_seconds = ?10, "
           "wall_seconds = CASE WHEN resumes > 0 THEN coalesce(wall_seconds, 0) + ?11 ELSE ?11 END, "
           "checkpoint_path = CASE WHEN ?2 = 'interrupted' THEN checkpoint_path ELSE NULL END, state_hash = ?12, "
           "held_steps = coalesce(?13, held_steps), "
           "breaks = (SELECT count(*) FROM break_events WHERE run_id = ?1), "
           "first_break_strain = (SELECT strain FROM break_events WHERE run_id = ?1 ORDER BY seq LIMIT 1) "
           "WHERE id = ?1");
    u.bind(1, run_id)
        .bind(2, name(f.status))
        .bind(3, f.reason.empty() ? std::optional<std::string>() : f.reason)
        .bind(4, f.steps)
        .bind(5, peak_stress)
        .bind(6, peak_strain)
        .bind(7, peak_step)
        .bind(8, f.final_strain)
        .bind(9, f.prepare_seconds)
        .bind(10, f.load_seconds)
        .bind(11, f.wall_seconds)
        .bind(12, f.state_hash ? std::optional<std::string>(hex16(*f.state_hash)) : std::nullopt)
        .bind(13, f.held_steps)
        .run();
    tx.commit();
}

void Store::resume_run(int64_t run_id) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("resume_run");
    Db& db = *impl_->db;
    Tx tx(db);
    std::string kind;
    auto status = status_of(db, impl_->path, run_id, kind);
    if (kind != name(RunKind::simulated) || status != RunStatus::interrupted)
        throw StoreError(impl_->path, "resume_run: run " + std::to_string(run_id) + " is '" + name(status) +
                                          "'; only an interrupted simulated run can be resumed");
    auto me = current_process();
    Stmt u(db,
           "UPDATE runs SET status = 'running', reason = NULL, finished_at = NULL, resumes = resumes + 1, "
           "version = ?3, git_commit = ?4, host = ?5, pid = ?6, process_token = ?7, build_flags = ?8 "
           "WHERE id = ?1 AND status = 'interrupted' AND checkpoint_path IS NOT NULL");
    u.bind(1, run_id)
        .bind(3, version())
        .bind(4, git_commit())
        .bind(5, me.host)
        .bind(6, me.pid)
        .bind(7, me.token)
        .bind(8, std::string(build_flags()))
        .run();
    if (sqlite3_changes(db.handle()) != 1)
        throw StoreError(impl_->path, "resume_run: run " + std::to_string(run_id) + " has no checkpoint");
    tx.commit();
}

std::optional<RunRecord> Store::get_run(int64_t run_id) const {
    std::lock_guard lock(impl_->mutex);
    std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?1";
    Stmt s(*impl_->db, sql.c_str());
    s.bind(1, run_id);
    if (!s.step()) return std::nullopt;
    return read_run(s);
}

namespace {
/// The runs listed when unstarted cancelled ones are left out (list_runs).
constexpr const char* kStartedOrNotCancelled = " WHERE NOT (status = 'cancelled' AND sample_id IS NULL AND kind = 'simulated')";
}  // namespace

std::vector<RunRecord> Store::list_runs(Page page, bool include_unstarted) const {
    std::lock_guard lock(impl_->mutex);
    std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs" +
                      (include_unstarted ? "" : kStartedOrNotCancelled) + " ORDER BY id DESC LIMIT ?1 OFFSET ?2";
    Stmt s(*impl_->db, sql.c_str());
    s.bind(1, page.limit).bind(2, page.offset);
    std::vector<RunRecord> out;
    while (s.step()) out.push_back(read_run(s));
    return out;
}

int64_t Store::count_runs(bool include_unstarted) const {
    std::lock_guard lock(impl_->mutex);
    const std::string sql = std::string("SELECT count(*) FROM runs") + (include_unstarted ? "" : kStartedOrNotCancelled);
    return impl_->db->query_int(sql.c_str(), "counting runs");
}

std::vector<StoredBreak> Store::load_events(int64_t run_id, int64_t after_seq, int64_t limit) const {
    std::lock_guard lock(impl_->mutex);
    std::string sql = std::string("SELECT ") + kEventColumns +
                      " FROM break_events WHERE run_id = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3";
    Stmt s(*impl_->db, sql.c_str());
    s.bind(1, run_id).bind(2, after_seq).bind(3, limit);
    std::vector<StoredBreak> out;
    while (s.step()) out.push_back(read_event(s));
    return out;
}

EventColumns Store::load_event_columns(int64_t run_id) const {
    std::lock_guard lock(impl_->mutex);
    Db& db = *impl_->db;
    EventColumns c;
    auto n = static_cast<std::size_t>([&] {
        Stmt count(db, "SELECT breaks FROM runs WHERE id = ?1");
        count.bind(1, run_id);
        return count.step() ? count.int64(0) : 0;
    }());
    for (auto* v : {&c.t, &c.x, &c.y, &c.z, &c.energy, &c.strain}) v->reserve(n);
    c.seq.reserve(n);
    Stmt s(db, "SELECT seq, t, x, y, z, energy, strain FROM break_events WHERE run_id = ?1 ORDER BY seq");
    s.bind(1, run_id);
    bool has_strain = true;
    while (s.step()) {
        c.seq.push_back(s.int64(0));
        c.t.push_back(s.real(1));
        c.x.push_back(s.real(2));
        c.y.push_back(s.real(3));
        c.z.push_back(s.real(4));
        c.energy.push_back(s.real(5));
        has_strain = has_strain && !s.is_null(6);
        if (has_strain) c.strain.push_back(s.real(6));
    }
    if (!has_strain) c.strain.clear();
    return c;
}

int64_t Store::count_events(int64_t run_id) const {
    std::lock_guard lock(impl_->mutex);
    Stmt s(*impl_->db, "SELECT count(*) FROM break_events WHERE run_id = ?1");
    s.bind(1, run_id);
    s.step();
    return s.int64(0);
}

void Store::import_events(int64_t run_id, std::span<const ImportedEvent> rows) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("import_events");
    check_imported(impl_->path, rows);
    Db& db = *impl_->db;
    Tx tx(db);
    std::string kind;
    auto status = status_of(db, impl_->path, run_id, kind);
    if (kind != name(RunKind::imported))
        throw StoreError(impl_->path, "import_events: run " + std::to_string(run_id) + " is '" + kind +
                                          "', not 'imported'");
    if (status != RunStatus::running)
        throw StoreError(impl_->path, "import_events: run " + std::to_string(run_id) + " is '" + name(status) +
                                          "', not 'running'");
    insert_imported(db, run_id, rows);
    tx.commit();
}

int64_t Store::create_imported_run(const NewRun& run, std::span<const ImportedEvent> rows) {
    std::lock_guard lock(impl_->mutex);
    impl_->require_writable("create_imported_run");
    if (run.kind != RunKind::imported)
        throw StoreError(impl_->path, "create_imported_run: NewRun.kind must be 'imported'");
    check_new_run(impl_->path, run);
    check_imported(impl_->path, rows);
    Db& db = *impl_->db;
    Tx tx(db);
    auto id = insert_run(db, run, RunStatus::succeeded);
    insert_imported(db, id, rows);
    Stmt done(db, "UPDATE runs SET finished_at = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE id = ?1");
    done.bind(1, id).run();
    tx.commit();
    return id;
}

std::vector<CurveRow> Store::load_curve(int64_t run_id) const {
    std::lock_guard lock(impl_->mutex);
    Stmt s(*impl_->db,
           "SELECT step, strain, stress, stress_top, stress_bottom, broken, kinetic_energy, beam_energy "
           "FROM curve_points WHERE run_id = ?1 ORDER BY step");
    s.bind(1, run_id);
    std::vector<CurveRow> out;
    while (s.step())
        out.push_back({s.int64(0), s.real(1), s.real(2), s.real(3), s.real(4), s.int64(5), s.real(6), s.real(7)});
    return out;
}

}  // namespace rockdem::store
