#include "jobs/work_slots.hpp"

#include "jobs/problem.hpp"

namespace rockdem::jobs {

WorkSlots::Permit WorkSlots::acquire() const {
    auto state = state_;
    {
        std::lock_guard lock(state->mutex);
        if (state->used >= state->slots) throw busy(state->what, state->slots);
        ++state->used;
    }
    // The permit keeps the state alive, so it may outlive the WorkSlots (a streamed answer).
    return Permit(static_cast<void*>(state.get()), [state](void*) {
        std::lock_guard lock(state->mutex);
        --state->used;
    });
}

}  // namespace rockdem::jobs
