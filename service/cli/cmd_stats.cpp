// `rockdem stats --run ID[,ID...] [--db PATH] [--tc T]`: the statistics of a run, or pooled
// over an ensemble of runs, as the JSON the HTTP endpoint serves (service/analysis/README.md),
// or with --format markdown the README's table of our exponents beside the paper's.
#include <iostream>
#include <limits>

#include "projection/run_projection.hpp"
#include "analysis/finite_size_scaling.hpp"
#include "analysis/stats_table.hpp"
#include "cli_store.hpp"
#include "command.hpp"

namespace rockdem::cli {
namespace {

// No --phase: every phase (all, pre, post); --phase X: only X, as GET /runs/ID/stats?phase=X.
std::vector<std::string> parse_phases(const Args& args) {
    auto text = args.get("phase");
    if (!text) return {"all", "pre", "post"};
    if (*text == "all" || *text == "pre" || *text == "post") return {*text};
    throw UsageError("--phase: '" + *text + "' is not all, pre or post");
}

// --scaling: the finite-size-scaling collapse over the runs (grouped by N) instead of the stats.
int run_scaling(const Args& args, store::Store& store, const std::vector<int64_t>& ids, std::optional<double> tc,
                const analysis::StatsOptions& opt, const std::string& format) {
    analysis::CollapseOptions so;
    so.bootstrap = opt.bootstrap;
    so.seed = opt.seed;
    so.xmin = args.get_double("scaling-xmin", so.xmin, 1, 1e9);
    if (args.has("phase")) throw UsageError("--phase: the scaling uses the pre-peak bursts; leave --phase out");
    if (args.has("clamped")) throw UsageError("--clamped: the scaling cuts the bursts of every break; leave --clamped out");
    nlohmann::json out;
    try {
        out = projection::run_scaling(store, ids, tc, opt.rc, so);
    } catch (const projection::UnknownRun& e) {
        throw UsageError(std::string(e.what()) + " in " + store.path().string());
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--run: ") + e.what());
    }
    if (format == "markdown") std::cout << analysis::scaling_markdown(out);
    else std::cout << out.dump() << "\n";
    return kOk;
}

int run_stats(const Args& args) {
    const auto ids = required_run_ids(args);
    const auto tc = optional_tc(args);
    analysis::StatsOptions opt;
    opt.bootstrap = static_cast<int>(args.get_int("bootstrap", opt.bootstrap, 0, 100000));
    opt.seed = static_cast<uint64_t>(args.get_int("seed", 1, 0, std::numeric_limits<int64_t>::max()));
    opt.phases = parse_phases(args);
    opt.rc = optional_length(args, "rc", "the spatial linking length of the bursts");
    const std::string format = args.get_or("format", "json");
    if (format != "json" && format != "markdown") throw UsageError("--format: '" + format + "' is not json or markdown");
    try {
        opt.clamped = analysis::parse_clamped(args.get_or("clamped", analysis::clamped_name(analysis::ClampedBreaks::include)));
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--") + e.what());
    }
    if (args.has("scaling-xmin") && !args.has("scaling")) throw UsageError("--scaling-xmin goes with --scaling");
    auto store = open_existing_store(args);
    if (args.has("scaling")) return run_scaling(args, store, ids, tc, opt, format);
    nlohmann::json out;
    try {
        out = projection::run_stats(store, ids, tc, opt);
    } catch (const projection::UnknownRun& e) {
        throw UsageError(std::string(e.what()) + " in " + store.path().string());
    }
    if (format == "markdown") std::cout << analysis::stats_markdown(out);
    else std::cout << out.dump() << "\n";
    return kOk;
}

ROCKDEM_COMMAND({"stats",
                 "distributions, fits and scaling relations of a run or an ensemble",
                 "usage: rockdem stats --run ID[,ID...] [--db PATH] [--tc T] [--rc R] [--phase all|pre|post]\n"
                 "                     [--bootstrap N] [--seed S] [--clamped include|exclude]\n"
                 "                     [--format json|markdown] [--scaling [--scaling-xmin X]]\n\n"
                 "Prints the statistics of the bursts of run ID as one JSON object (the same answer as\n"
                 "GET /runs/ID/stats): log-binned densities of size, energy, duration and waiting time,\n"
                 "maximum-likelihood fits of x^-a exp(-(x/x*)^c) above the KS-chosen xmin with bootstrap\n"
                 "errors, the pure and truncated power laws with likelihood-ratio tests, exponent vs\n"
                 "xmin, the scaling relations, consecutive-burst distances and C(r). With several runs\n"
                 "(e.g. --run 3,4,5, different seeds) the statistics are pooled and the bootstrap\n"
                 "resamples whole runs. Without --phase the answer holds the phases all, pre and post;\n"
                 "--phase X holds only X. --clamped exclude drops the breaks of beams with an end in a\n"
                 "clamped layer before the bursts are cut (docs/model.md 6.3a). --rc R links breaks in\n"
                 "space too (docs/model.md 7.2). --format markdown prints,\n"
                 "instead of the JSON, the table of our exponents beside the paper's (docs/model.md 8.1).\n"
                 "--scaling answers instead the finite-size-scaling collapse of runs of several particle\n"
                 "counts N (docs/model.md 8.6): tau and D of Delta^tau p_N(Delta) = F(Delta/N^D) with\n"
                 "bootstrap errors over the runs of each N, and per N the power laws, the paper's form,\n"
                 "burst counts, post-peak shares, onset and peak (markdown: a table).",
                 {{"run", true, "run id, or a comma-separated list of run ids to pool"},
                  {"db", true, "store file (default rockdem.sqlite)"},
                  {"tc", true, "correlation time (default: each run's tc)"},
                  {"rc", true, "spatial linking length of the bursts (default: none, temporal bursts)"},
                  {"phase", true, "all, pre or post: only that phase (default: all three)"},
                  {"bootstrap", true, "bootstrap replicates per fit (default 100; 0 = none)"},
                  {"seed", true, "seed of the bootstrap (default 1)"},
                  {"clamped", true, "include (default) or exclude the clamp-adjacent breaks"},
                  {"format", true, "json (default) or markdown (the exponents table)"},
                  {"scaling", false, "the finite-size-scaling collapse over the runs (several N)"},
                  {"scaling-xmin", true, "smallest size in the collapse (default 2)"}},
                 0,
                 run_stats});

}  // namespace
}  // namespace rockdem::cli
