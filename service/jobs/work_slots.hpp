#pragma once
// A fixed number of slots for work that may run at once (exports, heavy reads): a request
// takes one before its work and holds it until its answer is written. When all are taken it
// waits for one a short while — as many waiters as slots at most, so a burst of reads is
// served in turn — and is otherwise refused (503 with Retry-After). Refusing rather than
// queueing without bound keeps request threads free for light reads and /healthz while the
// heavy work is at its limit.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>

namespace rockdem::jobs {

class WorkSlots {
public:
    /// `what` names the work in the 503's detail ("ParaView exports").
    WorkSlots(std::string what, std::size_t slots, std::chrono::milliseconds wait = std::chrono::milliseconds(1000))
        : state_(std::make_shared<State>(std::move(what), slots, wait)) {}

    /// Held while the work runs; the slot is free again when the last copy is gone.
    using Permit = std::shared_ptr<void>;

    /// A slot, or throws the 503 Problem when none frees within the wait (or too many wait).
    Permit acquire() const;

    std::size_t slots() const { return state_->slots; }

private:
    struct State {
        State(std::string w, std::size_t s, std::chrono::milliseconds t) : what(std::move(w)), slots(s), wait(t) {}
        std::string what;
        std::size_t slots;
        std::chrono::milliseconds wait;
        std::mutex mutex;
        std::condition_variable freed;
        std::size_t used = 0;
        std::size_t waiting = 0;
    };
    std::shared_ptr<State> state_;
};

}  // namespace rockdem::jobs
