#include "jobs/api.hpp"

#include <charconv>
#include <chrono>
#include <limits>
#include <random>
#include <sstream>

#include "jobs/catalogue_csv.hpp"
#include "jobs/json_views.hpp"
#include "jobs/problem.hpp"
#include "jobs/text_checks.hpp"
#include "analysis/burst_io.hpp"
#include "projection/run_projection.hpp"
#include "export/run_export.hpp"
#include "jobs/tar_archive.hpp"

namespace rockdem::jobs {

namespace {

constexpr int64_t kMaxPage = 1000;          // jobs and runs per page
constexpr int64_t kMaxEventsPage = 100000;  // events per page

/// Path ids are matched as digits by the router; one too large for int64 cannot exist.
int64_t parse_id(const std::string& what, const std::string& text) {
    int64_t id = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || ptr != text.data() + text.size() || id < 1) throw not_found(what, text);
    return id;
}

Reply json_reply(int status, nlohmann::json body) {
    Reply r;
    r.status = status;
    r.body = std::move(body);
    return r;
}

/// A printable-ASCII key of bounded length (it is stored and compared byte for byte).
void check_idempotency_key(const std::string& key, std::size_t max_length) {
    bool printable = !key.empty();
    for (unsigned char c : key) printable = printable && c >= 0x21 && c <= 0x7e;
    if (!printable || key.size() > max_length)
        throw unprocessable("invalid Idempotency-Key header",
                            {{"Idempotency-Key", "must be 1 to " + std::to_string(max_length) +
                                                     " printable ASCII characters without spaces"}});
}

/// A fresh private directory under the system's temporary one, removed with its files when
/// this goes out of scope (also when the export throws half-way).
class ScratchDir {
public:
    ScratchDir() {
        std::random_device rd;
        path_ = std::filesystem::temp_directory_path() /
                ("rockdem-export-" + std::to_string(rd()) + "-" + std::to_string(rd()));
        std::filesystem::create_directory(path_);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

/// Events a streamed answer reads from the store at a time.
constexpr int64_t kStreamPage = 1000;

store::Page page_of(Query& q) {
    store::Page page;
    page.limit = q.integer("limit", 100, 1, kMaxPage);
    page.offset = q.integer("offset", 0, 0, std::numeric_limits<int32_t>::max());
    return page;
}

}  // namespace

void check_json_depth(const std::string& text, int max_depth) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (char c : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
            continue;
        }
        if (c == '"') in_string = true;
        else if (c == '{' || c == '[') {
            if (++depth > max_depth)
                throw bad_request("the body nests JSON deeper than " + std::to_string(max_depth) + " levels",
                                  {{"body", "nested deeper than " + std::to_string(max_depth) + " levels"}});
        } else if (c == '}' || c == ']') {
            --depth;
        }
    }
}

Api::Api(std::filesystem::path db_path, JobQueue* queue, ApiOptions options)
    : db_path_(db_path),
      queue_(queue),
      options_(options),
      readers_(db_path),
      bursts_(options.burst_cache_entries, options.burst_cache_bursts),
      exports_("ParaView exports", options.max_exports),
      heavy_reads_("reads of events, bursts and statistics", options.max_heavy_reads),
      writer_(store::Store::open(db_path)) {}

Reply Api::health() {
    try {
        auto reader = readers_.acquire();
        nlohmann::json unrecorded = nlohmann::json::array();
        if (queue_)
            for (const auto& e : queue_->unrecorded_ends())
                unrecorded.push_back({{"id", e.job_id}, {"state", store::name(e.state)},
                                      {"error", e.error ? nlohmann::json(*e.error) : nlohmann::json(nullptr)},
                                      {"store_error", e.store_error}});
        nlohmann::json body = {{"status", unrecorded.empty() ? "ok" : "degraded"},
                               {"schema_version", reader->schema_version()},
                               {"jobs", reader->count_jobs()},
                               {"runs", reader->count_runs()},
                               {"running_jobs", queue_ ? nlohmann::json(queue_->running_jobs()) : nlohmann::json::array()},
                               {"unrecorded_job_ends", unrecorded}};
        return json_reply(200, std::move(body));
    } catch (const store::StoreError& e) {
        // SQLite's words only: the error's own text names the store's path.
        throw Problem(503, "Service Unavailable",
                      "the store is not reachable: " + (e.sqlite_message().empty() ? std::string("it cannot be opened") : e.sqlite_message()));
    } catch (const std::exception& e) {
        throw Problem(503, "Service Unavailable", std::string("the store is not reachable: ") + e.what());
    }
}

// --- jobs --------------------------------------------------------------------------------

Reply Api::submit_job(const std::string& body, const std::optional<std::string>& key, const QueryParams& query) {
    Query q(query, {});
    q.finish();
    if (key) check_idempotency_key(*key, options_.max_idempotency_key);
    // Raw NUL never occurs in JSON text; nlohmann's parser would stop at it and accept the rest.
    if (body.find('\0') != std::string::npos)
        throw bad_request("the body is not JSON: it contains a NUL byte", {{"body", "contains a NUL byte"}});
    if (!valid_utf8(body))
        throw bad_request("the body is not JSON: it is not valid UTF-8", {{"body", "is not valid UTF-8"}});
    check_json_depth(body, options_.max_json_depth);
    check_json_keys_and_numbers(body);
    std::string canonical;
    double tc = 0;
    nlohmann::json effective;
    try {
        auto parsed = config::parse_run_config_text(body, options_.limits);
        tc = parsed.analysis.tc;
        effective = config::to_json(parsed);
        // Queued expanded, so that the job runs what was accepted even if a default changes
        // before it starts.
        canonical = effective.dump();
    } catch (const config::SyntaxError& e) {
        throw bad_request(std::string("the body is not JSON: ") + e.what(), {{"body", e.what()}});
    } catch (const config::ValidationError& e) {
        throw unprocessable("the run configuration has invalid fields", e.errors);
    }
    store::Store::Enqueued enqueued;
    try {
        enqueued = writer_.enqueue_job(canonical, tc, key, options_.max_queued_jobs);
    } catch (const store::QueueFull& e) {
        throw queue_full(std::string("the job queue is full (") + e.what() + ")");
    }
    if (!enqueued.created && enqueued.job.config_json != canonical)
        throw unprocessable("the Idempotency-Key was already used with another configuration",
                            {{"Idempotency-Key", "already used for job " + std::to_string(enqueued.job.id) +
                                                     " with a different configuration"}});
    if (enqueued.created && queue_) queue_->wake();
    const auto& job = enqueued.job;
    // The configuration it will run, defaults filled in: `{}` says what it asked for here.
    Reply r = json_reply(202, {{"id", job.id},
                               {"run_id", job.run_id ? nlohmann::json(*job.run_id) : nlohmann::json(nullptr)},
                               {"state", store::name(job.state)},
                               {"config", effective}});
    r.headers.emplace_back("Location", "/jobs/" + std::to_string(job.id));
    if (!enqueued.created) r.headers.emplace_back("Idempotent-Replayed", "true");
    return r;
}

Reply Api::list_jobs(const QueryParams& query) {
    Query q(query, {"limit", "offset"});
    auto page = page_of(q);
    q.finish();
    auto reader = readers_.acquire();
    nlohmann::json jobs = nlohmann::json::array();
    for (const auto& j : reader->list_jobs(page)) jobs.push_back(job_json(j));
    return json_reply(200, {{"jobs", jobs}, {"total", reader->count_jobs()}, {"limit", page.limit}, {"offset", page.offset}});
}

Reply Api::get_job(const std::string& id, const QueryParams& query) {
    Query(query, {}).finish();
    int64_t job_id = parse_id("job", id);
    auto reader = readers_.acquire();
    auto job = reader->get_job(job_id);
    if (!job) throw not_found("job", id);
    return json_reply(200, job_json(*job));
}

Reply Api::cancel_job(const std::string& id, const QueryParams& query) {
    Query(query, {}).finish();
    int64_t job_id = parse_id("job", id);
    if (queue_)
        if (auto end = queue_->unrecorded_end(job_id))
            throw Problem(409, "Conflict",
                          "job " + id + " has already ended (" + store::name(end->state) +
                              (end->error ? ": " + *end->error : std::string()) +
                              ") but the store could not record it yet (" + end->store_error +
                              "); it is retried, and a cancel changes nothing");
    auto job = writer_.request_cancel(job_id);
    if (!job) throw not_found("job", id);
    if (queue_) queue_->cancel(job_id);
    // 202: a running job stops at its next step boundary, after this answer.
    return json_reply(job->state == store::JobState::running ? 202 : 200, job_json(*job));
}

// --- runs --------------------------------------------------------------------------------

store::RunRecord Api::find_run(const store::Store& reader, const std::string& id) const {
    auto run = reader.get_run(parse_id("run", id));
    if (!run) throw not_found("run", id);
    return *run;
}

std::shared_ptr<const analysis::RunBursts> Api::bursts_for(store::Store& reader, const store::RunRecord& run,
                                                           double tc, const analysis::BurstOptions& options) {
    // The reader is read-only, so run_bursts uses a stored catalogue but never stores one;
    // finished runs' catalogues are kept in memory instead (bounded).
    bool finished = run.status != store::RunStatus::running && run.status != store::RunStatus::queued;
    if (finished)
        if (auto hit = bursts_.find(run.id, tc, options)) return hit;
    auto computed = std::make_shared<const analysis::RunBursts>(
        projection::run_bursts(reader, run.id, tc, analysis::ClampedBreaks::include, options));
    if (finished) bursts_.put(computed);
    return computed;
}

std::optional<int64_t> Api::burst_count(store::Store& reader, const store::RunRecord& run) {
    // Only final runs have a fixed count: the stored catalogue's, else computed (and kept in memory).
    if (run.status == store::RunStatus::queued || run.status == store::RunStatus::running) return std::nullopt;
    if (auto n = reader.count_bursts(run.id, run.tc)) return n;
    return static_cast<int64_t>(bursts_for(reader, run, run.tc)->bursts.size());
}

nlohmann::json Api::run_summary(store::Store& reader, const store::RunRecord& run) {
    std::optional<store::SampleRecord> sample;
    if (run.sample_id) sample = reader.get_sample(*run.sample_id);
    return run_json(run, sample, burst_count(reader, run));
}

Reply Api::list_runs(const QueryParams& query) {
    Query q(query, {"limit", "offset"});
    auto page = page_of(q);
    q.finish();
    auto reader = readers_.acquire();
    nlohmann::json runs = nlohmann::json::array();
    // Runs cancelled before they started (a job cancelled while queued) hold nothing to show;
    // GET /runs/<id> still answers them, so the id a 202 gave stays valid.
    for (const auto& r : reader->list_runs(page, false)) runs.push_back(run_summary(*reader, r));
    return json_reply(200, {{"runs", runs}, {"total", reader->count_runs(false)}, {"limit", page.limit}, {"offset", page.offset}});
}

Reply Api::get_run(const std::string& id, const QueryParams& query) {
    Query(query, {}).finish();
    auto reader = readers_.acquire();
    return json_reply(200, run_summary(*reader, find_run(*reader, id)));
}

Reply Api::run_curve(const std::string& id, const QueryParams& query) {
    Query(query, {}).finish();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    nlohmann::json points = nlohmann::json::array();
    for (const auto& c : reader->load_curve(run.id)) points.push_back(curve_point_json(c));
    return json_reply(200, points);
}

Reply Api::run_events(const std::string& id, const QueryParams& query) {
    Query q(query, {"after", "limit"});
    int64_t after = q.integer("after", 0, 0, std::numeric_limits<int64_t>::max());
    int64_t limit = q.integer("limit", 1000, 1, kMaxEventsPage);
    q.finish();
    auto permit = heavy_reads_.acquire();
    auto reader = std::make_shared<ReaderPool::Lease>(readers_.acquire());
    auto run = find_run(**reader, id);
    const int64_t total = (*reader)->count_events(run.id);
    // Written page by page as read from the store, in the key order of the JSON object
    // {"after", "events", "limit", "next_after", "run_id", "total"}: memory is one page,
    // whatever the limit.
    struct Cursor {
        int64_t after, left, given = 0, last_seq = 0;
        bool begun = false;
        WorkSlots::Permit permit;  ///< held, with the reader, until the answer is written
        std::shared_ptr<ReaderPool::Lease> reader;
    };
    auto cursor = std::make_shared<Cursor>(Cursor{after, limit, 0, 0, false, std::move(permit), reader});
    Reply r;
    r.content_type = "application/json";
    r.stream = [cursor, run_id = run.id, limit, total](std::string& out) {
        Cursor& c = *cursor;
        auto& reader = c.reader;
        if (!c.begun) {
            out += "{\"after\":" + std::to_string(c.after) + ",\"events\":[";
            c.begun = true;
        }
        if (c.left > 0) {
            auto page = (*reader)->load_events(run_id, c.last_seq > 0 ? c.last_seq : c.after, std::min(c.left, kStreamPage));
            for (const auto& e : page) {
                if (c.given++ > 0) out += ',';
                out += event_json(e).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
                c.last_seq = e.seq;
            }
            c.left = page.size() < static_cast<std::size_t>(std::min(c.left, kStreamPage)) ? 0 : c.left - static_cast<int64_t>(page.size());
            if (c.left > 0) return true;
        }
        const std::string next = c.given == limit ? std::to_string(c.last_seq) : "null";
        out += "],\"limit\":" + std::to_string(limit) + ",\"next_after\":" + next + ",\"run_id\":" +
               std::to_string(run_id) + ",\"total\":" + std::to_string(total) + "}";
        return false;
    };
    return r;
}

Reply Api::run_bursts(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "rc", "link", "phase", "min_size", "limit", "offset", "format"});
    auto format = q.choice("format", "json", {"json", "csv"});
    auto tc_arg = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    // Spatial linking length of the bursts and of their clusters field (docs/model.md §7.2–7.3).
    analysis::BurstOptions options;
    options.rc = q.number("rc", 0, std::numeric_limits<double>::max(), true);
    options.link = q.number("link", 0, std::numeric_limits<double>::max(), true);
    options.shapes = true;
    auto phase = q.choice("phase", "all", {"pre", "post", "all"});
    auto min_size = q.integer("min_size", 1, 1, std::numeric_limits<int64_t>::max());
    auto limit = q.integer("limit", std::numeric_limits<int64_t>::max(), 1, std::numeric_limits<int64_t>::max());
    auto offset = q.integer("offset", 0, 0, std::numeric_limits<int64_t>::max());
    q.finish();
    auto permit = heavy_reads_.acquire();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    double tc = tc_arg.value_or(run.tc);
    std::shared_ptr<const analysis::RunBursts> all = bursts_for(*reader, run, tc, options);
    auto selected = [min_size, phase](const analysis::Burst& b) {
        return b.size >= min_size && (phase == "all" || (b.phase && analysis::phase_name(*b.phase) == phase));
    };
    int64_t total = 0;
    for (const auto& b : all->bursts) total += selected(b) ? 1 : 0;
    const int64_t first = std::min<int64_t>(offset, total);
    const int64_t count = std::min<int64_t>(limit, total - first);
    // The page is written as it is formatted, a block of bursts at a time (the catalogue itself
    // is shared with the cache): memory is one block, whatever the page's size.
    struct Cursor {
        std::size_t at = 0;     ///< next burst of the catalogue to look at
        int64_t skipped = 0;    ///< selected bursts passed over (the offset)
        int64_t given = 0;      ///< selected bursts written
        bool begun = false;
        WorkSlots::Permit permit;  ///< held until the answer is written
    };
    auto cursor = std::make_shared<Cursor>();
    cursor->permit = std::move(permit);
    // The next block of the page (empty when it is complete).
    auto next_block = [all, selected, cursor, first, count] {
        std::vector<analysis::Burst> block;
        Cursor& c = *cursor;
        while (c.at < all->bursts.size() && c.given < count && block.size() < 2000) {
            const auto& b = all->bursts[c.at++];
            if (!selected(b)) continue;
            if (c.skipped < first) {
                ++c.skipped;
                continue;
            }
            block.push_back(b);
            ++c.given;
        }
        return block;
    };
    Reply r;
    if (format == "csv") {
        // The same columns as `rockdem bursts --format csv`; the JSON answer's envelope fields
        // (tc, total) travel as headers.
        r.content_type = "text/csv; charset=utf-8";
        r.headers.emplace_back("Content-Disposition", "attachment; filename=\"run-" + std::to_string(run.id) + "-bursts.csv\"");
        r.headers.emplace_back("X-Total-Count", std::to_string(total));
        r.stream = [cursor, next_block](std::string& out) {
            std::ostringstream csv;
            if (!cursor->begun) {
                analysis::write_bursts_csv_header(csv);
                cursor->begun = true;
            }
            auto block = next_block();
            analysis::write_bursts_csv_rows(csv, block);
            out += csv.str();
            return !block.empty();
        };
        return r;
    }
    // The key order of the JSON object nlohmann would write: bursts first, the envelope after.
    auto or_null = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    nlohmann::json tail = {{"link", or_null(options.link)}, {"min_size", min_size}, {"offset", offset}, {"phase", phase},
                           {"rc", or_null(options.rc)}, {"run_id", run.id}, {"tc", tc}, {"total", total}};
    std::string envelope = tail.dump();  // {"link":…,"total":N}
    r.content_type = "application/json";
    r.stream = [cursor, next_block, envelope](std::string& out) {
        if (!cursor->begun) {
            out += "{\"bursts\":[";
            cursor->begun = true;
        }
        const bool first_block = cursor->given == 0;
        auto block = next_block();
        for (std::size_t k = 0; k < block.size(); ++k) {
            if (!(first_block && k == 0)) out += ',';
            out += analysis::burst_to_json(block[k]).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        }
        if (!block.empty()) return true;
        out += "],";
        out.append(envelope, 1, std::string::npos);  // the envelope's fields after its '{'
        return false;
    };
    return r;
}

Reply Api::run_paraview(const std::string& id, const QueryParams& query) {
    Query q(query, {"frames"});
    // Fewer frames than the CLI's default: each frame repeats the events before it.
    constexpr int64_t kDefaultFrames = 20;
    const int64_t asked = q.integer("frames", kDefaultFrames, 1, exporter::kMaxFrames);
    q.finish();
    auto permit = exports_.acquire();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    // A frame is a strain level with the events up to it: more frames than events only repeat
    // frames, so the count is bounded by the events (the default shrinks to fit).
    const int64_t fill = std::max<int64_t>(1, reader->count_events(run.id));
    if (query.count("frames") && asked > fill)
        throw unprocessable("frames: run " + id + " has " + std::to_string(fill) + " break events, so at most " +
                                std::to_string(fill) + " frames",
                            {{"frames", "at most " + std::to_string(fill) + " for this run (its break events), got " +
                                            std::to_string(asked)}});
    const int frames = static_cast<int>(std::min(asked, fill));
    auto dir = std::make_shared<ScratchDir>();
    exporter::ExportSummary summary;
    try {
        summary = exporter::export_run_vtk(*reader, run.id, dir->path(),
                                           {.frames = frames, .max_frame_bytes = options_.max_export_bytes});
    } catch (const exporter::ExportBudgetError& e) {
        throw unprocessable(std::string("run ") + id + ": " + e.what(), {{"frames", e.what()}});
    } catch (const exporter::ExportInputError& e) {
        throw unprocessable(std::string("run ") + id + " has no ParaView export: " + e.what(), {{"run", e.what()}});
    }
    const std::string folder = "run-" + std::to_string(run.id) + "-paraview";
    std::vector<TarMember> members;
    for (const auto& f : summary.files) members.push_back({folder + "/" + f.filename().string(), f});
    const auto now = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    // The archive is read from the scratch files as it is sent; they go once their last bytes
    // are read, the export's slot when the answer is written.
    struct Archive {
        TarStream tar;
        std::shared_ptr<ScratchDir> dir;
        WorkSlots::Permit permit;
    };
    auto archive = std::make_shared<Archive>(
        Archive{TarStream(std::move(members), static_cast<long long>(now)), std::move(dir), std::move(permit)});
    Reply r;
    r.content_type = "application/x-tar";
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + folder + ".tar\"");
    r.stream_length = archive->tar.size();
    r.stream = [archive](std::string& out) {
        const bool more = archive->tar.next(out);
        if (!more) {
            // Every file's bytes are in `out`: the scratch files can go now.
            archive->dir.reset();
        }
        return more;
    };
    return r;
}

Reply Api::import_run(const std::string& body, const QueryParams& query) {
    Query q(query, {"tc", "source"});
    q.require("tc", "the catalogue's correlation time tc > 0, in its time unit");
    auto tc = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    auto source = q.text("source", "upload", 200);
    q.finish();
    if (!valid_utf8(body)) throw bad_request("the catalogue is not valid UTF-8 text", {{"body", "is not valid UTF-8"}});
    auto rows = parse_catalogue_csv(body);
    store::NewRun run;
    run.kind = store::RunKind::imported;
    run.config_json = nlohmann::json({{"analysis", {{"tc", *tc}}}, {"source", source}}).dump();
    run.tc = tc.value();
    run.source = source;
    run.time_unit = "catalogue";
    int64_t run_id = writer_.create_imported_run(run, rows);
    // Its catalogue for its own tc is stored with it (a write of this POST, not of later reads).
    projection::run_bursts(writer_, run_id);
    auto reader = readers_.acquire();
    Reply r = json_reply(201, run_summary(*reader, *reader->get_run(run_id)));
    r.headers.emplace_back("Location", "/runs/" + std::to_string(run_id));
    return r;
}

}  // namespace rockdem::jobs
