#include "jobs/run_pipeline.hpp"

#include <chrono>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "config/run_config.hpp"
#include "store/store_error_public.hpp"
#include "rockdem/checkpoint.hpp"
#include "rockdem/prepare.hpp"
#include "store/store.hpp"
#include "store/store_writer.hpp"

namespace rockdem::jobs {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// FNV-1a of a file's bytes; throws naming the file when it cannot be read.
uint64_t file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read sample file '" + path + "'");
    uint64_t h = 1469598103934665603ull;
    for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
        h ^= static_cast<unsigned char>(*it);
        h *= 1099511628211ull;
    }
    return h;
}

/// Forwards everything to the store writer and progress also to the caller's hook.
class ForwardingSink final : public EventSink {
public:
    ForwardingSink(store::StoreWriter& writer, const std::function<void(const Progress&)>& hook)
        : writer_(writer), hook_(hook) {}
    void on_breaks(std::span<const BreakEvent> events) override { writer_.on_breaks(events); }
    void on_curve(const CurvePoint& point) override { writer_.on_curve(point); }
    void on_progress(const Progress& progress) override {
        last_ = progress;
        writer_.on_progress(progress);
        if (hook_) hook_(progress);
    }
    void on_checkpoint(const CheckpointInfo& checkpoint) override { writer_.on_checkpoint(checkpoint); }

    /// The latest progress handed over (step and strain of the last report).
    const Progress& last() const { return last_; }

private:
    Progress last_;
    store::StoreWriter& writer_;
    const std::function<void(const Progress&)>& hook_;
};

struct SampleChoice {
    int64_t id = 0;
    bool reused = false;
    Sample sample;
    double prepare_seconds = 0;
};

SampleChoice obtain_sample(store::Store& store, const RunConfig& config, const RunHooks& hooks) {
    const auto t0 = Clock::now();
    const std::string key = stored_sample_key(config);
    SampleChoice out;
    if (auto found = store.find_sample(key)) {
        out.id = found->id;
        out.reused = true;
        out.sample = store.load_sample(found->id);
    } else {
        if (!config.sample.file.empty()) {
            out.sample = load_sample(config.sample.file, config.sample.beams_file, config.beams);
        } else {
            out.sample = prepare_sample(config.sample, config.beams, config.seed, hooks.on_progress, hooks.cancel);
        }
        const std::string sample_json = config::to_json(config)["sample"].dump();
        out.id = store.save_sample(key, static_cast<int64_t>(config.seed), sample_json, out.sample);
    }
    out.prepare_seconds = seconds_since(t0);
    return out;
}

int resolved_threads(int requested) {
    if (requested > 0) return requested;
    unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 1 : static_cast<int>(hw);
}

}  // namespace

std::string stored_sample_key(const RunConfig& config) {
    std::string key = config::sample_key(config);
    if (!config.sample.file.empty())
        key += ";files=" + std::to_string(file_hash(config.sample.file)) + "," +
               std::to_string(file_hash(config.sample.beams_file));
    return key;
}

std::filesystem::path checkpoint_directory(const std::filesystem::path& db_path) {
    return std::filesystem::path(db_path.string() + ".checkpoints");
}

uint64_t configuration_hash(const RunConfig& effective) {
    nlohmann::json doc = config::to_json(effective);
    doc.erase("checkpoint");
    const std::string text = doc.dump();
    return fnv1a64(text.data(), text.size());
}

namespace {

CheckpointPolicy checkpoint_policy(const std::filesystem::path& db_path, int64_t run_id, const RunConfig& effective,
                                   const Sample& sample, const RunHooks& hooks) {
    CheckpointPolicy p;
    p.every_steps = effective.checkpoint.every_steps;
    p.every_seconds = effective.checkpoint.every_seconds;
    p.stop = hooks.stopping;
    p.identity = {sample_fingerprint(sample), configuration_hash(effective), product_fingerprint()};
    const std::filesystem::path dir = checkpoint_directory(db_path);
    std::filesystem::create_directories(dir);
    p.path_for = [dir, run_id](int64_t step) {
        return dir / ("run-" + std::to_string(run_id) + "-step-" + std::to_string(step) + ".ckpt");
    };
    return p;
}

/// Removes every checkpoint file of `run_id` except `keep` (a finished run needs none; an
/// interrupted one only the one the store records).
void remove_checkpoints(const std::filesystem::path& db_path, int64_t run_id, const std::optional<std::string>& keep) {
    std::error_code ec;
    const std::string prefix = "run-" + std::to_string(run_id) + "-step-";
    for (const auto& entry : std::filesystem::directory_iterator(checkpoint_directory(db_path), ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        if (keep && entry.path() == std::filesystem::path(*keep)) continue;
        std::error_code ignored;
        std::filesystem::remove(entry.path(), ignored);
    }
}

/// The loading phase of a run that is 'running' in the store: streams through a StoreWriter,
/// then finishes the run with its status. `load` runs the engine.
RunOutcome load_and_finish(store::Store& store, const std::filesystem::path& db_path, RunOutcome out,
                           const RunHooks& hooks, store::WriterOptions options, double prepare_seconds,
                           Clock::time_point t0, const std::function<LoadingResult(EventSink&)>& load) {
    options.job_id = hooks.job_id;
    store::StoreWriter writer(db_path, out.run_id, options);
    ForwardingSink sink(writer, hooks.on_progress);

    store::RunFinish finish;
    std::exception_ptr failure;
    try {
        out.loading = load(sink);
        writer.close();
        finish.status = store::RunStatus::succeeded;
        finish.reason = out.loading.stop_reason;
        finish.steps = out.loading.steps;
        finish.state_hash = out.loading.state_hash;
        finish.held_steps = out.loading.held_steps;
        if (out.loading.peak_step > 0) {  // else the run was shorter than the peak window: no peak
            finish.peak_stress = out.loading.peak_stress;
            finish.peak_strain = out.loading.peak_strain;
            finish.peak_step = out.loading.peak_step;
        }
    } catch (const Interrupted& e) {
        finish.status = store::RunStatus::interrupted;
        finish.steps = e.checkpoint.step;
        finish.reason = "interrupted by a stop request at loading step " + std::to_string(e.checkpoint.step) +
                        "; checkpoint " + e.checkpoint.path + "; continue with: rockdem run --resume " +
                        std::to_string(out.run_id);
    } catch (const Cancelled&) {
        if (hooks.stopping && hooks.stopping->load()) {
            finish.status = store::RunStatus::interrupted;
            finish.reason = "interrupted: stopped before the loading's first step; the stored break events are a "
                            "consistent prefix";
        } else {
            finish.status = store::RunStatus::cancelled;
            finish.reason = "cancelled";
        }
    } catch (const std::exception& e) {
        finish.status = store::RunStatus::failed;
        finish.reason = store::public_reason(e);
        failure = std::current_exception();
    }
    if (finish.status != store::RunStatus::succeeded) {
        try {
            writer.close();  // keep every event that was handed over: the stored prefix stays valid
        } catch (const std::exception& e) {
            if (!failure) {
                finish.status = store::RunStatus::failed;
                failure = std::current_exception();
            }
            finish.reason += "; store writer: " + store::public_reason(e);
        }
    }
    finish.prepare_seconds = prepare_seconds;
    finish.load_seconds = writer.loading_seconds();  // every sitting's, up to the checkpoint it continued from
    finish.wall_seconds = seconds_since(t0);
    store.finish_run(out.run_id, finish);
    // A finished run needs no checkpoint; an interrupted one keeps the one the store records.
    std::optional<std::string> keep;
    if (finish.status == store::RunStatus::interrupted)
        if (auto run = store.get_run(out.run_id); run && run->checkpoint) keep = run->checkpoint->path;
    remove_checkpoints(db_path, out.run_id, keep);
    if (finish.status == store::RunStatus::succeeded) {
        // The writer is closed: the final "done" report goes to the job row from here.
        Progress done{Phase::done, sink.last().step, sink.last().strain, 1.0};
        if (hooks.job_id) store.update_job_progress(*hooks.job_id, done);
        if (hooks.on_progress) hooks.on_progress(done);
    }
    out.status = finish.status;
    out.reason = finish.reason;
    if (failure) std::rethrow_exception(failure);
    return out;
}

}  // namespace

RunOutcome execute_run(const std::filesystem::path& db_path, const RunConfig& config,
                       const std::string& config_json, const RunHooks& hooks) {
    if (hooks.resume) {
        if (!hooks.run_id) throw std::invalid_argument("execute_run: resume needs a run id");
        return resume_run(db_path, *hooks.run_id, hooks);
    }
    const auto t0 = Clock::now();
    store::Store store = store::Store::open(db_path);
    RunOutcome out;

    SampleChoice sample;
    try {
        sample = obtain_sample(store, config, hooks);
    } catch (const Cancelled&) {
        out.status = store::RunStatus::cancelled;
        out.reason = "cancelled while preparing the sample";
        out.run_id = hooks.run_id.value_or(0);  // a queued run is settled with its job
        return out;
    }
    out.sample_id = sample.id;
    out.sample_reused = sample.reused;

    RunConfig effective = config;
    effective.threads = resolved_threads(config.threads);

    const std::optional<double> dt = config.loading.dt_auto ? std::nullopt : std::optional<double>(config.loading.dt);
    if (hooks.run_id) {
        store.start_run(*hooks.run_id, {sample.id, sample.reused, effective.threads, dt});
        out.run_id = *hooks.run_id;
    } else {
        store::NewRun run;
        run.kind = store::RunKind::simulated;
        run.sample_id = sample.id;
        run.config_json = config_json;
        run.tc = config.analysis.tc;
        run.sample_reused = sample.reused;
        run.threads = effective.threads;
        run.dt = dt;
        out.run_id = store.begin_run(run);
        if (hooks.job_id) store.attach_job_run(*hooks.job_id, out.run_id);
    }

    const int64_t run_id = out.run_id;
    return load_and_finish(store, db_path, out, hooks, {}, sample.prepare_seconds, t0, [&](EventSink& sink) {
        const TimeScale time_scale = resolve_time_scale(sample.sample, effective, hooks.cancel);
        store.record_time_scale(run_id, time_scale);
        const CheckpointPolicy policy = checkpoint_policy(db_path, run_id, effective, sample.sample, hooks);
        return run_loading(sample.sample, effective, time_scale, sink, hooks.cancel, &policy);
    });
}

RunOutcome resume_run(const std::filesystem::path& db_path, int64_t run_id, const RunHooks& hooks) {
    const auto t0 = Clock::now();
    store::Store store = store::Store::open(db_path);  // recovery marks a dead writer's run interrupted first
    const auto run = store.get_run(run_id);
    const std::string name = "run " + std::to_string(run_id);
    if (!run) throw ResumeRefused("no " + name + " in " + db_path.string());
    if (run->kind != store::RunKind::simulated) throw ResumeRefused(name + " is imported; only simulated runs resume");
    if (run->status != store::RunStatus::interrupted)
        throw ResumeRefused(name + " is '" + store::name(run->status) + "'; only an interrupted run can be resumed");
    if (!run->checkpoint || !run->checkpoint->path)
        throw ResumeRefused(name + " has no checkpoint (it was interrupted before its first one); run its "
                                   "configuration again");
    if (!run->sample_id) throw ResumeRefused(name + " has no sample");

    RunConfig effective;
    try {
        effective = config::parse_run_config_text(run->config_json, {}, config::Origin::stored);
    } catch (const std::exception& e) {
        throw ResumeRefused(name + ": its stored configuration is not valid here: " + e.what());
    }
    effective.threads = run->provenance.threads;
    const Sample sample = store.load_sample(*run->sample_id);
    const CheckpointIdentity identity{sample_fingerprint(sample), configuration_hash(effective), product_fingerprint()};
    const std::string file = *run->checkpoint->path;
    std::optional<ResumePoint> from;
    try {
        from.emplace(load_checkpoint(sample, effective, file, identity));
    } catch (const CheckpointError& e) {
        throw ResumeRefused(name + " cannot be resumed: " + e.what());
    }
    if (from->header().step != run->checkpoint->step || from->header().breaks != run->checkpoint->breaks)
        throw ResumeRefused(name + " cannot be resumed: checkpoint '" + file + "' is of step " +
                            std::to_string(from->header().step) + ", the store records step " +
                            std::to_string(run->checkpoint->step));

    // Everything is verified: only now does the store change.
    store.resume_run(run_id);
    if (hooks.job_id) store.attach_job_run(*hooks.job_id, run_id);
    RunOutcome out;
    out.run_id = run_id;
    out.sample_id = *run->sample_id;
    out.sample_reused = true;
    store::WriterOptions options;
    options.resume = store::WriterOptions::Resume{run->checkpoint->step, run->checkpoint->breaks};
    // The loading time up to the checkpoint; a checkpoint older than its column has only the
    // sittings that ended with a stop request (their load_seconds).
    options.load_seconds_before = run->checkpoint->load_seconds.value_or(run->load_seconds.value_or(0));
    const double prepare_seconds = seconds_since(t0);
    return load_and_finish(store, db_path, out, hooks, options, prepare_seconds, t0, [&](EventSink& sink) {
        const CheckpointPolicy policy = checkpoint_policy(db_path, run_id, effective, sample, hooks);
        return run_loading(std::move(*from), sink, hooks.cancel, &policy);
    });
}

}  // namespace rockdem::jobs
