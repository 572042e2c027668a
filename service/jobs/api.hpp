#pragma once
// The HTTP API (docs/model.md §15) as a plain library: each route is one method
// taking the request's decoded parts and returning a Reply, or throwing a Problem. It never
// sees the transport; service/http maps httplib requests onto it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/run_config.hpp"
#include "jobs/burst_cache.hpp"
#include "jobs/job_queue.hpp"
#include "jobs/query.hpp"
#include "jobs/reader_pool.hpp"
#include "jobs/work_slots.hpp"
#include "store/store.hpp"

namespace rockdem::jobs {

struct Reply {
    int status = 200;
    nlohmann::json body;
    std::vector<std::pair<std::string, std::string>> headers;
    /// A download that is not JSON (CSV, a tar archive): sent as `raw_body` with this media
    /// type when set, and `body` is ignored.
    std::string content_type;
    std::string raw_body;
    /// A large answer written as it is produced, never held whole (with `content_type`): each
    /// call appends the next piece to `out` and returns false after the last one. What it
    /// needs (a store connection, a work slot, scratch files) lives in its captures and is
    /// released when the answer is done. Sent with `stream_length` as Content-Length when the
    /// size is known in advance, else chunked.
    std::function<bool(std::string& out)> stream;
    std::optional<std::uint64_t> stream_length;
    /// Kept until the answer is written, then dropped: the work slot of an answer computed
    /// whole (statistics), so that a client that reads slowly holds the slot and never a
    /// request thread beyond the budget.
    std::shared_ptr<void> hold;
};

struct ApiOptions {
    /// Bounds on submitted configurations; sample files are never read for HTTP callers.
    config::Limits limits{200000, false};
    /// Deepest JSON nesting a request body may have (the configuration needs 3).
    int max_json_depth = 32;
    /// Longest Idempotency-Key accepted.
    std::size_t max_idempotency_key = 200;
    /// In-memory burst catalogues computed for reads (burst_cache.hpp): catalogues and bursts.
    std::size_t burst_cache_entries = 32;
    std::size_t burst_cache_bursts = 2'000'000;
    /// Jobs that may wait in the queue; past it POST /jobs and /ensembles get 503 + Retry-After.
    int64_t max_queued_jobs = 1000;
    /// ParaView exports that may run at once (each writes its frames to scratch files and
    /// streams them); more get 503 + Retry-After.
    std::size_t max_exports = 2;
    /// Reads that compute or stream much (events, bursts, stats, scaling, ensemble stats) at
    /// once; more get 503 + Retry-After.
    std::size_t max_heavy_reads = 8;
    /// Largest ParaView export, in bytes of frames (checked before they are written).
    std::uint64_t max_export_bytes = std::uint64_t{1} << 30;
};

class Api {
public:
    /// `db_path` must be a migrated store (open it read-write once first). `queue` may be null
    /// (jobs are then only enqueued, for another process's workers).
    Api(std::filesystem::path db_path, JobQueue* queue, ApiOptions options = {});

    Reply health();
    /// POST /jobs. `key` is the Idempotency-Key header when given.
    Reply submit_job(const std::string& body, const std::optional<std::string>& key, const QueryParams& query);
    Reply list_jobs(const QueryParams& query);
    Reply get_job(const std::string& id, const QueryParams& query);
    Reply cancel_job(const std::string& id, const QueryParams& query);

    Reply list_runs(const QueryParams& query);
    Reply get_run(const std::string& id, const QueryParams& query);
    Reply run_curve(const std::string& id, const QueryParams& query);
    Reply run_events(const std::string& id, const QueryParams& query);
    Reply run_bursts(const std::string& id, const QueryParams& query);
    Reply run_stats(const std::string& id, const QueryParams& query);
    /// GET /runs/<id>/precursors: b-values, Omori sequences, failure forecast (api_stats.cpp).
    Reply run_precursors(const std::string& id, const QueryParams& query);
    /// GET /scaling?runs=1,2,3: the finite-size-scaling collapse over runs of several N (api_stats.cpp).
    Reply scaling(const QueryParams& query);
    /// GET /runs/<id>/paraview?frames=K: the ParaView files of `rockdem export` as one tar.
    Reply run_paraview(const std::string& id, const QueryParams& query);
    /// POST /runs/import?tc=T with a CSV body.
    Reply import_run(const std::string& body, const QueryParams& query);

    /// POST /ensembles: {"config", "seeds", "executor"} → one job per seed (api_ensembles.cpp).
    Reply submit_ensemble(const std::string& body, const std::optional<std::string>& key, const QueryParams& query);
    Reply list_ensembles(const QueryParams& query);
    Reply get_ensemble(const std::string& id, const QueryParams& query);
    /// GET /ensembles/<id>/stats: pooled statistics and the members' spread (jobs/ensemble.hpp).
    Reply ensemble_stats(const std::string& id, const QueryParams& query);

private:
    store::RunRecord find_run(const store::Store& reader, const std::string& id) const;
    std::optional<int64_t> burst_count(store::Store& reader, const store::RunRecord& run);
    nlohmann::json run_summary(store::Store& reader, const store::RunRecord& run);
    /// The bursts of `run` for `tc` without writing: the stored catalogue, the in-memory cache
    /// (finished runs), or computed from the events on the reader's connection.
    std::shared_ptr<const analysis::RunBursts> bursts_for(store::Store& reader, const store::RunRecord& run, double tc,
                                                          const analysis::BurstOptions& options = {});

    std::filesystem::path db_path_;
    JobQueue* queue_;
    ApiOptions options_;
    ReaderPool readers_;
    BurstCache bursts_;
    WorkSlots exports_;
    WorkSlots heavy_reads_;
    /// The one writable connection of the request side (enqueue, cancel, import). Reads never use it.
    store::Store writer_;
};

/// Throws a 400 Problem when `text` nests arrays/objects deeper than `max_depth` (checked
/// before parsing, so a hostile body cannot exhaust the parser's or destructor's stack).
void check_json_depth(const std::string& text, int max_depth);

}  // namespace rockdem::jobs
