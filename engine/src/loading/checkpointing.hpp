#pragma once
// The loading loop's checkpoint step, for run_loading and the checkpoint benchmark.
#include "loading/loading_simulation.hpp"
#include "loading/stress_monitor.hpp"
#include "rockdem/checkpoint.hpp"

namespace rockdem {

/// Serialises the time scale (the simulation's setup's), the simulation and the monitor and
/// writes them atomically to policy.path_for(step) (rockdem/checkpoint.hpp). Throws
/// std::runtime_error when it cannot.
CheckpointInfo write_checkpoint(const CheckpointPolicy& policy, const LoadingSimulation& sim,
                                const StressMonitor& monitor);

/// The stop rule's monitor of a run (§6.4) as run_loading makes it.
StressMonitor make_monitor(const RunConfig& config, const LoadingSetup& setup);

}  // namespace rockdem
