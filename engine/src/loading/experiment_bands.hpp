#pragma once
// The whole-experiment benchmark's bookkeeping (bench_experiment): cuts the loading into bands
// of equal platen strain and records what each band's steps cost. Called once per step by the
// loading loop; between band edges it only compares the strain.
#include <cstdint>
#include <ctime>
#include <vector>

#include "loading/loading_simulation.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

class ExperimentBands {
public:
    /// Throws std::invalid_argument unless width > 0.
    explicit ExperimentBands(double width);

    /// The loop's own stage times (monitor, checkpoints) with the simulation's.
    static StageTimes loop_times(const LoadingSimulation& sim, double monitor_seconds, double checkpoint_seconds);

    /// Opens the first band at the simulation's current state.
    void start(const LoadingSimulation& sim, const StageTimes& times);
    /// After each step: closes the band when the strain has reached its upper edge.
    void after_step(const LoadingSimulation& sim, double monitor_seconds, double checkpoint_seconds) {
        if (sim.strain() >= next_edge_) close(sim, loop_times(sim, monitor_seconds, checkpoint_seconds));
    }
    /// Closes the last (partial) band.
    void finish(const LoadingSimulation& sim, const StageTimes& times);
    const std::vector<ExperimentBand>& bands() const { return bands_; }

private:
    struct Mark {
        int64_t steps = 0, held = 0, breaks = 0, builds = 0;
        double strain = 0, wall = 0, cpu = 0;
        StageTimes stages;
    };
    static Mark mark(const LoadingSimulation& sim, const StageTimes& times);
    void close(const LoadingSimulation& sim, const StageTimes& times);

    double width_;
    double next_edge_ = 0;
    Mark open_;
    std::vector<ExperimentBand> bands_;
};

}  // namespace rockdem
