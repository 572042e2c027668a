// `rockdem run CONFIG.json [--db PATH]`: prepares (or reuses) the sample, runs the loading in
// the foreground with a progress bar on stderr, streams events into the store, prints the run id.
#include <csignal>
#include <iostream>

#include "cli_store.hpp"
#include "command.hpp"
#include "config_file.hpp"
#include "jobs/run_pipeline.hpp"
#include "progress_bar.hpp"

namespace rockdem::cli {
namespace {

CancelFlag g_cancel{false};

extern "C" void request_cancel(int) { g_cancel.store(true); }

int run_command(const Args& args) {
    if (args.positionals().size() != 1) throw UsageError("expects one CONFIG.json (see rockdem run --help)");
    LoadedConfig loaded = load_config_file(args.positionals()[0]);
    if (args.has("threads")) loaded.config.threads = static_cast<int>(args.get_int("threads", 0, 0, 256));
    const std::string db = db_path(args);

    // Ctrl-C or SIGTERM ends the run cleanly between two steps: stored events stay a prefix.
    std::signal(SIGINT, request_cancel);
    std::signal(SIGTERM, request_cancel);

    ProgressBar bar;
    jobs::RunHooks hooks;
    hooks.cancel = &g_cancel;
    hooks.on_progress = [&bar](const Progress& p) { bar.update(p); };
    jobs::RunOutcome out = jobs::execute_run(db, loaded.config, loaded.canonical_json, hooks);
    bar.finish();

    std::cerr << "sample " << out.sample_id << (out.sample_reused ? " reused from the store" : " prepared and stored")
              << "\n";
    if (out.run_id == 0) {
        std::cerr << "cancelled before the run began\n";
        return kRuntimeFailure;
    }
    const auto& r = out.loading;
    if (out.status == store::RunStatus::succeeded)
    {
        std::cerr << "run " << out.run_id << " succeeded: " << r.steps << " steps, " << r.breaks << " breaks, peak stress "
                  << r.peak_stress << " at strain " << r.peak_strain << ", first break at strain "
                  << r.first_break_strain << ", " << r.wall_seconds << " s (" << r.stop_reason << ")\n";
        std::cerr << "time: dt " << r.dt << " tau0, strain per step " << r.strain_per_step << ", t_c " << r.tc_steps
                  << " steps\n";
    }
    else
        std::cerr << "run " << out.run_id << " " << store::name(out.status) << ": " << out.reason << "\n";
    std::cout << out.run_id << "\n";
    return out.status == store::RunStatus::succeeded ? kOk : kRuntimeFailure;
}

ROCKDEM_COMMAND(Command{
    "run",
    "prepare (or reuse) a sample and compress it to failure, streaming events into the store",
    "usage: rockdem run CONFIG.json [--db PATH] [--threads N]\n\n"
    "Reads a run configuration (docs/model.md; every field optional; {\"preset\": \"kun2014\"}\n"
    "is the paper's set-up in physical time), reuses the stored\n"
    "sample with the same seed and sample configuration or prepares one, and runs the loading\n"
    "in the foreground with a progress bar on stderr. Break events, curve points and the run\n"
    "summary go into the SQLite store; the run id is printed on stdout. Ctrl-C cancels between\n"
    "two steps and keeps the events already stored.",
    {{"db", true, "SQLite store (default rockdem.sqlite)"},
     {"threads", true, "engine threads (default: the configuration's, 0 = all cores)"}},
    1,
    run_command});

}  // namespace
}  // namespace rockdem::cli
