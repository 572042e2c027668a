#include "jobs/job_queue.hpp"

#include <iostream>
#include <stdexcept>

#include "projection/run_projection.hpp"
#include "store/store_error_public.hpp"

namespace rockdem::jobs {

namespace {

using Clock = std::chrono::steady_clock;

void log_line(const std::string& text) {
    // One write per line so lines of concurrent workers do not interleave.
    std::cerr << ("rockdem serve: " + text + "\n") << std::flush;
}

std::string join_ids(const std::vector<int64_t>& ids) {
    std::string s;
    for (auto id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
    return s;
}

void log_recovery(const store::RecoveryReport& r) {
    if (!r.interrupted_runs.empty()) log_line("sweep: runs left running by a dead process, now interrupted: " + join_ids(r.interrupted_runs));
    if (!r.requeued_jobs.empty()) log_line("sweep: jobs of a dead process put back in the queue: " + join_ids(r.requeued_jobs));
    if (!r.failed_jobs.empty()) log_line("sweep: jobs of a dead process failed (second attempt died too): " + join_ids(r.failed_jobs));
    if (!r.cancelled_jobs.empty()) log_line("sweep: jobs of a dead process whose cancel was requested, now cancelled: " + join_ids(r.cancelled_jobs));
}

std::string config_error_text(const config::ValidationError& e) {
    std::string text = "the stored configuration is no longer valid:";
    for (const auto& f : e.errors) text += " " + f.field + ": " + f.message + ";";
    return text;
}

/// Stores a finished run's bursts for its own tc, so that reads find them; best effort (a read
/// computes them when they are missing).
void store_catalogue(store::Store& store, int64_t run_id) {
    try {
        auto run = store.get_run(run_id);
        if (run && run->status != store::RunStatus::running && run->status != store::RunStatus::queued)
            projection::run_bursts(store, run_id);
    } catch (const std::exception& e) {
        log_line("run " + std::to_string(run_id) + ": its burst catalogue was not stored: " + e.what());
    }
}

}  // namespace

JobQueue::JobQueue(std::filesystem::path db_path, QueueOptions options, RunFunction run)
    : db_path_(std::move(db_path)), options_(options), run_(std::move(run)) {}

JobQueue::~JobQueue() { stop(); }

void JobQueue::start() {
    if (options_.workers < 1)
        throw std::invalid_argument("workers must be at least 1, got " + std::to_string(options_.workers));
    std::lock_guard lock(mutex_);
    if (!threads_.empty()) return;
    stopping_ = false;
    for (int w = 0; w < options_.workers; ++w) threads_.emplace_back([this, w] { work_loop(w); });
    sweeper_ = std::thread([this] { sweep_loop(); });
}

void JobQueue::wake() {
    {
        std::lock_guard lock(mutex_);
        woken_ = true;
    }
    wake_.notify_all();
}

void JobQueue::cancel(int64_t job_id) {
    std::lock_guard lock(mutex_);
    auto it = running_.find(job_id);
    if (it == running_.end()) return;
    it->second->user_cancel = true;
    it->second->flag = true;
}

void JobQueue::stop() {
    std::vector<std::thread> threads;
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        for (auto& [id, r] : running_) {
            r->service_stopping = true;
            r->flag = true;
        }
        threads.swap(threads_);
        if (sweeper_.joinable()) threads.push_back(std::move(sweeper_));
    }
    wake_.notify_all();
    for (auto& t : threads) t.join();
    // Ends still unrecorded get one last try; what fails now is settled by the next start's recovery.
    if (unrecorded_ends().empty()) return;
    try {
        auto store = store::Store::open(db_path_);
        for (auto& end : unrecorded_ends()) record_end(store, end);
    } catch (const std::exception& e) {
        log_line(std::string("stop: the store is not usable: ") + e.what());
    }
}

std::vector<int64_t> JobQueue::running_jobs() const {
    std::lock_guard lock(mutex_);
    std::vector<int64_t> ids;
    for (const auto& [id, r] : running_) ids.push_back(id);
    return ids;
}

std::vector<UnrecordedEnd> JobQueue::unrecorded_ends() const {
    std::lock_guard lock(mutex_);
    std::vector<UnrecordedEnd> out;
    for (const auto& [id, e] : unrecorded_) out.push_back(e);
    return out;
}

std::optional<UnrecordedEnd> JobQueue::unrecorded_end(int64_t job_id) const {
    std::lock_guard lock(mutex_);
    auto it = unrecorded_.find(job_id);
    if (it == unrecorded_.end()) return std::nullopt;
    return it->second;
}

bool JobQueue::record_end(store::Store& store, UnrecordedEnd end) {
    try {
        if (end.run_id) {
            // The run could not be finished either: it ends failed, saying why.
            auto run = store.get_run(*end.run_id);
            if (run && run->status == store::RunStatus::running) {
                store::RunFinish f;
                f.status = store::RunStatus::failed;
                f.reason = end.error.value_or("the run's end could not be recorded when it happened");
                store.finish_run(*end.run_id, f);
            }
        }
        store.finish_job(end.job_id, end.state, end.error);
        {
            std::lock_guard lock(mutex_);
            unrecorded_.erase(end.job_id);
        }
        log_line("job " + std::to_string(end.job_id) + " " + store::name(end.state) + (end.error ? ": " + *end.error : ""));
        return true;
    } catch (const std::exception& e) {
        end.store_error = store::public_reason(e);  // shown by /healthz; the log has the path
        log_line("job " + std::to_string(end.job_id) + ": cannot record its end (" + store::name(end.state) +
                 "): " + e.what() + "; retried every " + std::to_string(options_.sweep_interval.count()) + " ms");
        std::lock_guard lock(mutex_);
        unrecorded_[end.job_id] = std::move(end);
        return false;
    }
}

void JobQueue::sweep_loop() {
    std::optional<store::Store> store;
    while (true) {
        {
            std::unique_lock lock(mutex_);
            if (wake_.wait_for(lock, options_.sweep_interval, [this] { return stopping_; })) return;
        }
        sweep(store);
    }
}

void JobQueue::sweep(std::optional<store::Store>& store) {
    try {
        if (!store) {
            store.emplace(store::Store::open(db_path_));  // opening recovers too: say what it did
            log_recovery(store->recovery());
            if (!store->recovery().requeued_jobs.empty()) wake();
        }
        for (auto& end : unrecorded_ends()) record_end(*store, end);
        auto report = store->recover();
        log_recovery(report);
        if (!report.requeued_jobs.empty()) wake();
    } catch (const std::exception& e) {
        log_line(std::string("sweep: the store is not usable now: ") + e.what());
        store.reset();
    }
}

std::shared_ptr<JobQueue::Running> JobQueue::enter(int64_t job_id) {
    auto r = std::make_shared<Running>();
    std::lock_guard lock(mutex_);
    if (stopping_) {  // claimed just as the stop began: end it at once
        r->service_stopping = true;
        r->flag = true;
    }
    running_[job_id] = r;
    return r;
}

void JobQueue::leave(int64_t job_id) {
    std::lock_guard lock(mutex_);
    running_.erase(job_id);
}

void JobQueue::work_loop(int worker) {
    std::optional<store::Store> store;
    while (true) {
        {
            std::unique_lock lock(mutex_);
            if (stopping_) return;
        }
        std::optional<store::JobRecord> job;
        try {
            if (!store) store.emplace(store::Store::open(db_path_));
            job = store->claim_job();
        } catch (const std::exception& e) {
            // The store is unreachable or busy beyond its timeout: say so and try again later
            // rather than let one bad moment end the worker.
            log_line("worker " + std::to_string(worker) + ": cannot take a job: " + e.what());
            store.reset();
        }
        if (!job) {
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, options_.idle_poll, [this] { return stopping_ || woken_; });
            woken_ = false;
            continue;
        }
        log_line("worker " + std::to_string(worker) + ": job " + std::to_string(job->id) + " started (attempt " +
                 std::to_string(job->attempts) + ")");
        run_job(*store, *job);
    }
}

void JobQueue::run_job(store::Store& store, const store::JobRecord& job) {
    auto running = enter(job.id);
    std::optional<int64_t> run_id = job.run_id;
    auto settle = [&](store::JobState state, const std::optional<std::string>& error) {
        record_end(store, {job.id, run_id, state, error, {}});
    };

    RunConfig config;
    try {
        config = config::parse_run_config_text(job.config_json, options_.limits, config::Origin::stored);
    } catch (const config::ValidationError& e) {
        settle(store::JobState::failed, config_error_text(e));
        leave(job.id);
        return;
    } catch (const std::exception& e) {
        settle(store::JobState::failed, std::string("the stored configuration cannot be read: ") + e.what());
        leave(job.id);
        return;
    }

    auto last_poll = Clock::now();
    RunHooks hooks;
    hooks.cancel = &running->flag;
    hooks.stopping = &running->service_stopping;
    hooks.job_id = job.id;
    hooks.run_id = job.run_id;  // the run made with the job (enqueue_job); started once the sample is ready
    // A run left interrupted with a checkpoint (a stopped service, a dead worker) is resumed.
    if (job.run_id) {
        try {
            if (auto run = store.get_run(*job.run_id);
                run && run->status == store::RunStatus::interrupted && run->checkpoint && run->checkpoint->path)
                hooks.resume = true;
        } catch (const std::exception&) {
            // Unreadable now: the run is started as usual and fails with the store's error.
        }
    }
    hooks.on_progress = [&](const Progress& p) {
        auto now = Clock::now();
        if (now - last_poll < options_.cancel_poll) return;
        last_poll = now;
        try {
            // A cancel recorded by another process reaches us through the store, polled sparingly.
            if (store.cancel_requested(job.id)) {
                running->user_cancel = true;
                running->flag = true;
            }
            // The run's StoreWriter mirrors progress once loading has begun; before that (sample
            // preparation, minutes for a large sample) the job row is kept current from here.
            if (p.phase == Phase::preparing || p.phase == Phase::bonding) store.update_job_progress(job.id, p);
        } catch (const std::exception&) {
            // A busy store delays the poll; the in-process cancel path still works.
        }
    };

    auto interrupted_text = [&](const std::string& detail) {
        return "interrupted: the service was stopped while the job ran" + detail +
               "; the stored break events are a consistent prefix; submit the configuration again to rerun it";
    };
    try {
        RunOutcome out = run_(db_path_, config, job.config_json, hooks);
        if (out.run_id > 0) {
            run_id = out.run_id;
            store_catalogue(store, out.run_id);
        }
        std::string run_text = out.run_id > 0 ? " (run " + std::to_string(out.run_id) + ")" : " (before its run began)";
        switch (out.status) {
        case store::RunStatus::succeeded: settle(store::JobState::succeeded, std::nullopt); break;
        case store::RunStatus::cancelled:
        case store::RunStatus::interrupted:
            if (running->user_cancel || store.cancel_requested(job.id))
                settle(store::JobState::cancelled, std::nullopt);
            else if (out.status == store::RunStatus::interrupted &&
                     store.requeue_stopped_job(job.id, "the service was stopped while the job ran" + run_text +
                                                           "; re-queued: the next start resumes it from its checkpoint"))
                log_line("job " + std::to_string(job.id) + " re-queued with its checkpoint" + run_text);
            else
                settle(store::JobState::failed, interrupted_text(run_text));
            break;
        case store::RunStatus::failed:
            settle(store::JobState::failed, out.reason.empty() ? "the run failed" + run_text : out.reason);
            break;
        case store::RunStatus::queued:
        case store::RunStatus::running:
            settle(store::JobState::failed,
                   std::string("the run pipeline returned a run still ") + store::name(out.status) + run_text);
            break;
        }
    } catch (const Cancelled&) {
        // Cancelled before a run existed (e.g. during sample preparation).
        if (running->user_cancel)
            settle(store::JobState::cancelled, std::nullopt);
        else
            settle(store::JobState::failed, interrupted_text(" (before its run began)"));
    } catch (const std::exception& e) {
        settle(store::JobState::failed, store::public_reason(e));
    }
    leave(job.id);
}

}  // namespace rockdem::jobs
