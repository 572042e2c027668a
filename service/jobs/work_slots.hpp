#pragma once
// A fixed number of slots for work that may run at once (exports, heavy reads): a request
// takes one before its work and holds it until its answer is written, or is refused at once
// (503 with Retry-After) when all are taken. Refusing rather than waiting keeps the request
// threads free for light reads and /healthz while the heavy work is at its limit.
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

namespace rockdem::jobs {

class WorkSlots {
public:
    /// `what` names the work in the 503's detail ("ParaView exports").
    WorkSlots(std::string what, std::size_t slots) : state_(std::make_shared<State>(std::move(what), slots)) {}

    /// Held while the work runs; the slot is free again when the last copy is gone.
    using Permit = std::shared_ptr<void>;

    /// A slot, or throws the 503 Problem when every slot is taken.
    Permit acquire() const;

    std::size_t slots() const { return state_->slots; }
    std::size_t in_use() const { return state_->used.load(); }

private:
    struct State {
        State(std::string w, std::size_t s) : what(std::move(w)), slots(s) {}
        std::string what;
        std::size_t slots;
        std::atomic<std::size_t> used{0};
    };
    std::shared_ptr<State> state_;
};

}  // namespace rockdem::jobs
