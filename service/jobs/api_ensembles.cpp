// POST /ensembles, GET /ensembles, GET /ensembles/<id>, GET /ensembles/<id>/stats: one run
// configuration run once per seed by this service's job queue, its members' states, and its
// statistics pooled over the members beside their spread (jobs/ensemble.hpp).
#include <charconv>
#include <limits>

#include "jobs/api.hpp"
#include "jobs/ensemble.hpp"
#include "jobs/problem.hpp"
#include "jobs/text_checks.hpp"

namespace rockdem::jobs {

namespace {

int64_t ensemble_id(const std::string& text) {
    int64_t id = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || ptr != text.data() + text.size() || id < 1) throw not_found("ensemble", text);
    return id;
}

Reply json_reply(int status, nlohmann::json body) {
    Reply r;
    r.status = status;
    r.body = std::move(body);
    return r;
}

/// The configuration's field errors, named from the request body (`config.sample.particles`).
std::vector<config::FieldError> under_config(std::vector<config::FieldError> errors) {
    for (auto& e : errors) e.field = e.field.empty() ? "config" : "config." + e.field;
    return errors;
}

}  // namespace

Reply Api::submit_ensemble(const std::string& body, const std::optional<std::string>& key, const QueryParams& query) {
    Query(query, {}).finish();
    if (key) {
        bool printable = !key->empty() && key->size() <= options_.max_idempotency_key;
        for (unsigned char c : *key) printable = printable && c >= 0x21 && c <= 0x7e;
        if (!printable)
            throw unprocessable("invalid Idempotency-Key header",
                                {{"Idempotency-Key", "must be 1 to " + std::to_string(options_.max_idempotency_key) +
                                                         " printable ASCII characters without spaces"}});
    }
    if (body.find('\0') != std::string::npos)
        throw bad_request("the body is not JSON: it contains a NUL byte", {{"body", "contains a NUL byte"}});
    if (!valid_utf8(body)) throw bad_request("the body is not JSON: it is not valid UTF-8", {{"body", "is not valid UTF-8"}});
    check_json_depth(body, options_.max_json_depth);
    check_json_keys_and_numbers(body);
    nlohmann::json request;
    try {
        request = nlohmann::json::parse(body);
    } catch (const nlohmann::json::exception& e) {
        throw bad_request(std::string("the body is not JSON: ") + e.what(), {{"body", e.what()}});
    }
    if (!request.is_object())
        throw unprocessable("the body must be an object {\"config\", \"seeds\"}", {{"body", "must be a JSON object"}});
    std::vector<config::FieldError> errors;
    for (const auto& [k, _] : request.items())
        if (k != "config" && k != "seeds" && k != "executor") errors.push_back({k, "unknown field"});
    const std::string executor = request.contains("executor") && request["executor"].is_string()
                                     ? request["executor"].get<std::string>()
                                     : store::name(store::Executor::local);
    if (request.contains("executor") && !request["executor"].is_string())
        errors.push_back({"executor", "must be \"local\""});
    else if (executor == store::name(store::Executor::slurm))
        errors.push_back({"executor", "the service runs ensembles in its own job queue; submit Slurm ensembles with "
                                      "rockdem ensemble --executor slurm on the cluster"});
    else if (executor != store::name(store::Executor::local))
        errors.push_back({"executor", "'" + executor + "' is not local"});
    std::vector<int64_t> seeds;
    if (!request.contains("seeds")) errors.push_back({"seeds", "required: a list of seeds or a text like \"1-10\""});
    else
        try {
            seeds = parse_seeds(request["seeds"]);
        } catch (const std::invalid_argument& e) {
            errors.push_back({"seeds", e.what()});
        }
    if (!request.contains("config")) errors.push_back({"config", "required: the members' run configuration (without seed)"});
    else if (!request["config"].is_object()) errors.push_back({"config", "must be an object (a run configuration)"});
    else if (request["config"].contains("slurm"))
        errors.push_back({"config.slurm", "Slurm options are for rockdem ensemble --executor slurm"});
    if (!errors.empty()) throw unprocessable("the ensemble request has invalid fields", errors);

    EnsemblePlan plan;
    try {
        plan = plan_ensemble(request["config"], seeds, options_.limits);
    } catch (const config::ValidationError& e) {
        throw unprocessable("the ensemble's run configuration has invalid fields", under_config(e.errors));
    } catch (const config::SyntaxError& e) {
        throw bad_request(std::string("the configuration is not JSON: ") + e.what(), {{"config", e.what()}});
    }
    store::NewEnsemble e;
    e.config_json = plan.base_config.dump();
    e.tc = plan.tc;
    e.idempotency_key = key;
    for (std::size_t k = 0; k < seeds.size(); ++k) e.members.push_back({seeds[k], plan.member_configs[k], {}});
    store::EnsembleCreated created;
    try {
        created = writer_.create_local_ensemble(e, options_.max_queued_jobs);
    } catch (const store::QueueFull& full) {
        throw queue_full("the job queue has no room for " + std::to_string(e.members.size()) + " members (" +
                         full.what() + ")");
    }
    if (!created.created) {
        // Idempotent only for the same request.
        nlohmann::json seeds_json = seeds;
        if (created.ensemble.config_json != e.config_json || nlohmann::json(created.ensemble.seeds) != seeds_json)
            throw unprocessable("the Idempotency-Key was already used with another ensemble",
                                {{"Idempotency-Key", "already used for ensemble " + std::to_string(created.ensemble.id) +
                                                         " with a different configuration or seeds"}});
    }
    if (created.created && queue_) queue_->wake();
    Reply r = json_reply(202, ensemble_json(created.ensemble));
    r.headers.emplace_back("Location", "/ensembles/" + std::to_string(created.ensemble.id));
    if (!created.created) r.headers.emplace_back("Idempotent-Replayed", "true");
    return r;
}

Reply Api::list_ensembles(const QueryParams& query) {
    Query q(query, {"limit", "offset"});
    store::Page page;
    page.limit = q.integer("limit", 100, 1, 1000);
    page.offset = q.integer("offset", 0, 0, std::numeric_limits<int32_t>::max());
    q.finish();
    auto reader = readers_.acquire();
    nlohmann::json list = nlohmann::json::array();
    for (const auto& e : reader->list_ensembles(page)) list.push_back(ensemble_json(e));
    return json_reply(200, {{"ensembles", list}, {"total", reader->count_ensembles()}, {"limit", page.limit},
                            {"offset", page.offset}});
}

Reply Api::get_ensemble(const std::string& id, const QueryParams& query) {
    Query(query, {}).finish();
    auto reader = readers_.acquire();
    auto e = reader->get_ensemble(ensemble_id(id));
    if (!e) throw not_found("ensemble", id);
    return json_reply(200, ensemble_json(*e));
}

Reply Api::ensemble_stats(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "phase"});
    auto tc = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    auto phase = q.choice("phase", "all", {"pre", "post", "all"});
    q.finish();
    auto permit = heavy_reads_.acquire();
    auto reader = readers_.acquire();
    auto e = reader->get_ensemble(ensemble_id(id));
    if (!e) throw not_found("ensemble", id);
    analysis::StatsOptions options;
    options.phases = {phase};
    try {
        Reply r = json_reply(200, jobs::ensemble_stats(*reader, *e, tc, options));  // read-only: computes, never stores
        r.hold = std::move(permit);
        return r;
    } catch (const std::invalid_argument& ex) {
        throw Problem(409, "Conflict", ex.what());
    }
}

}  // namespace rockdem::jobs
