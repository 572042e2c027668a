#include "jobs/job_queue.hpp"

#include <iostream>
#include <stdexcept>

#include "store/store_error.hpp"

namespace rockdem::jobs {

namespace {

using Clock = std::chrono::steady_clock;

void log_line(const std::string& text) {
    // One write per line so lines of concurrent workers do not interleave.
    std::cerr << ("rockdem serve: " + text + "\n") << std::flush;
}

std::string config_error_text(const config::ValidationError& e) {
    std::string text = "the stored configuration is no longer valid:";
    for (const auto& f : e.errors) text += " " + f.field + ": " + f.message + ";";
    return text;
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
    }
    wake_.notify_all();
    for (auto& t : threads) t.join();
}

std::vector<int64_t> JobQueue::running_jobs() const {
    std::lock_guard lock(mutex_);
    std::vector<int64_t> ids;
    for (const auto& [id, r] : running_) ids.push_back(id);
    return ids;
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
    auto settle = [&](store::JobState state, const std::optional<std::string>& error) {
        try {
            store.finish_job(job.id, state, error);
            log_line("job " + std::to_string(job.id) + " " + store::name(state) + (error ? ": " + *error : ""));
        } catch (const std::exception& e) {
            // Left 'running': the next start's recovery settles it (schema/README.md).
            log_line("job " + std::to_string(job.id) + ": cannot record its end (" + store::name(state) +
                     "): " + e.what());
        }
    };

    RunConfig config;
    try {
        config = config::parse_run_config_text(job.config_json, options_.limits);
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
        std::string run_text = out.run_id > 0 ? " (run " + std::to_string(out.run_id) + ")" : " (before its run began)";
        switch (out.status) {
        case store::RunStatus::succeeded: settle(store::JobState::succeeded, std::nullopt); break;
        case store::RunStatus::cancelled:
        case store::RunStatus::interrupted:
            if (running->user_cancel || store.cancel_requested(job.id))
                settle(store::JobState::cancelled, std::nullopt);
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
        settle(store::JobState::failed, e.what());
    }
    leave(job.id);
}

}  // namespace rockdem::jobs
