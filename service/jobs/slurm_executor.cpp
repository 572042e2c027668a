#include "jobs/slurm_executor.hpp"

#include <fstream>
#include <map>
#include <sstream>

#include "jobs/subprocess.hpp"

namespace rockdem::jobs {

namespace fs = std::filesystem;

namespace {

/// A word for bash: single-quoted, with embedded quotes closed and reopened.
std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

void write_file(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".part";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw std::runtime_error("cannot write " + tmp.string());
        f << text;
        if (!f.flush()) throw std::runtime_error("cannot write " + tmp.string());
    }
    fs::rename(tmp, path);  // whole or absent: a task never reads half a file
}

std::string member_config_name(std::size_t k) { return "member-" + std::to_string(k) + ".json"; }
std::string member_store_name(std::size_t k, int64_t seed) {
    return "member-" + std::to_string(k) + "-seed-" + std::to_string(seed) + ".sqlite";
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    std::size_t k = 0;
    while (k < s.size() && s[k] == ' ') ++k;
    return s.substr(k);
}

}  // namespace

std::vector<std::string> sbatch_arguments(const SlurmOptions& o, const fs::path& script) {
    std::vector<std::string> a = {"sbatch", "--parsable"};
    if (o.partition) a.push_back("--partition=" + *o.partition);
    if (o.account) a.push_back("--account=" + *o.account);
    if (o.time_limit) a.push_back("--time=" + *o.time_limit);
    if (o.qos) a.push_back("--qos=" + *o.qos);
    if (o.memory) a.push_back("--mem=" + *o.memory);
    a.push_back("--cpus-per-task=" + std::to_string(o.cpus_per_task.value_or(1)));
    for (const auto& x : o.extra_args) a.push_back(x);
    a.push_back(script.string());
    return a;
}

std::string batch_script(const SlurmOptions& o, const fs::path& work, const fs::path& rockdem, std::size_t members) {
    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "# One member of a rockdem ensemble per array task (written by rockdem ensemble --executor slurm).\n"
      << "#SBATCH --job-name=rockdem-ensemble\n"
      << "#SBATCH --array=0-" << (members - 1) << "\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --requeue\n"
      << "#SBATCH --open-mode=append\n"
      << "#SBATCH --output=" << (work / "logs" / "task-%a.log").string() << "\n";
    if (o.signal_seconds > 0) s << "#SBATCH --signal=TERM@" << o.signal_seconds << "\n";
    s << "set -u\n"
      << "ROCKDEM=" << shell_quote(rockdem.string()) << "\n"
      << "MANIFEST=" << shell_quote((work / "ensemble.json").string()) << "\n"
      << "TASK=\"${SLURM_ARRAY_TASK_ID:?not an array task}\"\n"
      << "echo \"rockdem ensemble task $TASK on $(hostname) at $(date -u +%FT%TZ), restart ${SLURM_RESTART_COUNT:-0}\"\n"
      << "# The step checkpoints on SIGTERM; this shell only waits for it.\n"
      << "trap 'echo \"batch shell: SIGTERM\"' TERM\n"
      << "srun --ntasks=1 --cpus-per-task=\"${SLURM_CPUS_PER_TASK:-1}\" \"$ROCKDEM\" ensemble task \"$MANIFEST\" \"$TASK\"\n"
      << "step=$?\n"
      << "# A run stopped before its first checkpoint exits 75: nothing to resume, the requeued task runs it again.\n"
      << "\"$ROCKDEM\" ensemble task \"$MANIFEST\" \"$TASK\" --check --step-exit \"$step\"\n"
      << "rc=$?\n"
      << "if [ \"$rc\" -eq " << kRequeueExitCode << " ]; then\n"
      << "  echo \"interrupted with a checkpoint: requeued\"\n"
      << "  scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${TASK}\"\n"
      << "  exit 0\n"
      << "fi\n"
      << "exit \"$rc\"\n";
    return s.str();
}

int64_t submit_slurm_ensemble(store::Store& store, const EnsemblePlan& plan, const fs::path& work_in,
                              const fs::path& rockdem) {
    const fs::path work = fs::absolute(work_in).lexically_normal();
    if (fs::exists(work / "ensemble.json"))
        throw std::invalid_argument("the work directory " + work.string() + " already holds an ensemble (ensemble.json)");
    fs::create_directories(work / "logs");

    nlohmann::json manifest = {{"store", fs::absolute(store.path()).string()}, {"members", nlohmann::json::array()}};
    store::NewEnsemble e;
    e.config_json = plan.base_config.dump();
    e.tc = plan.tc;
    e.executor = store::Executor::slurm;
    e.work_dir = work.string();
    SlurmOptions options = plan.slurm;
    options.work_dir = work.string();
    options.rockdem = rockdem.string();
    e.slurm_options_json = to_json(options).dump();
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
        write_file(work / member_config_name(k), plan.member_configs[k] + "\n");
        const fs::path member_store = work / member_store_name(k, plan.seeds[k]);
        manifest["members"].push_back({{"index", k}, {"seed", plan.seeds[k]},
                                       {"config", (work / member_config_name(k)).string()},
                                       {"store", member_store.string()}});
        e.members.push_back({plan.seeds[k], plan.member_configs[k], member_store.string()});
    }
    write_file(work / "ensemble.json", manifest.dump(2) + "\n");
    const fs::path script = work / "ensemble.sbatch";
    write_file(script, batch_script(options, work, rockdem, plan.seeds.size()));
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);

    auto r = run_program(sbatch_arguments(options, script));
    if (r.exit_code != 0)
        throw SlurmError("sbatch failed (exit " + std::to_string(r.exit_code) + "): " + trim(r.err + r.out) +
                         "; the files are in " + work.string());
    std::string job = trim(r.out);
    if (auto semi = job.find(';'); semi != std::string::npos) job = job.substr(0, semi);  // "id;cluster"
    if (job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
        throw SlurmError("sbatch answered '" + trim(r.out) + "', not a job id");
    try {
        const int64_t id = store.create_slurm_ensemble(e);
        store.set_ensemble_slurm_job(id, job);
        manifest["ensemble"] = id;
        manifest["slurm_job_id"] = job;
        write_file(work / "ensemble.json", manifest.dump(2) + "\n");
        return id;
    } catch (...) {
        // Not recorded: the array must not run unseen.
        run_program({"scancel", job});
        throw;
    }
}

std::vector<TaskState> query_tasks(const std::string& job, std::size_t members) {
    std::vector<TaskState> tasks(members);
    for (std::size_t k = 0; k < members; ++k) tasks[k].index = static_cast<int64_t>(k);
    auto task_of = [&](const std::string& text) -> TaskState* {
        // "123_4" (a task), "123_[0-2]" (pending tasks not yet split off): only single tasks count here.
        auto us = text.find('_');
        if (us == std::string::npos || text.substr(0, us) != job) return nullptr;
        std::string idx = text.substr(us + 1);
        if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos) return nullptr;
        std::size_t k = std::stoul(idx);
        return k < members ? &tasks[k] : nullptr;
    };
    auto range_of = [&](const std::string& text, const std::string& state, const std::string& source) {
        // squeue -r lists each task; sacct may list "123_[1-2]" for tasks still pending.
        auto lb = text.find("_[");
        if (lb == std::string::npos || text.substr(0, lb) != job) return;
        std::string inner = text.substr(lb + 2);
        if (auto rb = inner.find(']'); rb != std::string::npos) inner = inner.substr(0, rb);
        if (auto pct = inner.find('%'); pct != std::string::npos) inner = inner.substr(0, pct);
        try {
            for (int64_t k : parse_seeds(inner))
                if (k >= 0 && static_cast<std::size_t>(k) < members && tasks[k].state.empty())
                    tasks[k].state = state, tasks[k].source = source;
        } catch (const std::invalid_argument&) {
        }
    };

    auto sq = run_program({"squeue", "-h", "-r", "-j", job, "-o", "%i|%T|%r"});
    if (sq.exit_code == 0) {
        std::istringstream lines(sq.out);
        for (std::string line; std::getline(lines, line);) {
            std::istringstream f(line);
            std::string id, state, reason;
            std::getline(f, id, '|');
            std::getline(f, state, '|');
            std::getline(f, reason);
            if (auto* t = task_of(trim(id))) t->state = trim(state), t->source = "squeue", t->reason = trim(reason);
            else range_of(trim(id), trim(state), "squeue");
        }
    }
    bool missing = false;
    for (const auto& t : tasks) missing = missing || t.state.empty();
    if (missing) {
        auto sa = run_program({"sacct", "-n", "-P", "-X", "-j", job, "-o", "JobID,State,ExitCode"});
        if (sa.exit_code == 0) {
            std::istringstream lines(sa.out);
            for (std::string line; std::getline(lines, line);) {
                std::istringstream f(line);
                std::string id, state;
                std::getline(f, id, '|');
                std::getline(f, state, '|');
                state = trim(state);
                if (auto sp = state.find(' '); sp != std::string::npos) state = state.substr(0, sp);  // "CANCELLED by 0"
                if (auto* t = task_of(trim(id))) {
                    if (t->state.empty()) t->state = state, t->source = "sacct";
                } else {
                    range_of(trim(id), state, "sacct");
                }
            }
        }
    }
    // scontrol knows every task the controller still holds (also without accounting), and
    // how often each was restarted.
    auto sc = run_program({"scontrol", "show", "job", "-o", job});
    if (sc.exit_code == 0) {
        std::istringstream lines(sc.out);
        for (std::string line; std::getline(lines, line);) {
            std::map<std::string, std::string> fields;
            std::istringstream words(line);
            for (std::string w; words >> w;)
                if (auto eq = w.find('='); eq != std::string::npos) fields.emplace(w.substr(0, eq), w.substr(eq + 1));
            if (fields["ArrayJobId"] != job) continue;
            const std::string& idx = fields["ArrayTaskId"];
            if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos) {
                range_of(job + "_[" + idx + "]", fields["JobState"], "scontrol");
                continue;
            }
            std::size_t k = std::stoul(idx);
            if (k >= members) continue;
            if (fields.count("Restarts")) tasks[k].restarts = std::stoll(fields["Restarts"]);
            if (tasks[k].state.empty()) tasks[k].state = fields["JobState"], tasks[k].source = "scontrol";
        }
    }
    return tasks;
}

std::optional<store::RunRecord> last_member_run(const fs::path& path) {
    if (!fs::exists(path)) return std::nullopt;
    auto s = store::Store::open_readonly(path);
    auto runs = s.list_runs({1, 0});
    if (runs.empty()) return std::nullopt;
    return runs.front();
}

nlohmann::json member_store_summary(const fs::path& path) {
    try {
        auto run = last_member_run(path);
        if (!run) return fs::exists(path) ? nlohmann::json{{"run", nullptr}} : nlohmann::json(nullptr);
        return {{"run", run->id}, {"status", store::name(run->status)}, {"steps", run->steps}, {"breaks", run->breaks},
                {"reason", run->reason ? nlohmann::json(*run->reason) : nlohmann::json(nullptr)}};
    } catch (const std::exception& e) {
        return {{"error", e.what()}};
    }
}

nlohmann::json slurm_status(store::Store& store, const store::EnsembleRecord& e) {
    if (!e.slurm_job_id) throw SlurmError("ensemble " + std::to_string(e.id) + " has no Slurm job");
    const auto tasks = query_tasks(*e.slurm_job_id, e.members.size());
    for (const auto& t : tasks)
        if (!t.state.empty()) store.record_member_slurm_state(e.id, t.index, t.state, t.restarts);
    auto fresh = *store.get_ensemble(e.id);
    nlohmann::json out = ensemble_json(fresh);
    for (auto& m : out["members"]) {
        const auto& t = tasks[m["index"].get<std::size_t>()];
        m["slurm"] = {{"state", t.state.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.state)},
                      {"source", t.source.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.source)},
                      {"reason", t.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.reason)},
                      {"restarts", t.restarts ? nlohmann::json(*t.restarts) : nlohmann::json(nullptr)}};
        m["member_store"] = m["store"].is_string() ? member_store_summary(m["store"].get<std::string>()) : nlohmann::json(nullptr);
    }
    return out;
}

nlohmann::json collect_members(store::Store& store, const store::EnsembleRecord& e) {
    nlohmann::json rows = nlohmann::json::array();
    int64_t collected = 0, copied = 0;
    for (const auto& m : e.members) {
        nlohmann::json row = {{"index", m.index}, {"seed", m.seed}};
        if (!m.store_path) {
            row["collected"] = false;
            row["note"] = "no member store (a local member)";
            rows.push_back(row);
            continue;
        }
        row["store"] = *m.store_path;
        std::optional<store::RunRecord> run;
        try {
            run = last_member_run(*m.store_path);
        } catch (const std::exception& ex) {
            row["collected"] = false;
            row["note"] = std::string("the member store cannot be read: ") + ex.what();
            rows.push_back(row);
            continue;
        }
        if (!run || run->status != store::RunStatus::succeeded) {
            row["collected"] = false;
            row["note"] = !run ? "not started" : std::string("its run is ") + store::name(run->status);
            rows.push_back(row);
            continue;
        }
        auto c = store.collect_run(*m.store_path, run->id, std::make_pair(e.id, m.index));
        row["collected"] = true;
        row["already"] = c.already;
        row["source_run_id"] = c.source_run_id;
        row["run_id"] = c.run_id;
        row["sample_id"] = c.sample_id ? nlohmann::json(*c.sample_id) : nlohmann::json(nullptr);
        row["sample_reused"] = c.sample_reused;
        row["events"] = c.events;
        row["curve_points"] = c.curve_points;
        row["content_hash"] = c.content_hash;
        ++collected;
        if (!c.already) ++copied;
        rows.push_back(row);
    }
    return {{"ensemble", e.id}, {"members", rows}, {"collected", collected}, {"copied", copied},
            {"pending", static_cast<int64_t>(e.members.size()) - collected}};
}

TaskMember read_task_member(const fs::path& manifest_path, int64_t index) {
    std::ifstream f(manifest_path);
    if (!f) throw std::invalid_argument("cannot read the manifest " + manifest_path.string());
    nlohmann::json manifest;
    try {
        manifest = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(manifest_path.string() + " is not JSON: " + e.what());
    }
    for (const auto& m : manifest.value("members", nlohmann::json::array()))
        if (m.value("index", int64_t{-1}) == index)
            return {index, m.at("seed").get<int64_t>(), m.at("config").get<std::string>(), m.at("store").get<std::string>()};
    throw std::invalid_argument(manifest_path.string() + " has no member " + std::to_string(index));
}

}  // namespace rockdem::jobs
