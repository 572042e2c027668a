// `rockdem precursors --run ID[,ID...] [--db PATH]`: b-values, Omori–Utsu sequences and the
// failure forecast of a run or an ensemble (service/analysis/README.md, docs/model.md §8.7), as
// the JSON GET /runs/ID/precursors serves, or a text or Markdown summary.
#include <iostream>
#include <limits>

#include "projection/run_projection.hpp"
#include "cli_store.hpp"
#include "command.hpp"

namespace rockdem::cli {
namespace {

constexpr double kBig = std::numeric_limits<double>::max();

analysis::PrecursorOptions parse_options(const Args& args) {
    analysis::PrecursorOptions o;
    auto optional_double = [&](const char* name, double lo, double hi) -> std::optional<double> {
        if (!args.has(name)) return std::nullopt;
        return args.get_double(name, 0, lo, hi);
    };
    o.magnitude_offset = args.get_double("magnitude-offset", o.magnitude_offset, -100, 100);
    o.magnitude_bin = args.get_double("magnitude-bin", o.magnitude_bin, 1e-3, 2);
    o.mc_correction = args.get_double("mc-correction", o.mc_correction, -5, 5);
    o.mc = optional_double("mc", -100, 100);
    if (args.has("b-window")) o.b_window = args.get_int("b-window", 100, 10, 10'000'000);
    if (args.has("b-step")) o.b_step = args.get_int("b-step", 1, 1, 10'000'000);
    if (args.has("main-size")) o.main_size = args.get_int("main-size", 1, 1, std::numeric_limits<int64_t>::max());
    o.main_magnitude = optional_double("main-magnitude", -100, 100);
    if (o.main_size && o.main_magnitude) throw UsageError("--main-size: give --main-size or --main-magnitude, not both");
    o.main_above_mc = args.get_double("main-above-mc", o.main_above_mc, 0, 20);
    o.omori_window = optional_double("omori-window", std::numeric_limits<double>::min(), kBig);
    o.rate_window = args.get_int("rate-window", o.rate_window, 1, 1'000'000);
    o.fit_points = args.get_int("fit-points", o.fit_points, 3, 1'000'000);
    if (auto axis = args.get("axis")) {
        if (*axis != "strain" && *axis != "time") throw UsageError("--axis: '" + *axis + "' is not strain or time");
        o.axis = *axis;
    }
    o.failure = optional_double("failure", -kBig, kBig);
    return o;
}

int run_precursors(const Args& args) {
    const auto ids = required_run_ids(args);
    const auto tc = optional_tc(args);
    const auto options = parse_options(args);
    const std::string format = args.get_or("format", "json");
    if (format != "json" && format != "text" && format != "markdown")
        throw UsageError("--format: '" + format + "' is not text, json or markdown");
    auto store = open_existing_store(args);
    nlohmann::json out;
    try {
        out = projection::run_precursors(store, ids, tc, options);
    } catch (const projection::UnknownRun& e) {
        throw UsageError(std::string(e.what()) + " in " + store.path().string());
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--") + e.what());   // "option: reason" from the analysis
    }
    if (format == "text") std::cout << analysis::precursors_text(out);
    else if (format == "markdown") std::cout << analysis::precursors_markdown(out);
    else std::cout << out.dump() << "\n";
    return kOk;
}

ROCKDEM_COMMAND({"precursors",
                 "b-values, Omori sequences and the failure forecast of a run or an ensemble",
                 "usage: rockdem precursors --run ID[,ID...] [--db PATH] [--tc T] [--format text|json|markdown]\n"
                 "                          [--magnitude-offset M0] [--magnitude-bin DM] [--mc M | --mc-correction D]\n"
                 "                          [--b-window N] [--b-step K] [--main-size S | --main-magnitude M]\n"
                 "                          [--main-above-mc D] [--omori-window T] [--rate-window K] [--fit-points P]\n"
                 "                          [--axis strain|time] [--failure X]\n\n"
                 "The approach to failure from the bursts alone (docs/model.md 8.7), as the JSON of\n"
                 "GET /runs/ID/precursors: magnitudes m = (2/3) log10 E + M0, the completeness magnitude\n"
                 "(maximum curvature + D, with the goodness-of-fit check), the Aki-Utsu b (binning\n"
                 "correction, Shi-Bolt error) before and after the peak and in windows of N bursts along\n"
                 "the strain; the Omori-Utsu rate after and before the large bursts and before the peak,\n"
                 "stacked, with p, c and K by maximum likelihood; the failure forecast method (inverse\n"
                 "burst rate linear in strain or time, Voight's alpha = 2) replayed along each run, its\n"
                 "error against the lead time beside a naive parabola through the stress curve. Several\n"
                 "runs are pooled (b, Omori) and forecast one by one; each run's own b before and after the\n"
                 "peak, b against strain/peak strain, Omori p and forecast errors are given with their mean,\n"
                 "sd, median and range over the runs. Works on imported catalogues (time axis; failure at\n"
                 "the largest burst unless --failure X).",
                 {{"run", true, "run id, or a comma-separated list of run ids"},
                  {"db", true, "store file (default rockdem.sqlite)"},
                  {"tc", true, "correlation time of the bursts (default: each run's tc)"},
                  {"format", true, "json (default), text or markdown"},
                  {"magnitude-offset", true, "M0 in m = (2/3) log10 E + M0 (default 0)"},
                  {"magnitude-bin", true, "magnitude bin (default 0.1)"},
                  {"mc", true, "completeness magnitude (default: maximum curvature + the correction)"},
                  {"mc-correction", true, "added to the maximum-curvature Mc (default 0.2)"},
                  {"b-window", true, "bursts above Mc per b window (default: a quarter of a run's, within 20-100)"},
                  {"b-step", true, "bursts between window starts (default: the window, disjoint)"},
                  {"main-size", true, "main events of the Omori sequences: size >= S"},
                  {"main-magnitude", true, "main events: m >= M (default Mc + main-above-mc)"},
                  {"main-above-mc", true, "main events m >= Mc + D without --main-size/--main-magnitude (default 1.5)"},
                  {"omori-window", true, "length of each sequence, time unit (default: a run's span / 20)"},
                  {"rate-window", true, "intervals between bursts per inverse-rate point (default 20)"},
                  {"fit-points", true, "inverse-rate points per forecast (default 10)"},
                  {"axis", true, "strain (default with strains and a peak) or time"},
                  {"failure", true, "the failure point on the axis (default: the peak; imported: the largest burst)"}},
                 0,
                 run_precursors});

}  // namespace
}  // namespace rockdem::cli
