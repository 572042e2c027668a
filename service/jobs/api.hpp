#pragma once
// The HTTP API (docs/model.md §15) as a plain library: each route is one method
// taking the request's decoded parts and returning a Reply, or throwing a Problem. It never
// sees the transport; service/http maps httplib requests onto it.
#include <cstdint>
#include <filesystem>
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
    /// The one writable connection of the request side (enqueue, cancel, import). Reads never use it.
    store::Store writer_;
};

/// Throws a 400 Problem when `text` nests arrays/objects deeper than `max_depth` (checked
/// before parsing, so a hostile body cannot exhaust the parser's or destructor's stack).
void check_json_depth(const std::string& text, int max_depth);

}  // namespace rockdem::jobs
