// StoreWriter: bounded hand-off from the stepping thread to one writer thread that owns a
// connection and commits batches. See store_writer.hpp for what it guarantees.
#include "store/store_writer.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <ctime>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "rockdem/enum_names.hpp"
#include "store/connection.hpp"
#include "store/db.hpp"

namespace rockdem::store {

namespace {

/// What the writer takes out of the queue in one go and commits in one transaction.
struct Batch {
    std::vector<BreakEvent> events;
    std::vector<CurvePoint> curve;
    std::optional<Progress> progress;
    std::optional<CheckpointInfo> checkpoint;  ///< the latest one handed over, after the rows above
    double checkpoint_load_seconds = 0;         ///< the run's loading time when it was handed over
    std::vector<std::string> overtaken;         ///< files of checkpoints a later one replaced in this batch
    bool empty() const { return events.empty() && curve.empty() && !progress && !checkpoint; }
    void clear() {
        events.clear();
        curve.clear();
        progress.reset();
        checkpoint.reset();
        overtaken.clear();
    }
};

/// The writer thread's prepared statements, bound without per-call checks: a failed bind can
/// only be SQLITE_RANGE (a programming error caught by the tests); sqlite3_step reports any
/// real failure (constraint, I/O, full disk) and is checked.
class BatchCommitter {
public:
    BatchCommitter(Db& db, int64_t run_id, std::optional<int64_t> job_id,
                   std::optional<WriterOptions::Resume> resume)
        : db_(db),
          run_id_(run_id),
          job_id_(job_id),
          event_(db,
                 "INSERT INTO break_events (run_id, seq, t, beam_id, i, j, x, y, z, energy, energy_axial, "
                 "energy_bend, energy_torsion, axial_strain, theta_i, theta_j, psi, stretch_term, bend_term, mode, "
                 "clamped, strain) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,"
                 "?21,?22)"),
          curve_(db,
                 "INSERT INTO curve_points (run_id, step, strain, stress, stress_top, stress_bottom, broken, "
                 "kinetic_energy, beam_energy) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)"),
          run_(db, "UPDATE runs SET breaks = max(breaks, ?2), steps = max(steps, ?3) WHERE id = ?1 AND status = 'running'"),
          job_(db,
               "UPDATE jobs SET progress_phase = ?2, progress_step = ?3, progress_strain = ?4, "
               "progress_fraction = ?5 WHERE id = ?1"),
          checkpoint_(db,
                      "UPDATE runs SET checkpoint_step = ?2, checkpoint_breaks = ?3, checkpoint_path = ?4, "
                      "checkpoint_bytes = ?5, checkpoint_at = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
                      "checkpoint_load_seconds = ?6 "
                      "WHERE id = ?1 AND status = 'running'"),
          stored_event_(db, "SELECT t, beam_id, strain FROM break_events WHERE run_id = ?1 AND seq = ?2"),
          stored_curve_(db, "SELECT stress FROM curve_points WHERE run_id = ?1 AND step = ?2") {
        Stmt check(db, "SELECT status, (SELECT coalesce(max(seq), 0) FROM break_events WHERE run_id = ?1), steps "
                       "FROM runs WHERE id = ?1");
        check.bind(1, run_id);
        if (!check.step()) throw StoreError(db.path(), "StoreWriter: no run with id " + std::to_string(run_id));
        if (check.text(0) != name(RunStatus::running))
            throw StoreError(db.path(), "StoreWriter: run " + std::to_string(run_id) + " is '" + check.text(0) +
                                            "', not 'running'");
        last_seq_ = check.int64(1);
        last_step_ = check.int64(2);
        Stmt path(db, "SELECT checkpoint_path FROM runs WHERE id = ?1");
        path.bind(1, run_id);
        if (path.step()) previous_checkpoint_ = path.opt_text(0).value_or("");
        if (resume) {
            Stmt curve(db, "SELECT coalesce(max(step), 0) FROM curve_points WHERE run_id = ?1");
            curve.bind(1, run_id);
            curve.step();
            resuming_ = true;
            stored_seq_ = last_seq_;
            stored_curve_step_ = curve.int64(0);
            if (resume->breaks > stored_seq_)
                throw StoreError(db.path(), "StoreWriter: run " + std::to_string(run_id) + " resumes after " +
                                                std::to_string(resume->breaks) + " break events but the store holds " +
                                                std::to_string(stored_seq_));
            last_seq_ = resume->breaks;
        }
    }

    /// The checkpoint file the store stopped vouching for with the last commit (to remove), if any.
    std::string take_superseded_checkpoint() { return std::exchange(superseded_checkpoint_, {}); }

    /// Commits `b` in transactions of at most `chunk` events each (a transaction that outgrows
    /// the page cache spills into the WAL before it commits, which is slower).
    void commit(const Batch& b, std::size_t chunk) {
        std::span<const BreakEvent> events(b.events);
        const std::optional<Progress> none;
        do {
            auto n = std::min(chunk, events.size());
            bool last = n == events.size();
            commit_one(events.first(n), last ? std::span<const CurvePoint>(b.curve) : std::span<const CurvePoint>(),
                       last ? b.progress : none, last ? b.checkpoint : std::nullopt, b.checkpoint_load_seconds);
            events = events.subspan(n);
            ++transactions_;
        } while (!events.empty());
    }

    int64_t transactions() const { return transactions_; }

    int64_t last_seq() const { return last_seq_; }

private:
    /// One transaction; on failure it rolls back and the store keeps the previous prefix.
    void commit_one(std::span<const BreakEvent> events, std::span<const CurvePoint> curve,
                    const std::optional<Progress>& progress, const std::optional<CheckpointInfo>& checkpoint,
                    double checkpoint_load_seconds) {
        Tx tx(db_);
        int64_t seq = last_seq_, step = last_step_;
        for (const auto& e : events) {
            if (++seq <= stored_seq_ && resuming_)
                confirm_event(e, seq);
            else
                insert_event(e, seq);
            step = std::max(step, e.step);
        }
        for (const auto& c : curve) {
            if (resuming_ && c.step <= stored_curve_step_)
                confirm_curve(c);
            else
                insert_curve(c);
            step = std::max(step, c.step);
        }
        if (progress) step = std::max(step, progress->step);
        run_.bind(1, run_id_).bind(2, seq).bind(3, step).run();
        // Events belong to a running run only: if it was finished (or marked interrupted)
        // meanwhile, this batch is rolled back and the writer stops with this error.
        if (sqlite3_changes(db_.handle()) != 1)
            throw StoreError(db_.path(), "run " + std::to_string(run_id_) +
                                             " is no longer 'running' (finished or recovered by another process); "
                                             "its events are not appended");
        if (progress && job_id_)
            job_.bind(1, *job_id_)
                .bind(2, phase_name(progress->phase))
                .bind(3, progress->step)
                .bind(4, progress->strain)
                .bind(5, progress->fraction)
                .run();
        if (checkpoint) {
            checkpoint_.bind(1, run_id_)
                .bind(2, checkpoint->step)
                .bind(3, checkpoint->breaks)
                .bind(4, checkpoint->path)
                .bind(5, static_cast<int64_t>(checkpoint->bytes))
                .bind(6, checkpoint_load_seconds)
                .run();
        }
        tx.commit();
        last_seq_ = seq;
        last_step_ = step;
        if (checkpoint) {
            if (!previous_checkpoint_.empty() && previous_checkpoint_ != checkpoint->path)
                superseded_checkpoint_ = previous_checkpoint_;
            previous_checkpoint_ = checkpoint->path;
        }
    }

    [[noreturn]] void diverged(const std::string& what) const {
        throw StoreError(db_.path(), "run " + std::to_string(run_id_) + " resumed from its checkpoint does not " +
                                         "reproduce the stored " + what +
                                         "; nothing was written (the run is not deterministic here: another "
                                         "machine, library or thread layout?)");
    }

    void confirm_event(const BreakEvent& e, int64_t seq) {
        stored_event_.bind(1, run_id_).bind(2, seq);
        const bool found = stored_event_.step();
        const bool same = found && stored_event_.real(0) == static_cast<double>(e.step) &&
                          stored_event_.int64(1) == e.beam_id && stored_event_.opt_real(2) == e.strain;
        stored_event_.reset();
        if (!same)
            diverged("break event seq " + std::to_string(seq) + " (recomputed: step " + std::to_string(e.step) +
                     ", beam " + std::to_string(e.beam_id) + ")");
    }

    void confirm_curve(const CurvePoint& c) {
        stored_curve_.bind(1, run_id_).bind(2, c.step);
        const bool found = stored_curve_.step();
        const bool same = found && stored_curve_.real(0) == c.stress;
        stored_curve_.reset();
        if (!same) diverged("curve point at step " + std::to_string(c.step));
    }

    void step_and_reset(const Stmt& s, const char* what) {
        sqlite3_stmt* raw = s.raw();
        int rc = sqlite3_step(raw);
        if (rc != SQLITE_DONE) {
            StoreError e(db_.path(), what, sqlite3_errmsg(db_.handle()), sqlite3_extended_errcode(db_.handle()));
            sqlite3_reset(raw);
            throw e;
        }
        sqlite3_reset(raw);
    }

    void insert_event(const BreakEvent& e, int64_t seq) {
        sqlite3_stmt* s = event_.raw();
        sqlite3_bind_int64(s, 1, run_id_);
        sqlite3_bind_int64(s, 2, seq);
        sqlite3_bind_double(s, 3, static_cast<double>(e.step));
        sqlite3_bind_int(s, 4, e.beam_id);
        sqlite3_bind_int(s, 5, e.i);
        sqlite3_bind_int(s, 6, e.j);
        sqlite3_bind_double(s, 7, e.midpoint.x);
        sqlite3_bind_double(s, 8, e.midpoint.y);
        sqlite3_bind_double(s, 9, e.midpoint.z);
        sqlite3_bind_double(s, 10, e.energy);
        sqlite3_bind_double(s, 11, e.energy_axial);
        sqlite3_bind_double(s, 12, e.energy_bend);
        sqlite3_bind_double(s, 13, e.energy_torsion);
        sqlite3_bind_double(s, 14, e.axial_strain);
        sqlite3_bind_double(s, 15, e.theta_i);
        sqlite3_bind_double(s, 16, e.theta_j);
        sqlite3_bind_double(s, 17, e.psi);
        sqlite3_bind_double(s, 18, e.stretch_term);
        sqlite3_bind_double(s, 19, e.bend_term);
        sqlite3_bind_text(s, 20, c_name_of(e.mode), -1, SQLITE_STATIC);
        sqlite3_bind_int(s, 21, e.clamped ? 1 : 0);
        sqlite3_bind_double(s, 22, e.strain);
        step_and_reset(event_, "inserting a break event");
    }

    void insert_curve(const CurvePoint& c) {
        sqlite3_stmt* s = curve_.raw();
        sqlite3_bind_int64(s, 1, run_id_);
        sqlite3_bind_int64(s, 2, c.step);
        sqlite3_bind_double(s, 3, c.strain);
        sqlite3_bind_double(s, 4, c.stress);
        sqlite3_bind_double(s, 5, c.stress_top);
        sqlite3_bind_double(s, 6, c.stress_bottom);
        sqlite3_bind_int64(s, 7, c.broken);
        sqlite3_bind_double(s, 8, c.kinetic_energy);
        sqlite3_bind_double(s, 9, c.beam_energy);
        step_and_reset(curve_, "inserting a curve point");
    }

    Db& db_;
    int64_t run_id_;
    std::optional<int64_t> job_id_;
    Stmt event_, curve_, run_, job_, checkpoint_, stored_event_, stored_curve_;
    int64_t last_seq_ = 0, last_step_ = 0;
    /// Resumed runs: rows up to these are already stored (confirmed, not written again).
    bool resuming_ = false;
    int64_t stored_seq_ = 0, stored_curve_step_ = 0;
    std::string previous_checkpoint_, superseded_checkpoint_;
    int64_t transactions_ = 0;
};

double thread_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

struct StoreWriter::Impl {
    std::filesystem::path path;
    int64_t run_id = 0;
    WriterOptions options;
    std::unique_ptr<Db> db;
    std::unique_ptr<BatchCommitter> committer;

    std::mutex mutex;
    std::condition_variable work;   ///< the writer waits here for something to commit
    std::condition_variable space;  ///< producers and flush() wait here
    Batch pending;
    uint64_t submitted = 0;         ///< hand-overs so far (on_* calls with content)
    uint64_t committed = 0;         ///< hand-overs durably committed
    int flush_waiters = 0;
    bool stop = false;
    bool closed = false;
    std::optional<std::string> error;  ///< the writer thread's failure, once it happened
    std::atomic<bool> failed{false};
    std::atomic<int64_t> events_committed{0};
    std::atomic<int64_t> batches_committed{0};
    std::atomic<double> writer_cpu{0};
    std::chrono::steady_clock::time_point opened = std::chrono::steady_clock::now();
    std::thread thread;

    [[noreturn]] void throw_error() const {
        throw StoreError(path, "the store writer of run " + std::to_string(run_id) + " stopped", *error);
    }

    bool commit_due() const {
        return stop || flush_waiters > 0 || pending.events.size() >= options.batch_events;
    }

    void loop() {
        Batch taken;
        std::unique_lock lock(mutex);
        for (;;) {
            work.wait(lock, [&] { return stop || !pending.empty(); });
            if (pending.empty()) return;  // stop requested and nothing left
            // Let a batch build up for at most max_latency unless it is due earlier.
            auto deadline = std::chrono::steady_clock::now() + options.max_latency;
            work.wait_until(lock, deadline, [&] { return commit_due(); });
            std::swap(taken, pending);
            uint64_t generation = submitted;
            lock.unlock();
            space.notify_all();
            try {
                committer->commit(taken, options.batch_events);
            } catch (const std::exception& e) {
                lock.lock();
                error = e.what();
                failed = true;
                space.notify_all();
                return;
            }
            // The store no longer points at the previous checkpoint: its file can go. Best
            // effort: a file left behind (a crash just now) is removed when the run ends.
            if (auto old = committer->take_superseded_checkpoint(); !old.empty()) taken.overtaken.push_back(old);
            for (const auto& old : taken.overtaken) {
                std::error_code ignored;
                std::filesystem::remove(old, ignored);
            }
            events_committed += static_cast<int64_t>(taken.events.size());
            batches_committed = committer->transactions();
            writer_cpu = thread_cpu_seconds();
            taken.clear();
            lock.lock();
            committed = generation;
            space.notify_all();
        }
    }

    /// Waits (the lock released meanwhile) for room in the queue; the caller then appends.
    void wait_for_room(std::unique_lock<std::mutex>& lock, std::size_t incoming) {
        space.wait(lock, [&] {
            return failed || pending.events.empty() ||
                   pending.events.size() + incoming <= options.queue_capacity;
        });
        if (failed) throw_error();
    }

    /// Called with the lock held after appending: wakes the writer when it has to act.
    void handed_over(std::unique_lock<std::mutex>& lock, bool was_empty, std::size_t events_before) {
        ++submitted;
        bool crossed = events_before < options.batch_events && pending.events.size() >= options.batch_events;
        lock.unlock();
        if (was_empty || crossed) work.notify_one();
    }
};

StoreWriter::StoreWriter(const std::filesystem::path& path, int64_t run_id, WriterOptions options)
    : impl_(std::make_unique<Impl>()) {
    if (options.batch_events == 0 || options.queue_capacity == 0)
        throw StoreError(path, "StoreWriter: batch_events and queue_capacity must be at least 1");
    impl_->path = path;
    impl_->run_id = run_id;
    impl_->options = options;
    impl_->db = open_writer_connection(path, options.open);
    // 32 MiB of page cache: a batch (~150 B per event) and the b-tree's right edge stay in
    // memory, so a transaction never spills into the WAL before its commit.
    impl_->db->exec("PRAGMA cache_size = -32768", "sizing the writer's page cache");
    impl_->committer = std::make_unique<BatchCommitter>(*impl_->db, run_id, options.job_id, options.resume);
    impl_->pending.events.reserve(std::min<std::size_t>(options.queue_capacity, 1 << 16));
    impl_->thread = std::thread([impl = impl_.get()] { impl->loop(); });
}

StoreWriter::~StoreWriter() {
    try {
        close();
    } catch (...) {
        // Documented: the destructor cannot report; close() does.
    }
}

void StoreWriter::on_breaks(std::span<const BreakEvent> events) {
    if (impl_->failed) {
        std::lock_guard lock(impl_->mutex);
        impl_->throw_error();
    }
    if (events.empty()) return;
    std::unique_lock lock(impl_->mutex);
    if (impl_->closed) throw StoreError(impl_->path, "StoreWriter: on_breaks after close()");
    impl_->wait_for_room(lock, events.size());
    bool was_empty = impl_->pending.empty();
    std::size_t before = impl_->pending.events.size();
    impl_->pending.events.insert(impl_->pending.events.end(), events.begin(), events.end());
    impl_->handed_over(lock, was_empty, before);
}

void StoreWriter::on_curve(const CurvePoint& point) {
    std::unique_lock lock(impl_->mutex);
    if (impl_->failed) impl_->throw_error();
    if (impl_->closed) throw StoreError(impl_->path, "StoreWriter: on_curve after close()");
    bool was_empty = impl_->pending.empty();
    std::size_t before = impl_->pending.events.size();
    impl_->pending.curve.push_back(point);
    impl_->handed_over(lock, was_empty, before);
}

void StoreWriter::on_progress(const Progress& progress) {
    std::unique_lock lock(impl_->mutex);
    if (impl_->failed) impl_->throw_error();
    if (impl_->closed) throw StoreError(impl_->path, "StoreWriter: on_progress after close()");
    bool was_empty = impl_->pending.empty();
    std::size_t before = impl_->pending.events.size();
    impl_->pending.progress = progress;
    impl_->handed_over(lock, was_empty, before);
}

void StoreWriter::on_checkpoint(const CheckpointInfo& checkpoint) {
    std::unique_lock lock(impl_->mutex);
    if (impl_->failed) impl_->throw_error();
    if (impl_->closed) throw StoreError(impl_->path, "StoreWriter: on_checkpoint after close()");
    bool was_empty = impl_->pending.empty();
    std::size_t before = impl_->pending.events.size();
    if (impl_->pending.checkpoint && impl_->pending.checkpoint->path != checkpoint.path)
        impl_->pending.overtaken.push_back(impl_->pending.checkpoint->path);
    impl_->pending.checkpoint = checkpoint;
    impl_->pending.checkpoint_load_seconds = loading_seconds();
    impl_->handed_over(lock, was_empty, before);
}

double StoreWriter::loading_seconds() const {
    const std::chrono::duration<double> since = std::chrono::steady_clock::now() - impl_->opened;
    return impl_->options.load_seconds_before + since.count();
}

void StoreWriter::flush() {
    std::unique_lock lock(impl_->mutex);
    if (impl_->closed) {
        if (impl_->error) impl_->throw_error();
        return;
    }
    uint64_t target = impl_->submitted;
    ++impl_->flush_waiters;
    impl_->work.notify_one();
    impl_->space.wait(lock, [&] { return impl_->failed || impl_->committed >= target; });
    --impl_->flush_waiters;
    if (impl_->failed) impl_->throw_error();
}

void StoreWriter::close() {
    {
        std::unique_lock lock(impl_->mutex);
        if (impl_->closed) return;
        impl_->closed = true;
        impl_->stop = true;
    }
    impl_->work.notify_one();
    if (impl_->thread.joinable()) impl_->thread.join();
    impl_->committer.reset();
    impl_->db.reset();
    if (impl_->error) impl_->throw_error();
}

int64_t StoreWriter::run_id() const { return impl_->run_id; }
int64_t StoreWriter::events_committed() const { return impl_->events_committed; }
int64_t StoreWriter::batches_committed() const { return impl_->batches_committed; }
double StoreWriter::writer_cpu_seconds() const { return impl_->writer_cpu; }

}  // namespace rockdem::store
