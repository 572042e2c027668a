// `rockdem bursts --run ID [--db PATH] [--tc T] [--rc R] [--link L] [--format json|csv]`: the
// burst catalogue of a run (the burst fields of docs/model.md), from the store's cache or rebuilt for a tc
// it does not hold; --rc links the breaks in space too (never cached), --link sets the linking
// length of the clusters field.
#include <filesystem>
#include <iostream>

#include "analysis/burst_io.hpp"
#include "projection/run_projection.hpp"
#include "cli_store.hpp"
#include "command.hpp"

namespace rockdem::cli {
namespace {

int run_bursts(const Args& args) {
    const int64_t run_id = required_run_id(args);
    const auto tc = optional_tc(args);
    analysis::BurstOptions options;
    options.rc = optional_length(args, "rc", "the spatial linking length");
    options.link = optional_length(args, "link", "the linking length of the clusters field");
    options.shapes = true;
    const std::string format = args.get_or("format", "json");
    if (format != "json" && format != "csv") throw UsageError("--format: '" + format + "' is not json or csv");
    auto store = open_existing_store(args);
    analysis::RunBursts rb;
    try {
        rb = projection::run_bursts(store, run_id, tc, analysis::ClampedBreaks::include, options);
    } catch (const projection::UnknownRun& e) {
        throw UsageError(std::string(e.what()) + " in " + store.path().string());
    }
    if (format == "csv") analysis::write_bursts_csv(std::cout, rb.bursts);
    else std::cout << analysis::bursts_to_json(rb.bursts).dump() << "\n";
    return kOk;
}

ROCKDEM_COMMAND({"bursts",
                 "the burst catalogue of a run (JSON or CSV)",
                 "usage: rockdem bursts --run ID [--db PATH] [--tc T] [--rc R] [--link L] [--format json|csv]\n\n"
                 "Prints the bursts of run ID: maximal sequences of break events with consecutive times\n"
                 "closer than tc (strictly). With --rc R two breaks are linked only when they are closer\n"
                 "than tc in time and R in space, and a burst is a connected group of linked breaks\n"
                 "(docs/model.md 7.2). Fields: index, first_t, last_t, size, energy, duration,\n"
                 "wait_before, wait_after, x, y, z, strain, phase, rg (radius of gyration), clusters\n"
                 "(single-linkage clusters of the breaks at --link L; null without it) (null / empty\n"
                 "when not defined). Without --tc the run's own tc is used. Temporal bursts are cached\n"
                 "in the store per (run, tc).",
                 {{"run", true, "run id"},
                  {"db", true, "store file (default rockdem.sqlite)"},
                  {"tc", true, "correlation time, in the run's time unit (default: the run's tc)"},
                  {"rc", true, "spatial linking length, in the run's length unit (default: none, temporal bursts)"},
                  {"link", true, "linking length of the clusters field (default: none, clusters null)"},
                  {"format", true, "json (default) or csv"}},
                 0,
                 run_bursts});

}  // namespace
}  // namespace rockdem::cli
