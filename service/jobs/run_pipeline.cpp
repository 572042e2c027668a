#include "jobs/run_pipeline.hpp"

#include <chrono>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "config/run_config.hpp"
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

static store::RunTimeScale time_scale_record(const TimeScale& t) {
    store::RunTimeScale r;
    r.time_mode = t.mode == TimeMode::physical ? "physical" : "literal";
    r.dt = t.dt;
    r.strain_per_step = t.strain_per_step;
    r.tc = static_cast<double>(t.tc_steps);
    r.wave_speed = t.wave_speed;
    r.wave_speed_affine = t.wave_speed_affine;
    r.crossing_steps = t.crossing_steps;
    r.q_h = t.q_h;
    return r;
}

RunOutcome execute_run(const std::filesystem::path& db_path, const RunConfig& config,
                       const std::string& config_json, const RunHooks& hooks) {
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

    store::WriterOptions options;
    options.job_id = hooks.job_id;
    store::StoreWriter writer(db_path, out.run_id, options);
    ForwardingSink sink(writer, hooks.on_progress);

    store::RunFinish finish;
    std::exception_ptr failure;
    const auto t_load = Clock::now();
    try {
        const TimeScale time_scale = resolve_time_scale(sample.sample, effective, hooks.cancel);
        store.record_time_scale(out.run_id, time_scale_record(time_scale));
        out.loading = run_loading(sample.sample, effective, time_scale, sink, hooks.cancel);
        writer.close();
        finish.status = store::RunStatus::succeeded;
        finish.reason = out.loading.stop_reason;
        finish.steps = out.loading.steps;
        if (out.loading.peak_step > 0) {  // else the run was shorter than the peak window: no peak
            finish.peak_stress = out.loading.peak_stress;
            finish.peak_strain = out.loading.peak_strain;
            finish.peak_step = out.loading.peak_step;
        }
    } catch (const Cancelled&) {
        if (hooks.stopping && hooks.stopping->load()) {
            finish.status = store::RunStatus::interrupted;
            finish.reason = "interrupted: the service was stopped during loading; the stored break events are a "
                            "consistent prefix";
        } else {
            finish.status = store::RunStatus::cancelled;
            finish.reason = "cancelled";
        }
    } catch (const std::exception& e) {
        finish.status = store::RunStatus::failed;
        finish.reason = e.what();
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
            finish.reason += std::string("; store writer: ") + e.what();
        }
    }
    finish.prepare_seconds = sample.prepare_seconds;
    finish.load_seconds = seconds_since(t_load);
    finish.wall_seconds = seconds_since(t0);
    store.finish_run(out.run_id, finish);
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

}  // namespace rockdem::jobs
