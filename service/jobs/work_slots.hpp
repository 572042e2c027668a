#pragma once
// A fixed number of slots for work that may run at once (exports, heavy reads): a request
// takes one before its work and holds it until its answer is written. When all are taken the
// request is refused at once (503 with Retry-After), never parked on its request thread: the
// slots of every kind together are fewer than the request threads (`rockdem serve` checks), so
// however many heavy requests arrive, threads stay free for /healthz and light reads, which
// would otherwise queue behind requests that only wait.
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>

namespace rockdem::jobs {

class WorkSlots {
public:
    /// `what` names the work in the 503's detail ("ParaView exports").
    WorkSlots(std::string what, std::size_t slots) : state_(std::make_shared<State>(std::move(what), slots)) {}

    /// Held while the work runs and its answer is written; the slot is free again when the
    /// last copy is gone.
    using Permit = std::shared_ptr<void>;

    /// A slot, or throws the 503 Problem at once when all are taken.
    Permit acquire() const;

    std::size_t slots() const { return state_->slots; }

private:
    struct State {
        State(std::string w, std::size_t s) : what(std::move(w)), slots(s) {}
        std::string what;
        std::size_t slots;
        std::mutex mutex;
        std::size_t used = 0;
    };
    std::shared_ptr<State> state_;
};

}  // namespace rockdem::jobs
