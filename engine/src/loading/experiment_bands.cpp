#include "loading/experiment_bands.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rockdem {

namespace {
double wall_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

StageTimes minus(const StageTimes& a, const StageTimes& b) {
    StageTimes d;
    d.integrate = a.integrate - b.integrate;
    d.driving = a.driving - b.driving;
    d.neighbors = a.neighbors - b.neighbors;
    d.beams = a.beams - b.beams;
    d.contacts = a.contacts - b.contacts;
    d.boundary = a.boundary - b.boundary;
    d.events = a.events - b.events;
    d.sink = a.sink - b.sink;
    d.monitor = a.monitor - b.monitor;
    d.checkpoints = a.checkpoints - b.checkpoints;
    d.serial = a.serial - b.serial;
    return d;
}
}  // namespace

ExperimentBands::ExperimentBands(double width) : width_(width) {
    if (!(width > 0) || !std::isfinite(width))
        throw std::invalid_argument("band strain = " + std::to_string(width) + " must be > 0");
}

StageTimes ExperimentBands::loop_times(const LoadingSimulation& sim, double monitor_seconds,
                                       double checkpoint_seconds) {
    StageTimes t = sim.stage_times();
    t.monitor = monitor_seconds;
    t.checkpoints = checkpoint_seconds;
    return t;
}

ExperimentBands::Mark ExperimentBands::mark(const LoadingSimulation& sim, const StageTimes& times) {
    Mark m;
    m.steps = sim.steps();
    m.held = sim.held_steps();
    m.breaks = sim.broken();
    m.builds = sim.neighbor_builds();
    m.strain = sim.strain();
    m.wall = wall_seconds();
    m.cpu = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
    m.stages = times;
    return m;
}

void ExperimentBands::start(const LoadingSimulation& sim, const StageTimes& times) {
    open_ = mark(sim, times);
    bands_.clear();
    next_edge_ = (std::floor(open_.strain / width_) + 1) * width_;
}

void ExperimentBands::close(const LoadingSimulation& sim, const StageTimes& times) {
    const Mark now = mark(sim, times);
    if (now.steps > open_.steps) {
        ExperimentBand b;
        b.strain_begin = open_.strain;
        b.strain_end = now.strain;
        b.steps = now.steps - open_.steps;
        b.held_steps = now.held - open_.held;
        b.breaks = now.breaks - open_.breaks;
        b.contact_pairs = sim.contact_pairs();
        b.neighbor_builds = now.builds - open_.builds;
        b.seconds = now.wall - open_.wall;
        b.cpu_seconds = now.cpu - open_.cpu;
        b.stages = minus(now.stages, open_.stages);
        bands_.push_back(b);
    }
    open_ = now;
    next_edge_ = (std::floor(now.strain / width_) + 1) * width_;
}

void ExperimentBands::finish(const LoadingSimulation& sim, const StageTimes& times) { close(sim, times); }

}  // namespace rockdem
