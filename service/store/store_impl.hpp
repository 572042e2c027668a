#pragma once
// Store's private state, shared by the store_*.cpp files that implement its parts.
#include <memory>
#include <mutex>

#include "store/db.hpp"
#include "store/store.hpp"

namespace rockdem::store {

struct Store::Impl {
    std::filesystem::path path;
    std::unique_ptr<Db> db;
    bool read_only = false;
    RecoveryReport recovery;
    /// One connection serves one statement sequence at a time: every public call holds it.
    mutable std::mutex mutex;

    /// Throws StoreError when the store is read-only (for functions that write).
    void require_writable(const char* what) const {
        if (read_only)
            throw StoreError(path, std::string(what) + " needs a read-write store; this one was opened read-only");
    }
};

/// The SQL expression for "now" as the store writes timestamps.
inline constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";

/// Inserts a simulated run with status 'queued' and no sample, stamped with this process and
/// its provenance, for a job about to be (re-)queued; the caller holds a transaction. Returns
/// its id (store_runs.cpp). Throws StoreError for a tc that is not finite and > 0.
int64_t insert_queued_run(Db& db, const std::string& config_json, double tc);

/// Moves job `job_id`'s run, if it is still 'queued', to `status` (failed or cancelled) with
/// `reason`: a job that ends before its run started takes its run with it (store_jobs.cpp).
void settle_queued_run(Db& db, int64_t job_id, RunStatus status, const std::string& reason);
/// Throws QueueFull when `adding` more queued jobs would pass `max_queued` (when given).
void check_queue_room(Db& db, int64_t adding, std::optional<int64_t> max_queued);

/// Runs recovery on a writer connection (recovery.cpp).
RecoveryReport recover_dead_writers(Db& db);

}  // namespace rockdem::store
