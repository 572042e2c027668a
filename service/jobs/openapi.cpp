#include "jobs/openapi.hpp"

#include "analysis/bursts.hpp"
#include "analysis/stats.hpp"
#include "config/config_schema.hpp"
#include "config/presets.hpp"
#include "rockdem/enum_names.hpp"
#include "rockdem/version.hpp"
#include "store/records.hpp"

namespace rockdem::jobs {

namespace {

using json = nlohmann::json;

json ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

/// The words of an enum from its one name table, in the enum's order (`word` is its name
/// function), then `extra` (null for a nullable field, "all" for a filter).
template <class E, class Word>
json words(std::initializer_list<E> values, Word word, std::initializer_list<json> extra = {}) {
    json out = json::array();
    for (E v : values) out.push_back(word(v));
    for (const json& x : extra) out.push_back(x);
    return out;
}
json burst_phases(std::initializer_list<json> extra) {
    return words({analysis::BurstPhase::pre, analysis::BurstPhase::post}, analysis::phase_name, extra);
}

json problem_response(const std::string& description) {
    return {{"description", description}, {"content", {{"application/problem+json", {{"schema", ref("Problem")}}}}}};
}

json json_response(const std::string& description, json schema) {
    return {{"description", description}, {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}

/// An object whose fields this document does not list (JSON Schema allows any; said outright,
/// because client generators otherwise type it as an object without fields).
json open_object(const std::string& description) {
    return {{"type", "object"}, {"additionalProperties", true}, {"description", description}};
}

json query_param(const std::string& name, json schema, const std::string& description, bool required = false) {
    return {{"name", name}, {"in", "query"}, {"required", required}, {"schema", std::move(schema)}, {"description", description}};
}

json id_param(const std::string& description) {
    return {{"name", "id"}, {"in", "path"}, {"required", true}, {"schema", {{"type", "integer"}, {"minimum", 1}}},
            {"description", description}};
}

json paging() {
    return json::array({query_param("limit", {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}, {"default", 100}}, "rows per page"),
                        query_param("offset", {{"type", "integer"}, {"minimum", 0}, {"default", 0}}, "rows skipped, newest first")});
}

json tc_param() {
    return query_param("tc", {{"type", "number"}, {"exclusiveMinimum", 0}},
                       "correlation time in the run's time unit (default: the run's tc)");
}

json rc_param() {
    return query_param("rc", {{"type", "number"}, {"exclusiveMinimum", 0}},
                       "spatial linking length of the bursts, in the run's length unit: breaks closer than tc in "
                       "time AND rc in space are linked (docs/model.md 7.2); default none = temporal bursts");
}

json phase_param() {
    return query_param("phase", {{"type", "string"}, {"enum", burst_phases({"all"})}, {"default", "all"}},
                       "bursts before or after the stress peak");
}

json common_errors(json responses, bool with_id, bool mutating) {
    responses["422"] = problem_response("unknown or invalid query parameters (errors name them)");
    if (with_id) responses["404"] = problem_response("no resource with this id");
    if (mutating) responses["401"] = problem_response("a token is configured and the request lacks `Authorization: Bearer <token>`");
    return responses;
}

json schemas() {
    json field_error = {{"type", "object"}, {"required", {"field", "message"}},
                        {"properties", {{"field", {{"type", "string"}, {"description", "dotted path, e.g. sample.particles"}}},
                                        {"message", {{"type", "string"}}}}}};
    json problem = {{"type", "object"}, {"description", "RFC 9457 problem details"},
                    {"required", {"title", "status", "detail", "errors"}},
                    {"properties", {{"type", {{"type", "string"}}}, {"title", {{"type", "string"}}}, {"status", {{"type", "integer"}}},
                                    {"detail", {{"type", "string"}}}, {"errors", {{"type", "array"}, {"items", ref("FieldError")}}}}}};
    json progress = {{"type", "object"},
                     {"properties", {{"phase", {{"type", {"string", "null"}}, {"enum", [] { json w = enum_names<Phase>(); w.push_back(nullptr); return w; }()}}},
                                     {"step", {{"type", "integer"}}}, {"strain", {{"type", "number"}}},
                                     {"fraction", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}}}}};
    json job = {{"type", "object"}, {"required", {"id", "state", "run_id", "progress", "error"}},
                {"properties", {{"id", {{"type", "integer"}}},
                                {"state", {{"type", "string"}, {"enum", words({store::JobState::queued, store::JobState::running, store::JobState::succeeded, store::JobState::failed, store::JobState::cancelled}, [](store::JobState s) { return store::name(s); })}}},
                                {"run_id", {{"type", {"integer", "null"}}, {"description", "the job's run, created with the job (status queued until a worker starts it); a re-queued job whose run had started gets a new one"}}},
                                {"progress", ref("Progress")}, {"error", {{"type", {"string", "null"}}}},
                                {"config", ref("RunConfig")}, {"created_at", {{"type", "string"}}},
                                {"started_at", {{"type", {"string", "null"}}}}, {"finished_at", {{"type", {"string", "null"}}}},
                                {"attempts", {{"type", "integer"}}}, {"cancel_requested", {{"type", "boolean"}}}}}};
    json run_config = config::run_config_schema();
    json run = {{"type", "object"},
                {"required", {"id", "kind", "status", "reason", "config", "tc", "sample", "peak_stress", "peak_strain", "break_events", "bursts"}},
                {"properties", {{"id", {{"type", "integer"}}}, {"kind", {{"type", "string"}, {"enum", words({store::RunKind::simulated, store::RunKind::imported}, [](store::RunKind k) { return store::name(k); })}}},
                                {"status", {{"type", "string"}, {"enum", words({store::RunStatus::queued, store::RunStatus::running, store::RunStatus::succeeded, store::RunStatus::failed, store::RunStatus::cancelled, store::RunStatus::interrupted}, [](store::RunStatus s) { return store::name(s); })}}},
                                {"reason", {{"type", {"string", "null"}}}}, {"config", ref("RunConfig")}, {"tc", {{"type", "number"}}},
                                {"sample", {{"type", {"object", "null"}}, {"required", {"particles", "beams", "porosity", "mean_contacts"}},
                                            {"properties", {{"particles", {{"type", "integer"}}}, {"beams", {{"type", "integer"}}},
                                                            {"porosity", {{"type", "number"}}}, {"mean_contacts", {{"type", "number"}}}}}}},
                                {"peak_stress", {{"type", {"number", "null"}}}}, {"peak_strain", {{"type", {"number", "null"}}}},
                                {"break_events", {{"type", "integer"}}},
                                {"bursts", {{"type", {"integer", "null"}}, {"description", "at the run's tc; null while queued or running"}}},
                                {"time_unit", {{"type", "string"}}}, {"source", {{"type", "string"}, {"description", "imported: the catalogue's name; else empty"}}},
                                {"created_at", {{"type", "string"}}}, {"finished_at", {{"type", {"string", "null"}}}},
                                {"clamp_thickness", {{"type", {"number", "null"}}}}, {"peak_step", {{"type", {"integer", "null"}}}},
                                {"first_break_strain", {{"type", {"number", "null"}}}}, {"final_strain", {{"type", {"number", "null"}}}},
                                {"steps", {{"type", "integer"}}}, {"dt", {{"type", {"number", "null"}}}},
                                {"time", {{"type", {"object", "null"}}, {"additionalProperties", true}, {"description", "how the run keeps time (docs/model.md)"}}},
                                {"timings", open_object("prepare_seconds, load_seconds, wall_seconds")},
                                {"provenance", open_object("version, git_commit, host, pid, threads, build_flags")}}}};
    json burst = {{"type", "object"},
                  {"required", {"index", "first_t", "last_t", "size", "energy", "duration", "wait_before", "wait_after", "x", "y", "z",
                                "strain", "phase", "rg", "clusters"}},
                  {"properties", {{"index", {{"type", "integer"}}}, {"first_t", {{"type", "number"}}}, {"last_t", {{"type", "number"}}},
                                  {"size", {{"type", "integer"}}}, {"energy", {{"type", "number"}}}, {"duration", {{"type", "number"}}},
                                  {"wait_before", {{"type", {"number", "null"}}}}, {"wait_after", {{"type", {"number", "null"}}}},
                                  {"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}, {"z", {{"type", "number"}}},
                                  {"strain", {{"type", {"number", "null"}}}}, {"phase", {{"type", {"string", "null"}}, {"enum", burst_phases({nullptr})}}},
                                  {"rg", {{"type", {"number", "null"}}, {"description", "radius of gyration of the breaks' positions"}}},
                                  {"clusters", {{"type", {"integer", "null"}}, {"description", "single-linkage clusters of the breaks at `link`; null without it"}}}}}};
    json curve_point = {{"type", "object"},
                        {"properties", {{"step", {{"type", "integer"}}}, {"strain", {{"type", "number"}}},
                                        {"stress", {{"type", "number"}}}, {"broken", {{"type", "integer"}}}}}};
    json stats_run = {{"type", "object"}, {"required", {"run", "tc", "bursts", "peak"}},
                      {"properties", {{"run", {{"type", "integer"}}}, {"tc", {{"type", "number"}}}, {"bursts", {{"type", "integer"}}},
                                      {"peak", {{"type", {"object", "null"}},
                                                {"properties", {{"step", {{"type", "integer"}}}, {"strain", {{"type", "number"}}}, {"stress", {{"type", "number"}}}}}}},
                                      {"onset", open_object("strains of the first, the 5th and the first 0.5 % of the pre-peak breaks")}}},
                      {"additionalProperties", true}};
    json stats_phase = {{"type", "object"}, {"required", {"breaks", "bursts"}},
                        {"description", "one phase's distributions, fits and scaling relations (service/analysis/README.md)"},
                        {"properties", {{"breaks", {{"type", "integer"}}}, {"bursts", {{"type", "integer"}}},
                                        {"size", open_object("burst sizes: binned density, fits")}, {"energy", open_object("burst energies")},
                                        {"duration", open_object("burst durations")}, {"waiting", open_object("waiting times")}}},
                        {"additionalProperties", true}};
    json stats = {{"type", "object"}, {"description", "the stats answer (service/analysis/README.md)"},
                  {"required", {"tc", "rc", "runs", "phases"}},
                  {"properties", {{"tc", {{"type", "number"}}}, {"rc", {{"type", {"number", "null"}}}},
                                  {"runs", {{"type", "array"}, {"items", stats_run}}},
                                  {"phases", {{"type", "object"}, {"description", "by phase: all, pre, post (as asked)"},
                                              {"additionalProperties", stats_phase}}}}},
                  {"additionalProperties", true}};
    return {{"FieldError", field_error}, {"Problem", problem}, {"Stats", stats}, {"Progress", progress}, {"Job", job},
            {"RunConfig", run_config}, {"Run", run}, {"Burst", burst}, {"CurvePoint", curve_point}};
}

json paths() {
    json p;
    json idem = {{"name", "Idempotency-Key"}, {"in", "header"}, {"required", false}, {"schema", {{"type", "string"}, {"maxLength", 200}}},
                 {"description", "the same key returns the same job (422 if reused with another configuration)"}};
    p["/jobs"]["post"] = {
        {"summary", "submit a run configuration as a job"}, {"operationId", "submitJob"},
        {"parameters", json::array({idem})},
        {"requestBody", {{"required", true}, {"content", {{"application/json", {{"schema", ref("RunConfig")}}}}}}},
        {"responses", common_errors({{"202", json_response("queued; Location: /jobs/<id>",
                                                           {{"type", "object"}, {"required", {"id", "run_id", "state"}}, {"properties", {{"id", {{"type", "integer"}}}, {"run_id", {{"type", {"integer", "null"}}}}, {"state", {{"type", "string"}}}}}})},
                                     {"400", problem_response("the body is not JSON or nests too deeply")},
                                     {"413", problem_response("the body is too large")},
                                     {"415", problem_response("Content-Type is not application/json")}},
                                    false, true)}};
    p["/jobs"]["get"] = {{"summary", "jobs, newest first"}, {"operationId", "listJobs"}, {"parameters", paging()},
                         {"responses", common_errors({{"200", json_response("a page of jobs", {{"type", "object"}, {"properties", {{"jobs", {{"type", "array"}, {"items", ref("Job")}}}, {"total", {{"type", "integer"}}}}}})}}, false, false)}};
    p["/jobs/{id}"]["get"] = {{"summary", "one job with its progress"}, {"operationId", "getJob"}, {"parameters", json::array({id_param("job id")})},
                              {"responses", common_errors({{"200", json_response("the job", ref("Job"))}}, true, false)}};
    p["/jobs/{id}/cancel"]["post"] = {{"summary", "cancel a queued or running job (stops at the next step; stored events stay)"}, {"operationId", "cancelJob"},
                                      {"parameters", json::array({id_param("job id")})},
                                      {"responses", common_errors({{"200", json_response("the job, now cancelled (or already final)", ref("Job"))},
                                                                   {"202", json_response("the job, running until its next step boundary", ref("Job"))}},
                                                                  true, true)}};
    p["/runs"]["get"] = {{"summary", "run summaries, newest first"}, {"operationId", "listRuns"}, {"parameters", paging()},
                         {"responses", common_errors({{"200", json_response("a page of runs", {{"type", "object"}, {"properties", {{"runs", {{"type", "array"}, {"items", ref("Run")}}}, {"total", {{"type", "integer"}}}}}})}}, false, false)}};
    p["/runs/{id}"]["get"] = {{"summary", "run summary"}, {"operationId", "getRun"}, {"parameters", json::array({id_param("run id")})},
                              {"responses", common_errors({{"200", json_response("the run", ref("Run"))}}, true, false)}};
    p["/runs/{id}/curve"]["get"] = {{"summary", "the constitutive curve"}, {"operationId", "getRunCurve"}, {"parameters", json::array({id_param("run id")})},
                                    {"responses", common_errors({{"200", json_response("curve points", {{"type", "array"}, {"items", ref("CurvePoint")}})}}, true, false)}};
    json events_params = json::array({id_param("run id"),
                                      query_param("after", {{"type", "integer"}, {"minimum", 0}, {"default", 0}}, "events with seq > after"),
                                      query_param("limit", {{"type", "integer"}, {"minimum", 1}, {"maximum", 100000}, {"default", 1000}}, "events per page")});
    json events_page = {{"type", "object"}, {"required", {"events", "next_after", "total"}},
                        {"properties", {{"events", {{"type", "array"}, {"items", open_object("one break event (docs/model.md)")}}},
                                        {"next_after", {{"type", {"integer", "null"}}, {"description", "the `after` of the next page; null on the last"}}},
                                        {"total", {{"type", "integer"}}}}}};
    p["/runs/{id}/events"]["get"] = {{"summary", "break events, paged by seq"}, {"operationId", "listRunEvents"}, {"parameters", events_params},
                                     {"responses", common_errors({{"200", json_response("a page of break events", events_page)}}, true, false)}};
    json burst_params = json::array({id_param("run id"), tc_param(), rc_param(),
                                     query_param("link", {{"type", "number"}, {"exclusiveMinimum", 0}},
                                                 "linking length of each burst's `clusters` field (default none: null)"),
                                     phase_param(),
                                     query_param("min_size", {{"type", "integer"}, {"minimum", 1}, {"default", 1}}, "smallest size"),
                                     query_param("limit", {{"type", "integer"}, {"minimum", 1}}, "bursts per page (default all)"),
                                     query_param("offset", {{"type", "integer"}, {"minimum", 0}, {"default", 0}}, "bursts skipped"),
                                     query_param("format", {{"type", "string"}, {"enum", {"json", "csv"}}, {"default", "json"}},
                                                 "csv: the columns of `rockdem bursts --format csv`, total in X-Total-Count")});
    json bursts_page = {{"type", "object"},
                        {"required", {"run_id", "tc", "rc", "link", "phase", "min_size", "offset", "total", "bursts"}},
                        {"properties", {{"run_id", {{"type", "integer"}}}, {"tc", {{"type", "number"}}}, {"rc", {{"type", {"number", "null"}}}},
                                        {"link", {{"type", {"number", "null"}}}}, {"phase", {{"type", "string"}, {"enum", burst_phases({"all"})}}},
                                        {"min_size", {{"type", "integer"}}}, {"offset", {{"type", "integer"}}},
                                        {"total", {{"type", "integer"}, {"description", "bursts of the phase and min_size, over all pages"}}},
                                        {"bursts", {{"type", "array"}, {"items", ref("Burst")}}}}}};
    p["/runs/{id}/bursts"]["get"] = {{"summary", "the burst catalogue (a projection of the break events)"}, {"operationId", "getRunBursts"}, {"parameters", burst_params},
                                     {"responses", common_errors({{"200", json_response("a page of the catalogue", bursts_page)}}, true, false)}};
    p["/runs/{id}/stats"]["get"] = {{"summary", "distributions, fits and scaling relations (service/analysis/README.md)"}, {"operationId", "getRunStats"},
                                    {"parameters", json::array({id_param("run id"), tc_param(), rc_param(), phase_param(),
                                                                query_param("clamped", {{"type", "string"}, {"enum", words({analysis::ClampedBreaks::include, analysis::ClampedBreaks::exclude}, analysis::clamped_name)}, {"default", analysis::clamped_name(analysis::ClampedBreaks::include)}},
                                                                            "keep or drop the breaks of beams with an end in a clamped layer")})},
                                    {"responses", common_errors({{"200", json_response("the stats answer", ref("Stats"))}}, true, false)}};
    {
        auto num = [&](const char* name, const char* what) { return query_param(name, {{"type", "number"}}, what); };
        auto integer = [&](const char* name, int64_t min, const char* what) {
            return query_param(name, {{"type", "integer"}, {"minimum", min}}, what);
        };
        p["/runs/{id}/precursors"]["get"] = {
            {"summary", "b-values, Omori-Utsu sequences and the failure forecast of a run (service/analysis/README.md, `rockdem precursors`)"}, {"operationId", "getRunPrecursors"},
            {"parameters", json::array({id_param("run id"), tc_param(),
                                        num("magnitude_offset", "M0 in m = (2/3) log10 E + M0 (default 0)"),
                                        num("magnitude_bin", "magnitude bin (default 0.1)"),
                                        num("mc", "completeness magnitude (default: maximum curvature + mc_correction)"),
                                        num("mc_correction", "added to the maximum-curvature Mc (default 0.2)"),
                                        integer("b_window", 10, "bursts above Mc per b window (default: a quarter of the run's, within 20-100)"),
                                        integer("b_step", 1, "bursts between window starts (default: the window)"),
                                        integer("main_size", 1, "main events: size >= this"),
                                        num("main_magnitude", "main events: m >= this (default Mc + main_above_mc)"),
                                        num("main_above_mc", "default 1.5"),
                                        num("omori_window", "length of each sequence, time unit (default: the run's span / 20)"),
                                        integer("rate_window", 1, "intervals per inverse-rate point (default 20)"),
                                        integer("fit_points", 3, "inverse-rate points per forecast (default 10)"),
                                        query_param("axis", {{"type", "string"}, {"enum", {"strain", "time"}}}, "forecast axis (default strain with strains and a peak)"),
                                        num("failure", "the failure point on the axis (default the peak; imported: the largest burst)")})},
            {"responses", common_errors({{"200", json_response("the precursors answer", {{"type", "object"}})}}, true, false)}};
    }
    p["/runs/{id}/paraview"]["get"] = {{"summary", "the ParaView files of `rockdem export` (sample.vtu, beams.vtu, breaks_NNNN.vtu, breaks.pvd) as one tar"}, {"operationId", "getRunParaview"},
                                       {"parameters", json::array({id_param("run id"),
                                                                   query_param("frames", {{"type", "integer"}, {"minimum", 1}, {"maximum", 10000}, {"default", 20}},
                                                                               "break frames at evenly spaced strains")})},
                                       {"responses", common_errors({{"200", {{"description", "application/x-tar, one folder run-<id>-paraview"}}}}, true, false)}};
    p["/runs/import"]["post"] = {{"summary", "store an external event catalogue as a run"}, {"operationId", "importRun"},
                                 {"parameters", json::array({query_param("tc", {{"type", "number"}, {"exclusiveMinimum", 0}}, "correlation time, catalogue unit", true),
                                                             query_param("source", {{"type", "string"}, {"maxLength", 200}}, "the catalogue's name")})},
                                 {"requestBody", {{"required", true}, {"content", {{"text/csv", {{"schema", {{"type", "string"}, {"description", "header t,x,y,z,energy"}}}}}}}}},
                                 {"responses", common_errors({{"201", json_response("the run; Location: /runs/<id>", ref("Run"))}}, false, true)}};
    json ensemble_request = {{"type", "object"}, {"required", {"config", "seeds"}},
                             {"properties", {{"config", ref("RunConfig")},
                                             {"seeds", {{"oneOf", json::array({{{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 0}}}},
                                                                               {{"type", "string"}, {"description", "e.g. 1-10 or 1,3,5"}}})}}},
                                             {"executor", {{"type", "string"}, {"enum", {"local"}}, {"default", "local"}}}}}};
    p["/ensembles"]["post"] = {
        {"summary", "one run per seed of a configuration (without seed), each a job of this service's queue"}, {"operationId", "submitEnsemble"},
        {"parameters", json::array({idem})},
        {"requestBody", {{"required", true}, {"content", {{"application/json", {{"schema", ensemble_request}}}}}}},
        {"responses", common_errors({{"202", json_response("the ensemble with its members' jobs and runs; Location: /ensembles/<id>", open_object("the ensemble"))},
                                     {"400", problem_response("the body is not JSON")},
                                     {"415", problem_response("Content-Type is not application/json")}},
                                    false, true)}};
    p["/ensembles"]["get"] = {{"summary", "ensembles, newest first"}, {"operationId", "listEnsembles"}, {"parameters", paging()},
                              {"responses", common_errors({{"200", json_response("a page of ensembles", open_object("{ensembles, total}"))}}, false, false)}};
    p["/ensembles/{id}"]["get"] = {{"summary", "an ensemble: its members (seed, job, run, state)"}, {"operationId", "getEnsemble"},
                                   {"parameters", json::array({id_param("ensemble id")})},
                                   {"responses", common_errors({{"200", json_response("the ensemble", open_object("the ensemble and its members"))}}, true, false)}};
    p["/ensembles/{id}/stats"]["get"] = {{"summary", "statistics pooled over the finished members (as rockdem stats --run a,b,c), and the mean and sd of the members' exponents"}, {"operationId", "getEnsembleStats"},
                                         {"parameters", json::array({id_param("ensemble id"), tc_param(), phase_param()})},
                                         {"responses", common_errors({{"200", json_response("the pooled statistics", open_object("{ensemble, tc, runs, members, pooled, spread}"))},
                                                                      {"409", problem_response("no member has finished yet")}},
                                                                     true, false)}};
    p["/scaling"]["get"] = {
        {"summary", "finite-size scaling of the pre-peak burst sizes over runs of several particle counts N: tau and D of "
                    "Delta^tau p_N(Delta) = F(Delta/N^D), bootstrap over the runs of each N, and per N the power laws, the "
                    "paper's form, burst counts, post-peak shares, onset and peak (service/analysis/README.md)"},
        {"operationId", "getScaling"},
        {"parameters", json::array({query_param("runs", {{"type", "string"}}, "comma-separated run ids (simulated, at least two N)", true),
                                    tc_param(), rc_param(),
                                    query_param("bootstrap", {{"type", "integer"}, {"minimum", 0}, {"maximum", 200}, {"default", 50}}, "bootstrap replicates (at most 200: computed while the request waits)"),
                                    query_param("xmin", {{"type", "number"}, {"minimum", 1}, {"default", 2}}, "smallest size in the collapse")})},
        {"responses", common_errors({{"200", json_response("the scaling answer", open_object("service/analysis/README.md, the scaling answer"))}}, false, false)}};
    p["/healthz"]["get"] = {{"summary", "200 when the store is reachable"}, {"operationId", "getHealth"},
                            {"responses", {{"200", json_response("ok", open_object("the store's state"))}, {"503", problem_response("the store is not reachable")}}}};
    p["/openapi.json"]["get"] = {{"summary", "this document"}, {"operationId", "getOpenApi"}, {"responses", {{"200", json_response("OpenAPI 3.1", open_object("an OpenAPI 3.1 document"))}}}};
    return p;
}

/// What every operation has besides its own answers, so that a generated client knows them:
/// the token on the methods that change the store (http_server.cpp admits every other method
/// without one: reads stay open), and the answers of the HTTP layer under every route — a
/// malformed request (transport, request_head.cpp) and a failure inside the handler.
void add_common_parts(json& paths) {
    for (auto& [path, operations] : paths.items())
        for (auto& [method, op] : operations.items()) {
            op["security"] = method == "get" ? json::array() : json::array({{{"bearer", json::array()}}});
            auto& answers = op["responses"];
            if (!answers.contains("400")) answers["400"] = {{"$ref", "#/components/responses/MalformedRequest"}};
            answers["500"] = {{"$ref", "#/components/responses/InternalFailure"}};
        }
}

json shared_responses() {
    return {{"MalformedRequest", problem_response("a malformed request: request target, percent-escapes, headers or body framing "
                                                  "(errors name the part)")},
            {"InternalFailure", problem_response("the service failed to answer (detail names the failure); the server stays up")}};
}

}  // namespace

const nlohmann::json& openapi_document() {
    static const json doc = {
        {"openapi", "3.1.0"},
        {"info", {{"title", "rockdem"}, {"version", rockdem::version()},
                  {"description", "Bonded-particle DEM of a porous sandstone under uniaxial compression: jobs, runs, "
                                  "break events and their burst projections. Errors are application/problem+json."}}},
        {"servers", json::array({{{"url", "/"}, {"description", "the service that serves this document"}}})},
        {"components", {{"schemas", schemas()}, {"responses", shared_responses()},
                        {"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"},
                                                         {"description", "required on POST when the service runs with a token "
                                                                         "(--token-file, ROCKDEM_TOKEN, --token); reads need none"}}}}}}},
        {"paths", [] {
             json p = paths();
             add_common_parts(p);
             return p;
         }()}};
    return doc;
}

}  // namespace rockdem::jobs
