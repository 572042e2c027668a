// GET /runs/<id>/stats: the analysis library's stats answer for one run.
#include <limits>

#include "analysis/stats.hpp"
#include "jobs/api.hpp"
#include "jobs/problem.hpp"
#include "jobs/run_projection.hpp"

namespace rockdem::jobs {

Reply Api::run_stats(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "phase"});
    auto tc_arg = q.integer("tc", 0, 1, std::numeric_limits<int32_t>::max());
    auto phase = q.choice("phase", "all", {"pre", "post", "all"});
    q.finish();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    int64_t tc = tc_arg > 0 ? tc_arg : default_tc(run);
    analysis::RunBursts rb;
    rb.run_id = run.id;
    rb.bursts = jobs::run_bursts(*reader, &writer_, run, tc);
    rb.peak = run_peak(*reader, run);
    if (run.sample_id)
        if (auto s = reader->get_sample(*run.sample_id)) rb.geometry = analysis::SampleGeometry{s->diameter, s->height};
    analysis::StatsOptions options;
    options.phases = {phase};
    Reply r;
    r.body = analysis::compute_stats(std::span<const analysis::RunBursts>(&rb, 1), static_cast<double>(tc), options);
    return r;
}

}  // namespace rockdem::jobs
