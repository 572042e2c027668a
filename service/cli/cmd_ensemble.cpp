// `rockdem ensemble CONFIG --seeds 1-10 [--executor local|slurm]` and its subcommands
// (status, collect, stats, show, list, task): one configuration run once per seed, by the
// store's job queue or as one Slurm array job (jobs/ensemble.hpp, jobs/slurm_executor.hpp).
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <limits>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string_view>
#include <thread>

#include "projection/run_projection.hpp"
#include "cli_store.hpp"
#include "command.hpp"
#include "config/run_config.hpp"
#include "jobs/ensemble.hpp"
#include "jobs/job_queue.hpp"
#include "jobs/slurm_executor.hpp"

namespace rockdem::cli {
namespace {

namespace fs = std::filesystem;

CancelFlag g_stop{false};
extern "C" void ensemble_request_stop(int) { g_stop.store(true); }

fs::path own_binary() {
    std::error_code ec;
    auto p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot tell where this rockdem binary is: " + ec.message());
    return p;
}

int64_t ensemble_id_arg(const Args& args) {
    if (args.positionals().size() != 2) throw UsageError("expects an ensemble id (see rockdem ensemble --help)");
    const std::string& t = args.positionals()[1];
    if (t.empty() || t.size() > 18 || t.find_first_not_of("0123456789") != std::string::npos || std::stoll(t) < 1)
        throw UsageError("'" + t + "' is not an ensemble id (a positive integer)");
    return std::stoll(t);
}

store::EnsembleRecord require_ensemble(const store::Store& s, int64_t id) {
    auto e = s.get_ensemble(id);
    if (!e) throw UsageError("no ensemble with id " + std::to_string(id) + " in " + s.path().string());
    return *e;
}

std::string format_arg(const Args& args) {
    const std::string f = args.get_or("format", "text");
    if (f != "text" && f != "json") throw UsageError("--format: '" + f + "' is not text or json");
    return f;
}

nlohmann::json read_config_json(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw UsageError("cannot read configuration file '" + path + "'");
    std::stringstream text;
    text << in.rdbuf();
    try {
        return nlohmann::json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
        throw UsageError(path + ": not JSON: " + e.what());
    }
}

/// The command-line Slurm options (`--cpus-per-task`, ...) as the configuration's `slurm` object
/// spells them, so that one reader (jobs::parse_slurm_options) checks both.
struct SlurmFlag {
    const char* option;
    const char* key;
};
constexpr SlurmFlag kSlurmFlags[] = {{"partition", "partition"}, {"account", "account"},   {"time", "time"},
                                     {"qos", "qos"},             {"mem", "mem"},           {"work-dir", "work_dir"},
                                     {"rockdem", "rockdem"},     {"cpus-per-task", "cpus_per_task"},
                                     {"signal-seconds", "signal_seconds"}, {"sbatch-args", "sbatch_args"}};

/// Merges the flags into config["slurm"]: the flags win, and `--sbatch-args` adds its flags after
/// the configuration's (sbatch takes the last of a repeated flag).
void merge_slurm_flags(const Args& args, nlohmann::json& config) {
    if (!config.is_object()) return;
    for (const SlurmFlag& f : kSlurmFlags) {
        const auto v = args.get(f.option);
        if (!v) continue;
        nlohmann::json value = *v;
        if (std::string_view(f.key) == "sbatch_args") {
            const nlohmann::json* given = config.contains("slurm") && config["slurm"].is_object() &&
                                                  config["slurm"].contains("sbatch_args")
                                              ? &config["slurm"]["sbatch_args"]
                                              : nullptr;
            value = given && given->is_array() ? *given : nlohmann::json::array();
            std::istringstream words(*v);
            for (std::string w; words >> w;) value.push_back(w);
        } else if (std::string_view(f.key) == "cpus_per_task" || std::string_view(f.key) == "signal_seconds") {
            // A number when it reads as one; anything else goes on as text and is refused by name.
            const auto number = nlohmann::json::parse(*v, nullptr, false);
            if (number.is_number()) value = number;
        }
        if (!config.contains("slurm") || !config["slurm"].is_object()) config["slurm"] = nlohmann::json::object();
        config["slurm"][f.key] = std::move(value);
    }
}

/// "slurm.cpus_per_task" → "slurm.cpus_per_task (--cpus-per-task)" when the flag was given.
std::string field_with_flag(const Args& args, const std::string& field) {
    for (const SlurmFlag& f : kSlurmFlags)
        if (field == std::string("slurm.") + f.key && args.has(f.option)) return field + " (--" + f.option + ")";
    return field;
}

void print_members(const nlohmann::json& e) {
    std::cerr << "ensemble " << e["id"] << " (" << e["executor"].get<std::string>() << "), " << e["members"].size()
              << " members:\n";
    for (const auto& m : e["members"]) {
        std::cerr << "  #" << m["index"] << " seed " << m["seed"] << ": " << m["state"].get<std::string>();
        if (!m["job_id"].is_null()) std::cerr << ", job " << m["job_id"];
        if (!m["run_id"].is_null()) std::cerr << ", run " << m["run_id"];
        std::cerr << "\n";
    }
}

/// Works the store's queue in this process until every member's job has ended.
int wait_for_local(const std::string& db, int64_t id, int workers) {
    std::signal(SIGINT, ensemble_request_stop);
    std::signal(SIGTERM, ensemble_request_stop);
    jobs::QueueOptions qo;
    qo.workers = workers;
    qo.idle_poll = std::chrono::milliseconds(200);
    jobs::JobQueue queue(db, qo);
    queue.start();
    auto store = store::Store::open(db);
    while (!g_stop.load()) {
        auto e = require_ensemble(store, id);
        bool done = true;
        for (const auto& m : e.members)
            done = done && m.job_state && *m.job_state != store::JobState::queued && *m.job_state != store::JobState::running;
        if (done) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    queue.stop();
    auto e = require_ensemble(store, id);
    print_members(jobs::ensemble_json(e));
    if (g_stop.load()) return kRuntimeFailure;
    for (const auto& m : e.members)
        if (m.job_state != store::JobState::succeeded) return kRuntimeFailure;
    return kOk;
}

int create(const Args& args) {
    if (args.positionals().size() != 1) throw UsageError("expects one CONFIG.json (see rockdem ensemble --help)");
    auto seeds_text = args.get("seeds");
    if (!seeds_text) throw UsageError("--seeds is required (e.g. --seeds 1-10)");
    std::vector<int64_t> seeds;
    try {
        seeds = jobs::parse_seeds(*seeds_text);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--seeds: ") + e.what());
    }
    const std::string executor_name = args.get_or("executor", store::name(store::Executor::local));
    store::Executor executor;
    try {
        executor = store::parse_executor(executor_name);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--executor: ") + e.what());
    }
    const std::string path = args.positionals()[0];
    jobs::EnsemblePlan plan;
    try {
        nlohmann::json config = read_config_json(path);
        merge_slurm_flags(args, config);
        plan = jobs::plan_ensemble(std::move(config), seeds, {});
    } catch (const config::ValidationError& e) {
        std::string msg = path + ": invalid configuration";
        for (const auto& f : e.errors)
            msg += "\n  " + (f.field.empty() ? std::string("(document)") : field_with_flag(args, f.field)) + ": " + f.message;
        throw UsageError(msg);
    } catch (const config::SyntaxError& e) {
        throw UsageError(path + ": " + e.what());
    }
    const std::string db = db_path(args);
    auto store = store::Store::open(db);

    if (executor == store::Executor::local) {
        if (args.has("work-dir") || args.has("partition") || args.has("account") || args.has("time"))
            throw UsageError("--work-dir, --partition, --account and --time are for --executor slurm");
        store::NewEnsemble e;
        e.config_json = plan.base_config.dump();
        e.tc = plan.tc;
        for (std::size_t k = 0; k < seeds.size(); ++k) e.members.push_back({seeds[k], plan.member_configs[k], {}});
        auto created = store.create_local_ensemble(e);
        const int64_t id = created.ensemble.id;
        print_members(jobs::ensemble_json(created.ensemble));
        std::cout << id << "\n" << std::flush;
        if (args.has("wait")) return wait_for_local(db, id, static_cast<int>(args.get_int("workers", 1, 1, 64)));
        std::cerr << "queued: `rockdem serve --db " << db << "` (or --wait) runs them\n";
        return kOk;
    }

    if (args.has("wait")) throw UsageError("--wait is for --executor local; follow a Slurm ensemble with rockdem ensemble status");
    fs::path work = plan.slurm.work_dir
                        ? fs::path(*plan.slurm.work_dir)
                        : fs::absolute(db).parent_path() /
                              ("rockdem-ensemble-" + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(
                                                                        std::chrono::system_clock::now().time_since_epoch())
                                                                        .count()) +
                               "-" + std::to_string(getpid()));
    const fs::path binary = plan.slurm.rockdem ? fs::path(*plan.slurm.rockdem) : own_binary();
    int64_t id = 0;
    try {
        id = jobs::submit_slurm_ensemble(store, plan, work, binary);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    auto e = require_ensemble(store, id);
    std::cerr << "submitted array job " << e.slurm_job_id.value_or("?") << " (" << e.members.size()
              << " tasks); work directory " << e.work_dir.value_or("?") << "\n";
    std::cout << id << "\n";
    return kOk;
}

void print_status_text(const nlohmann::json& s) {
    std::cout << "ensemble " << s["id"] << " (" << s["executor"].get<std::string>() << ")";
    if (s.contains("slurm_job_id") && !s["slurm_job_id"].is_null())
        std::cout << ", array job " << s["slurm_job_id"].get<std::string>();
    std::cout << "\n";
    std::cout << std::left << std::setw(6) << "task" << std::setw(10) << "seed" << std::setw(14) << "state"
              << std::setw(12) << "slurm" << std::setw(10) << "restarts" << std::setw(22) << "member run" << "run\n";
    for (const auto& m : s["members"]) {
        auto str = [](const nlohmann::json& v) { return v.is_null() ? std::string("-") : v.is_string() ? v.get<std::string>() : v.dump(); };
        std::string member_run = "-";
        if (m.contains("member_store") && m["member_store"].is_object() && m["member_store"].contains("status"))
            member_run = m["member_store"]["status"].get<std::string>() + " @" + m["member_store"]["steps"].dump();
        const nlohmann::json slurm = m.contains("slurm") ? m["slurm"] : nlohmann::json::object();
        std::cout << std::setw(6) << str(m["index"]) << std::setw(10) << str(m["seed"]) << std::setw(14)
                  << str(m["state"]) << std::setw(12) << str(slurm.value("state", nlohmann::json()))
                  << std::setw(10) << str(slurm.value("restarts", nlohmann::json())) << std::setw(22) << member_run
                  << str(m["run_id"]) << "\n";
    }
}

int status(const Args& args) {
    const auto fmt = format_arg(args);
    auto store = open_existing_store(args);
    auto e = require_ensemble(store, ensemble_id_arg(args));
    nlohmann::json out = e.executor == store::Executor::slurm ? jobs::slurm_status(store, e) : jobs::ensemble_json(e);
    if (fmt == "json") std::cout << out.dump() << "\n";
    else print_status_text(out);
    return kOk;
}

int collect(const Args& args) {
    const auto fmt = format_arg(args);
    auto store = open_existing_store(args);
    auto e = require_ensemble(store, ensemble_id_arg(args));
    if (e.executor != store::Executor::slurm)
        throw UsageError("ensemble " + std::to_string(e.id) + " ran in this store's queue: there is nothing to collect");
    auto out = jobs::collect_members(store, e);
    if (fmt == "json") {
        std::cout << out.dump() << "\n";
    } else {
        for (const auto& m : out["members"]) {
            std::cout << "#" << m["index"] << " seed " << m["seed"] << ": ";
            if (!m["collected"].get<bool>()) std::cout << "not collected (" << m["note"].get<std::string>() << ")\n";
            else
                std::cout << (m["already"].get<bool>() ? "already collected as run " : "collected as run ") << m["run_id"]
                          << " (" << m["events"] << " events, " << m["curve_points"] << " curve points, hash "
                          << m["content_hash"].get<std::string>() << ")\n";
        }
        std::cout << out["collected"] << " of " << e.members.size() << " members in the store, " << out["copied"]
                  << " copied now\n";
    }
    return kOk;
}

int stats(const Args& args) {
    auto store = open_existing_store(args);
    auto e = require_ensemble(store, ensemble_id_arg(args));
    std::optional<double> tc = optional_tc(args);
    analysis::StatsOptions opt;
    opt.bootstrap = static_cast<int>(args.get_int("bootstrap", opt.bootstrap, 0, 100000));
    opt.seed = static_cast<uint64_t>(args.get_int("seed", 1, 0, std::numeric_limits<int64_t>::max()));
    if (auto p = args.get("phase")) {
        if (*p != "all" && *p != "pre" && *p != "post") throw UsageError("--phase: '" + *p + "' is not all, pre or post");
        opt.phases = {*p};
    }
    try {
        std::cout << jobs::ensemble_stats(store, e, tc, opt).dump() << "\n";
    } catch (const std::invalid_argument& ex) {
        throw UsageError(ex.what());
    }
    return kOk;
}

int show(const Args& args) {
    auto store = open_existing_store(args);
    auto e = require_ensemble(store, ensemble_id_arg(args));
    std::cout << jobs::ensemble_json(e).dump() << "\n";
    return kOk;
}

int list(const Args& args) {
    if (args.positionals().size() != 1) throw UsageError("list takes no argument");
    auto store = open_existing_store(args);
    for (const auto& e : store.list_ensembles({1000, 0})) {
        auto j = jobs::ensemble_json(e);
        std::cout << e.id << "\t" << store::name(e.executor) << "\t" << e.members.size() << " members\t" << j["states"].dump()
                  << "\n";
    }
    return kOk;
}

/// One array task: the member's run, or its resumption after a requeue. Replaces this process
/// with `rockdem run`, so Slurm's signals reach the run itself.
int task(const Args& args) {
    if (args.positionals().size() != 3) throw UsageError("task expects MANIFEST INDEX");
    const std::string& idx = args.positionals()[2];
    if (idx.empty() || idx.size() > 9 || idx.find_first_not_of("0123456789") != std::string::npos)
        throw UsageError("task: '" + idx + "' is not a task index");
    jobs::TaskMember member;
    try {
        member = jobs::read_task_member(args.positionals()[1], std::stoll(idx));
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    if (args.has("check")) {
        // How the task's `rockdem run --stop-exit 75` ended: 75 means a stop request
        // (preemption, the time limit's signal) came before anything resumable was stored.
        const bool stopped_early = args.has("step-exit") && args.get_int("step-exit", 0, 0, 255) == kStoppedBeforeCheckpoint;
        auto run = jobs::last_member_run(member.store);
        if (!run) {
            std::cerr << "member " << member.index << ": no run in " << member.store
                      << (stopped_early ? " (stopped while preparing the sample)" : "") << "\n";
            return stopped_early ? jobs::kRequeueExitCode : kRuntimeFailure;
        }
        std::cerr << "member " << member.index << ": run " << run->id << " " << store::name(run->status) << "\n";
        if (run->status == store::RunStatus::succeeded) return kOk;
        // A stop before anything resumable was stored asks for a new attempt whatever an earlier
        // attempt's run says: the stopped one may have left no run of its own.
        if (stopped_early) return jobs::kRequeueExitCode;
        if (run->status == store::RunStatus::interrupted && run->checkpoint && run->checkpoint->path)
            return jobs::kRequeueExitCode;
        return kRuntimeFailure;
    }
    std::optional<store::RunRecord> last;
    if (fs::exists(member.store)) {
        // This task is the member store's only writer: opening it settles a run left by a
        // killed attempt (recovery marks it interrupted).
        auto s = store::Store::open(member.store);
        auto runs = s.list_runs({1, 0});
        if (!runs.empty()) last = runs.front();
    }
    if (last && last->status == store::RunStatus::succeeded) {
        std::cerr << "member " << member.index << " (seed " << member.seed << ") has finished: run " << last->id << "\n";
        return kOk;
    }
    const std::string self = own_binary().string();
    const std::string stop_exit = std::to_string(kStoppedBeforeCheckpoint);
    std::vector<std::string> argv = {self, "run", member.config.string(), "--db", member.store.string(),
                                     "--stop-exit", stop_exit};
    const bool resumable = last && last->status == store::RunStatus::interrupted && last->checkpoint && last->checkpoint->path;
    if (resumable) {
        // After a requeue: continue from the checkpoint, not from the start.
        argv = {self, "run", "--resume", std::to_string(last->id), "--db", member.store.string(), "--stop-exit", stop_exit};
    } else if (const char* cpus = std::getenv("SLURM_CPUS_PER_TASK")) {
        // Engine threads follow the allocation unless the configuration fixes them.
        auto cfg = read_config_json(member.config.string());
        if (cfg.value("threads", 0) == 0) argv.insert(argv.end(), {"--threads", cpus});
    }
    std::cerr << "member " << member.index << " (seed " << member.seed << "): " << (resumable ? "resume run " + std::to_string(last->id) + " from its checkpoint at step " +
                                                      std::to_string(last->checkpoint->step)
                                                : last ? "run again: run " + std::to_string(last->id) + " is " +
                                                             store::name(last->status) +
                                                             " without a checkpoint; the new run supersedes it"
                                                       : std::string("run"))
              << "\n";
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    execv(self.c_str(), c.data());
    throw std::runtime_error("cannot start " + self + ": " + std::strerror(errno));
}

int ensemble_command(const Args& args) {
    if (args.positionals().empty()) throw UsageError("expects CONFIG.json or a subcommand (see rockdem ensemble --help)");
    const std::string& first = args.positionals()[0];
    if (first == "status") return status(args);
    if (first == "collect") return collect(args);
    if (first == "stats") return stats(args);
    if (first == "show") return show(args);
    if (first == "list") return list(args);
    if (first == "task") return task(args);
    return create(args);
}

ROCKDEM_COMMAND(Command{
    "ensemble",
    "one configuration run once per seed: by the job queue or as a Slurm array; status, collect, stats",
    "usage: rockdem ensemble CONFIG.json --seeds 1-10 [--db PATH] [--executor local|slurm] [--wait]\n"
    "       rockdem ensemble status ID [--db PATH] [--format text|json]\n"
    "       rockdem ensemble collect ID [--db PATH] [--format text|json]\n"
    "       rockdem ensemble stats ID [--db PATH] [--tc T] [--phase all|pre|post] [--bootstrap N] [--seed S]\n"
    "       rockdem ensemble show ID | list [--db PATH]\n\n"
    "Creates one run per seed of CONFIG.json (a run configuration without `seed`; --seeds takes\n"
    "1-10, 1,3,5 or 1-3,7), each with its own prepared sample, and an ensemble that lists them;\n"
    "the ensemble id is printed on stdout.\n\n"
    "--executor local (default): the members are jobs of the store's queue, run by `rockdem\n"
    "serve` on the same store, or by this command itself with --wait [--workers N].\n"
    "--executor slurm: one `sbatch --array` job, one task per member; each task runs `rockdem run`\n"
    "into its own SQLite file in the work directory (shared storage), checkpoints on SIGTERM and\n"
    "is requeued. The Slurm options come from the configuration's `slurm` object (partition,\n"
    "account, time, qos, cpus_per_task, mem, sbatch_args, work_dir, rockdem, signal_seconds) or\n"
    "from the options below, which win. `status` shows the tasks' states from Slurm (squeue,\n"
    "sacct, scontrol) beside each member store's run; `collect` copies the finished members into\n"
    "this store under new run ids, verified by counts and a content hash (a second collect copies\n"
    "nothing). `stats` answers the statistics pooled over the members' runs (the same as\n"
    "rockdem stats --run a,b,c) and the spread of the members' own exponents (mean, sd).",
    {{"db", true, "store file (default rockdem.sqlite)"},
     {"seeds", true, "the members' seeds: 1-10, 1,3,5, 1-3,7"},
     {"executor", true, "local (default) or slurm"},
     {"wait", false, "local: run the queue here until every member has ended"},
     {"workers", true, "local with --wait: simultaneous members (default 1)"},
     {"work-dir", true, "slurm: directory for the member stores, scripts and logs (shared storage)"},
     {"partition", true, "slurm: sbatch --partition"},
     {"account", true, "slurm: sbatch --account"},
     {"time", true, "slurm: sbatch --time (per task)"},
     {"qos", true, "slurm: sbatch --qos"},
     {"mem", true, "slurm: sbatch --mem"},
     {"cpus-per-task", true, "slurm: sbatch --cpus-per-task (default 1)"},
     {"sbatch-args", true, "slurm: further sbatch flags, separated by spaces"},
     {"signal-seconds", true, "slurm: SIGTERM this long before the time limit (default 120)"},
     {"rockdem", true, "slurm: the rockdem binary the tasks run (default: this one)"},
     {"format", true, "status and collect: text (default) or json"},
     {"tc", true, "stats: correlation time (default: each run's)"},
     {"phase", true, "stats: all, pre or post (default: all three)"},
     {"bootstrap", true, "stats: bootstrap replicates of the pooled fits (default 100)"},
     {"seed", true, "stats: seed of the bootstrap (default 1)"},
     {"check", false, "task: say whether the member finished (0), wants a requeue (75) or failed (1)"},
     {"step-exit", true, "task --check: the exit code of the task's run (75: stopped before its first checkpoint)"}},
    3,
    ensemble_command});

}  // namespace
}  // namespace rockdem::cli
