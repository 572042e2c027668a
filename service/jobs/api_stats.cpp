// GET /runs/<id>/stats and GET /scaling (the finite-size-scaling collapse over runs). /stats: the analysis library's stats answer for one run and one phase;
// query clamped=exclude drops the clamp-adjacent breaks first (docs/model.md §6.3a), rc links
// the bursts in space too (§7.2).
#include <algorithm>
#include <charconv>
#include <limits>
#include <vector>

#include "projection/run_projection.hpp"
#include "jobs/api.hpp"
#include "jobs/problem.hpp"

namespace rockdem::jobs {

Reply Api::run_stats(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "rc", "phase", "clamped"});
    auto tc_arg = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    auto rc = q.number("rc", 0, std::numeric_limits<double>::max(), true);
    auto phase = q.choice("phase", "all", {"pre", "post", "all"});
    using analysis::ClampedBreaks, analysis::clamped_name;
    auto clamped = q.choice("clamped", clamped_name(ClampedBreaks::include),
                            {clamped_name(ClampedBreaks::include), clamped_name(ClampedBreaks::exclude)});
    q.finish();
    auto permit = heavy_reads_.acquire();
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    double tc = tc_arg.value_or(run.tc);
    analysis::StatsOptions options;
    options.phases = {phase};
    options.clamped = analysis::parse_clamped(clamped);
    options.rc = rc;
    const int64_t ids[] = {run.id};
    Reply r;
    r.body = projection::run_stats(*reader, ids, tc, options);  // read-only: computes, never stores
    r.hold = std::move(permit);
    return r;
}

namespace {
// "1,2,3" → ids; an entry that is not a positive integer, or one listed twice, is an error
// naming `runs`.
std::vector<int64_t> parse_run_list(const std::string& text) {
    std::vector<int64_t> ids;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        int64_t id = 0;
        auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
        if (item.empty() || ec != std::errc() || end != item.data() + item.size() || id < 1)
            throw unprocessable("runs: '" + item + "' is not a run id", {{"runs", "'" + item + "' is not a positive integer"}});
        if (std::find(ids.begin(), ids.end(), id) != ids.end())
            throw unprocessable("runs: run " + item + " is listed twice", {{"runs", "run " + item + " is listed twice"}});
        ids.push_back(id);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return ids;
}
}  // namespace

Reply Api::scaling(const QueryParams& query) {
    Query q(query, {"runs", "tc", "rc", "bootstrap", "xmin"});
    q.require("runs", "a comma-separated list of run ids of at least two particle counts");
    auto runs_text = q.text("runs", "", 100000);
    auto tc = q.number("tc", 0, std::numeric_limits<double>::max(), true);
    auto rc = q.number("rc", 0, std::numeric_limits<double>::max(), true);
    // Fewer replicates than the CLI's default: the answer is computed while the request waits.
    const int bootstrap = static_cast<int>(q.integer("bootstrap", 50, 0, 200));
    auto xmin = q.number("xmin", 1, 1e9);
    q.finish();
    const auto ids = parse_run_list(runs_text);
    analysis::CollapseOptions options;
    options.bootstrap = bootstrap;
    if (xmin) options.xmin = *xmin;
    auto permit = heavy_reads_.acquire();
    auto reader = readers_.acquire();
    try {
        Reply r;
        r.body = projection::run_scaling(*reader, ids, tc, rc, options);  // read-only: computes, never stores
        r.hold = std::move(permit);
        return r;
    } catch (const projection::UnknownRun& e) {
        throw unprocessable(e.what(), {{"runs", e.what()}});
    } catch (const std::invalid_argument& e) {
        throw unprocessable(e.what(), {{"runs", e.what()}});
    }
}

}  // namespace rockdem::jobs

namespace rockdem::jobs {

// GET /runs/<id>/precursors: b-values, Omori sequences and the failure forecast of one run
// (the analysis library's precursors answer). Query names are the CLI's options with '_'.
Reply Api::run_precursors(const std::string& id, const QueryParams& query) {
    Query q(query, {"tc", "magnitude_offset", "magnitude_bin", "mc", "mc_correction", "b_window", "b_step", "main_size",
                    "main_magnitude", "main_above_mc", "omori_window", "rate_window", "fit_points", "axis", "failure"});
    constexpr double kBig = std::numeric_limits<double>::max();
    auto tc_arg = q.number("tc", 0, kBig, true);
    analysis::PrecursorOptions o;
    o.magnitude_offset = q.number("magnitude_offset", -100, 100).value_or(o.magnitude_offset);
    o.magnitude_bin = q.number("magnitude_bin", 0.001, 2).value_or(o.magnitude_bin);
    o.mc = q.number("mc", -100, 100);
    o.mc_correction = q.number("mc_correction", -5, 5).value_or(o.mc_correction);
    if (query.count("b_window")) o.b_window = q.integer("b_window", 100, 10, 10'000'000);
    if (query.count("b_step")) o.b_step = q.integer("b_step", 1, 1, 10'000'000);
    if (query.count("main_size")) o.main_size = q.integer("main_size", 1, 1, std::numeric_limits<int64_t>::max());
    o.main_magnitude = q.number("main_magnitude", -100, 100);
    o.main_above_mc = q.number("main_above_mc", 0, 20).value_or(o.main_above_mc);
    o.omori_window = q.number("omori_window", 0, kBig, true);
    o.rate_window = q.integer("rate_window", o.rate_window, 1, 1'000'000);
    o.fit_points = q.integer("fit_points", o.fit_points, 3, 1'000'000);
    if (query.count("axis")) o.axis = q.choice("axis", "strain", {"strain", "time"});
    o.failure = q.number("failure", -kBig, kBig);
    q.finish();
    auto permit = heavy_reads_.acquire();  // a statistics answer: one of the heavy reads at once
    auto reader = readers_.acquire();
    auto run = find_run(*reader, id);
    const int64_t ids[] = {run.id};
    try {
        Reply r;
        r.body = projection::run_precursors(*reader, ids, tc_arg.value_or(run.tc), o);  // read-only: computes, never stores
        r.hold = std::move(permit);
        return r;
    } catch (const std::invalid_argument& e) {
        // "option: reason" from the analysis; the field is the query name of the option.
        const std::string what = e.what();
        std::string field = what.substr(0, what.find(':'));
        std::replace(field.begin(), field.end(), '-', '_');
        throw unprocessable(what, {{field, what.substr(std::min(what.size(), field.size() + 2))}});
    }
}

}  // namespace rockdem::jobs
