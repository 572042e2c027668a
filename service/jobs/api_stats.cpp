// GET /runs/<id>/stats: the analysis library's stats answer for one run and one phase;
// query clamped=exclude drops the clamp-adjacent breaks first (docs/model.md §6.3a).
#include <limits>

#include "analysis/run_projection.hpp"
#include "jobs/api.hpp"

namespace rockdem::jobs {

Reply Api::run_stats(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "phase", "clamped"});
    auto tc_arg = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    auto phase = q.choice("phase", "all", {"pre", "post", "all"});
    auto clamped = q.choice("clamped", "include", {"include", "exclude"});
    q.finish();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    double tc = tc_arg.value_or(run.tc);
    analysis::StatsOptions options;
    options.phases = {phase};
    options.clamped = analysis::parse_clamped(clamped);
    const int64_t ids[] = {run.id};
    Reply r;
    r.body = analysis::run_stats(*reader, ids, tc, options);  // read-only: computes, never stores
    return r;
}

}  // namespace rockdem::jobs
