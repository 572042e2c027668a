#include "jobs/work_slots.hpp"

#include "jobs/problem.hpp"

namespace rockdem::jobs {

WorkSlots::Permit WorkSlots::acquire() const {
    auto state = state_;
    std::size_t used = state->used.load();
    do {
        if (used >= state->slots) throw busy(state->what, state->slots);
    } while (!state->used.compare_exchange_weak(used, used + 1));
    // The permit keeps the state alive, so it may outlive the WorkSlots (a streamed answer).
    return Permit(static_cast<void*>(state.get()), [state](void*) { --state->used; });
}

}  // namespace rockdem::jobs
