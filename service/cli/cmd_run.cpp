// `rockdem run CONFIG.json [--db PATH]`: prepares (or reuses) the sample, runs the loading in
// the foreground with a progress bar on stderr, streams events into the store, prints the run id.
// `rockdem run --resume ID` continues an interrupted run from its last checkpoint.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "cli_store.hpp"
#include "command.hpp"
#include "config_file.hpp"
#include "jobs/run_pipeline.hpp"
#include "progress_bar.hpp"
#include "store/store.hpp"

namespace rockdem::cli {
namespace {

CancelFlag g_cancel{false};
std::atomic<bool> g_stop{false};

// Ctrl-C or SIGTERM: during the loading a checkpoint is written at the next step boundary and
// the run ends 'interrupted' (resumable). Before the loading's first step (sample preparation,
// time scale) there is nothing to resume: a runtime failure (exit 1, docs/model.md §14), or the
// code --stop-exit names, which an ensemble task sets so that it can tell "run it again" (what a
// preempted Slurm task does after its requeue) from a failure.
extern "C" void request_stop(int) {
    g_stop.store(true);
    g_cancel.store(true);
}

bool has_checkpoint(const std::string& db, int64_t run_id) {
    auto run = store::Store::open_readonly(db).get_run(run_id);
    return run && run->checkpoint && run->checkpoint->path;
}

jobs::RunOutcome resume(const Args& args, const std::string& db, jobs::RunHooks& hooks) {
    if (!args.positionals().empty()) throw UsageError("--resume takes a run id, not a configuration file");
    if (args.has("threads")) throw UsageError("--threads cannot be combined with --resume: the run keeps its threads");
    const long long run_id = args.get_int("resume", 0, 1, (1LL << 62));
    if (!std::filesystem::exists(db)) throw UsageError("no store at '" + db + "'");
    try {
        return jobs::resume_run(db, run_id, hooks);
    } catch (const jobs::ResumeRefused& e) {
        throw UsageError(e.what());
    }
}

int run_command(const Args& args) {
    const std::string db = db_path(args);
    const int stopped_exit = static_cast<int>(args.get_int("stop-exit", kRuntimeFailure, 1, 255));
    if (stopped_exit == kUsage) throw UsageError("--stop-exit 2 is the code of a usage error: choose 1 or 3-255");
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);

    ProgressBar bar;
    jobs::RunHooks hooks;
    hooks.cancel = &g_cancel;
    hooks.stopping = &g_stop;
    hooks.on_progress = [&bar](const Progress& p) { bar.update(p); };
    jobs::RunOutcome out;
    if (args.has("resume")) {
        out = resume(args, db, hooks);
    } else {
        if (args.positionals().size() != 1) throw UsageError("expects one CONFIG.json (see rockdem run --help)");
        LoadedConfig loaded = load_config_file(args.positionals()[0]);
        if (args.has("threads")) loaded.config.threads = static_cast<int>(args.get_int("threads", 0, 0, 256));
        out = jobs::execute_run(db, loaded.config, loaded.canonical_json, hooks);
    }
    bar.finish();

    if (out.run_id == 0) {
        // Only a stop request cancels here; the half-prepared sample was not stored.
        std::cerr << "stopped while preparing the sample: nothing of the run was stored; run the configuration "
                     "again\n";
        return stopped_exit;
    }
    if (!args.has("resume"))
        std::cerr << "sample " << out.sample_id
                  << (out.sample_reused ? " reused from the store" : " prepared and stored") << "\n";
    const auto& r = out.loading;
    if (out.status == store::RunStatus::succeeded)
    {
        std::cerr << "run " << out.run_id << " succeeded: " << r.steps << " steps, " << r.breaks << " breaks, peak stress "
                  << r.peak_stress << " at strain " << r.peak_strain << ", first break at strain "
                  << r.first_break_strain << ", " << r.wall_seconds << " s (" << r.stop_reason << ")\n";
        const TimeScale& t = r.time_scale;
        std::cerr << "time: dt " << t.dt << " tau0, strain per step " << t.strain_per_step << ", t_c " << t.tc_steps
                  << " steps\n";
        std::cerr << "state hash " << std::hex << r.state_hash << std::dec << "\n";
    }
    else if (out.status == store::RunStatus::interrupted && out.reason.find("--resume") != std::string::npos)
        std::cerr << "run " << out.run_id << " interrupted with a checkpoint; resume it with: rockdem run --resume "
                  << out.run_id << " --db " << db << "\n";
    else
        std::cerr << "run " << out.run_id << " " << store::name(out.status) << ": " << out.reason << "\n";
    std::cout << out.run_id << "\n";
    if (out.status == store::RunStatus::interrupted && !has_checkpoint(db, out.run_id)) {
        // Stopped before the loading's first step: no checkpoint, no events; a new run of the
        // configuration reuses the stored sample.
        std::cerr << "nothing to resume: run the configuration again\n";
        return stopped_exit;
    }
    return out.status == store::RunStatus::succeeded ? kOk : kRuntimeFailure;
}

ROCKDEM_COMMAND(Command{
    "run",
    "prepare (or reuse) a sample and compress it to failure, streaming events into the store",
    "usage: rockdem run CONFIG.json [--db PATH] [--threads N] [--stop-exit CODE]\n"
    "       rockdem run --resume RUN_ID [--db PATH] [--stop-exit CODE]\n\n"
    "Reads a run configuration (docs/model.md §13; every field optional). Without a preset it is\n"
    "the paper's experiment as rockdem reproduces it (preset kun2014: physical time, adiabatic\n"
    "driving, stopped at 0.3 sigma_c); {\"preset\": \"literal\"} reads the paper's numerics\n"
    "literally (dt 0.1, 1.8e-7 strain per step, t_c 25 steps). It reuses the stored\n"
    "sample with the same seed and sample configuration or prepares one, and runs the loading\n"
    "in the foreground with a progress bar on stderr. Break events, curve points and the run\n"
    "summary go into the SQLite store; the run id is printed on stdout.\n\n"
    "The loading writes a checkpoint of its whole state every checkpoint.every_seconds (default\n"
    "300 s) or checkpoint.every_steps, into <db>.checkpoints/. Ctrl-C or SIGTERM during the\n"
    "loading writes one at the next step, marks the run interrupted and exits 1; before the\n"
    "loading (sample preparation) nothing resumable exists yet: it stops and exits 1, or CODE of\n"
    "--stop-exit (ensemble tasks use 75 to be requeued), and running the configuration again\n"
    "reuses a stored sample. --resume RUN_ID continues an interrupted\n"
    "run from its last checkpoint (also after a kill or crash) to the same events and state as an\n"
    "uninterrupted run; a missing, corrupted or mismatched checkpoint exits 2 and changes nothing.",
    {{"db", true, "SQLite store (default rockdem.sqlite)"},
     {"resume", true, "continue the interrupted run RUN_ID from its last checkpoint"},
     {"threads", true, "engine threads (default: the configuration's, 0 = all cores)"},
     {"stop-exit", true, "exit code (1 or 3-255, default 1) when a stop request ends the run before anything resumable is stored"}},
    1,
    run_command});

}  // namespace
}  // namespace rockdem::cli
