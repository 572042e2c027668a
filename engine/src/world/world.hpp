#pragma once
// The world both phases step: the particles, the contact stage over them and the force lanes,
// and the one sequence of named stages that a step runs (docs/model.md §5.3), each timed into
// the world's StageTimes. A phase plugs its parts into the stages as a plain object (a template
// argument: no virtual call, nothing allocated by the sequence):
//
//   stage                    loading (§6)                       deposition (§2.2)
//   first_half               half-kick + drift, all particles   the awake spheres, no turning
//   kinematics               clamp layers and platen            —
//   neighbors                Verlet list (skin used up)         the window's list
//   forces_and_second_half   beams + contacts per lane, then    gravity, walls, contacts, drag,
//                            reduction + half-kick per range     then the half-kick
//   boundary                 σ on the clamp layers              —
//   events                   broken beams, curve, progress      sleeping
//
// The forces and the second half are one stage because the loading runs them as one parallel
// region; the phase times their parts itself (beams, contacts, integrate; the deposition's
// gravity, walls and drag count as boundary: the container's walls are its boundary).
#include <utility>

#include "contact/contact_stage.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "platform/stage_timer.hpp"
#include "rockdem/params.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

struct World {
    World(ParticleState state, const ContactParams& contact_params, double dt, const ContactStageOptions& options)
        : particles(std::move(state)),
          contacts(contact_params, dt, options),
          buffers(options.lanes, particles.size()) {}

    ParticleState particles;
    ContactStage contacts;
    /// Lane 0 is the particle arrays; one lane (the deposition) needs no room of its own, so
    /// particles may be appended.
    ForceBuffers buffers;
    StageTimes times;
};

/// One time step of `world`: the stages of the table above, in that order.
template <class Phase>
void step_world(World& world, Phase& phase) {
    StageTimes& t = world.times;
    {
        StageTimer timer(t.integrate);
        phase.first_half();
    }
    {
        StageTimer timer(t.driving, &t.serial);
        phase.kinematics();
    }
    {
        StageTimer timer(t.neighbors, &t.serial);
        phase.neighbors();
    }
    phase.forces_and_second_half();
    {
        StageTimer timer(t.boundary, &t.serial);
        phase.boundary();
    }
    {
        StageTimer timer(t.events, &t.serial);  // what the phase hands to others counted apart
        phase.events(timer);
    }
}

}  // namespace rockdem
