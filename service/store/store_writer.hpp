#pragma once
// StoreWriter: the engine's EventSink that streams one run into the store.
//
// The stepping thread only copies events into a bounded in-memory queue (one mutex hold per
// call, no SQLite); one writer thread, with its own connection, commits what is queued in
// batched transactions of prepared statements. A batch is committed when `batch_events` are
// pending or `max_latency` has passed, so a SIGKILL loses at most the uncommitted tail and the
// stored events stay a gap-free prefix seq 1..n of the run. When the queue is full the
// stepping thread waits (back-pressure, never loss). A writer failure (disk full, ...) is
// rethrown as StoreError from the next on_* call, flush() or close() — never swallowed.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>

#include "rockdem/events.hpp"
#include "store/store.hpp"

namespace rockdem::store {

struct WriterOptions {
    std::size_t queue_capacity = 1 << 16;       ///< events queued before on_breaks waits
    std::size_t batch_events = 1 << 13;         ///< commit as soon as this many are pending;
                                                ///< also the most events in one transaction
    std::chrono::milliseconds max_latency{200}; ///< longest an event waits to be committed
    std::optional<int64_t> job_id;              ///< mirror on_progress into this job's row
    /// A run should not fail because another connection held the lock for a while.
    OpenOptions open{60000};
    /// A resumed run (Store::resume_run) continues from a checkpoint after `breaks` events at
    /// `step`. The engine recomputes the steps after it, bit for bit as the first time, so the
    /// events and curve points the store already holds beyond the checkpoint come again: each
    /// is compared with the stored row (step, beam and strain; step and stress) and not written
    /// twice, and only what follows them is appended. Readers never see a row twice, a gap, or
    /// a row change. A recomputed row that differs from the stored one stops the writer with
    /// a StoreError (the run then fails) rather than write anything.
    struct Resume {
        int64_t step = 0;
        int64_t breaks = 0;
    };
    std::optional<Resume> resume;
    /// Loading time of the sittings before this one, s (a resumed run: the value its checkpoint
    /// recorded), so that loading_seconds() is the whole run's.
    double load_seconds_before = 0;
};

class StoreWriter final : public EventSink {
public:
    /// Opens its own read-write connection to `path` (which Store::open must have migrated)
    /// and starts the writer thread. The run must exist and be 'running'; seq continues after
    /// the events already stored for it.
    StoreWriter(const std::filesystem::path& path, int64_t run_id, WriterOptions options = {});
    /// Calls close(); an error at that point is discarded, so call close() to see it.
    ~StoreWriter() override;

    StoreWriter(const StoreWriter&) = delete;
    StoreWriter& operator=(const StoreWriter&) = delete;

    void on_breaks(std::span<const BreakEvent> events) override;
    void on_curve(const CurvePoint& point) override;
    /// Keeps only the latest progress; it is written (runs.steps, and the job's progress
    /// when WriterOptions::job_id is set) with the next batch.
    void on_progress(const Progress& progress) override;
    /// Records the checkpoint (runs.checkpoint_*) in the transaction that commits the events and
    /// curve points handed over before it, so the store vouches for a checkpoint only when
    /// everything up to its step is stored; then removes the run's previous checkpoint file.
    void on_checkpoint(const CheckpointInfo& checkpoint) override;

    /// Blocks until everything handed over so far is committed.
    void flush();
    /// flush(), then stops the thread and closes the connection. Idempotent.
    void close();

    int64_t run_id() const;
    int64_t events_committed() const;   ///< break events durably in the store
    int64_t batches_committed() const;  ///< transactions committed so far
    /// CPU seconds the writer thread has used (updated after each batch): its load per event,
    /// independent of other work sharing the machine.
    double writer_cpu_seconds() const;
    /// The run's loading time so far: WriterOptions::load_seconds_before plus the wall time since
    /// this writer opened. Each checkpoint records it (runs.checkpoint_load_seconds), and it is
    /// the run's load_seconds when the sitting ends.
    double loading_seconds() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rockdem::store
