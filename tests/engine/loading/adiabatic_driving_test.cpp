// Adiabatic driving (docs/model.md §6.2): the platen stands still from each break until the
// sample has been quiet for H = ⌈quiet_tc · t_c⌉ steps. Checked step by step on a disordered
// bonded sample against the rule itself: the platen's strain and the top layer's position stay
// put exactly in the held steps, every burst (gaps < t_c) breaks at one strain, consecutive
// bursts at increasing strains; the run's held steps add up; a run checkpointed in the middle
// of a hold continues bit-identically; constant driving is unchanged.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <vector>

#include "checkpoint/checkpoint_file.hpp"
#include "lattice_samples.hpp"
#include "loading/loading_simulation.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;
using rockdem::testing::LatticeSpec;
using rockdem::testing::lattice_sample;

namespace {

Sample disordered() {
    LatticeSpec spec;
    spec.nx = 5, spec.ny = 5, spec.nz = 12;  // 300 polydisperse particles, jittered
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = 5;
    return lattice_sample(spec);
}

RunConfig adiabatic_config(double quiet_tc = 1) {
    RunConfig c;
    c.threads = 1;
    c.loading.clamp_thickness = 2.5;
    c.loading.strain_rate_per_step = 2e-6;
    c.loading.ramp_steps = 200;
    c.loading.curve_interval = 10;
    c.loading.wave_speed = WaveSpeedSource::affine;
    c.loading.driving = Driving::adiabatic;
    c.loading.quiet_tc = quiet_tc;
    c.analysis.tc = 30;
    return c;
}

struct StepRecord {
    int64_t step;
    double strain;
    double top_z;  ///< z of one particle of the top clamp layer
    int breaks;    ///< beams broken in this step
};

struct CountingSink final : EventSink {
    std::vector<BreakEvent> events;
    int last_step_breaks = 0;
    void on_breaks(std::span<const BreakEvent> e) override {
        events.insert(events.end(), e.begin(), e.end());
        last_step_breaks = static_cast<int>(e.size());
    }
    void on_curve(const CurvePoint&) override {}
    void on_progress(const Progress&) override {}
};

/// Steps `sim` until `steps` or the strain cap, recording every step.
std::vector<StepRecord> record(LoadingSimulation& sim, CountingSink& sink, int64_t steps, double max_strain) {
    std::vector<StepRecord> out;
    const int32_t top = sim.clamps().top.front();
    while (sim.steps() < steps && sim.strain() < max_strain) {
        sink.last_step_breaks = 0;
        sim.step(sink);
        out.push_back({sim.steps(), sim.strain(), sim.particles().x[top].z, sink.last_step_breaks});
    }
    return out;
}

}  // namespace

TEST_CASE("adiabatic driving holds the platen through every burst and moves it once the burst has ended",
          "[loading][adiabatic]") {
    const Sample s = disordered();
    const RunConfig c = adiabatic_config();
    const LoadingSetup setup = resolve_setup(s, c);
    REQUIRE(setup.time_scale.tc_steps == 30);
    REQUIRE(setup.time_scale.hold_steps == 30);  // ⌈1 · 30⌉
    LoadingSimulation sim(s, c, setup);
    CountingSink sink;
    const std::vector<StepRecord> steps = record(sim, sink, 60000, 0.012);
    REQUIRE(sink.events.size() > 30);

    // The rule, replayed from the break steps: step k is held iff a break at s has s < k < s + H.
    const int64_t H = setup.time_scale.hold_steps;
    int64_t last_break = -1'000'000, held = 0, bursts = 1;
    double previous_strain = 0, previous_top = steps.front().top_z;
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const StepRecord& r = steps[k];
        const bool should_hold = r.step > last_break && r.step < last_break + H;
        INFO("step " << r.step << ", last break " << last_break);
        if (k > 0) {
            if (should_hold) {
                ++held;
                CHECK(r.strain == previous_strain);
                CHECK(r.top_z == previous_top);
            } else {
                CHECK(r.strain > previous_strain);
                CHECK(r.top_z < previous_top);
            }
        }
        if (r.breaks > 0) {
            if (r.step - last_break >= setup.time_scale.tc_steps && last_break >= 0) ++bursts;
            last_break = r.step;
        }
        previous_strain = r.strain;
        previous_top = r.top_z;
    }
    CHECK(sim.held_steps() == held);
    CHECK(held > 10 * H);  // many holds, not one
    CHECK(bursts > 5);
    // The strain is that of the steps in which the platen moved, in closed form.
    PlatenSchedule platen;
    platen.strain_per_step = setup.time_scale.strain_per_step;
    platen.ramp_steps = setup.time_scale.ramp_steps;
    CHECK(sim.strain() == Approx(platen.strain(sim.steps() - sim.held_steps())).epsilon(1e-12));

    // The catalogue's view: one strain per burst, and a larger one for the next burst.
    for (std::size_t k = 1; k < sink.events.size(); ++k) {
        const BreakEvent &a = sink.events[k - 1], &b = sink.events[k];
        INFO("breaks at steps " << a.step << " and " << b.step);
        if (static_cast<double>(b.step - a.step) < setup.time_scale.tc_steps)
            CHECK(b.strain == a.strain);
        else
            CHECK(b.strain > a.strain);
    }
}

TEST_CASE("the platen waits ceil(quiet_tc t_c) steps, quiet_tc below 1 is refused", "[loading][adiabatic]") {
    const Sample s = disordered();
    CHECK(resolve_setup(s, adiabatic_config(1)).time_scale.hold_steps == 30);
    CHECK(resolve_setup(s, adiabatic_config(2.5)).time_scale.hold_steps == 75);  // ⌈2.5 · 30⌉
    CHECK(resolve_setup(s, adiabatic_config(1.01)).time_scale.hold_steps == 31);  // ⌈30.3⌉
    RunConfig c = adiabatic_config(2.2);
    c.analysis.tc = 25;  // 2.2 · 25 = 55.000000000000007 in binary: still 55
    CHECK(resolve_setup(s, c).time_scale.hold_steps == 55);
    CHECK_THROWS_WITH(resolve_setup(s, adiabatic_config(0.5)), Catch::Contains("loading.quiet_tc"));
}

TEST_CASE("a longer quiet wait holds the platen longer after every break", "[loading][adiabatic]") {
    const Sample s = disordered();
    int64_t held[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
        const RunConfig c = adiabatic_config(k == 0 ? 1 : 3);
        const LoadingSetup setup = resolve_setup(s, c);
        LoadingSimulation sim(s, c, setup);
        CountingSink sink;
        record(sim, sink, 8000, 1);
        REQUIRE(sink.events.size() > 5);
        held[k] = sim.held_steps();
    }
    CHECK(held[1] > held[0]);
}

TEST_CASE("constant driving never holds the platen", "[loading][adiabatic]") {
    const Sample s = disordered();
    RunConfig c = adiabatic_config();
    c.loading.driving = Driving::constant;  // quiet_tc is then ignored
    const LoadingSetup setup = resolve_setup(s, c);
    CHECK(setup.time_scale.hold_steps == 0);
    LoadingSimulation sim(s, c, setup);
    CountingSink sink;
    record(sim, sink, 6000, 1);
    REQUIRE(!sink.events.empty());
    CHECK(sim.held_steps() == 0);
    PlatenSchedule platen;
    platen.strain_per_step = setup.time_scale.strain_per_step;
    platen.ramp_steps = setup.time_scale.ramp_steps;
    CHECK(sim.strain() == platen.strain(sim.steps()));
}

TEST_CASE("an adiabatic run saved in the middle of a hold continues bit-identically", "[loading][adiabatic][checkpoint]") {
    const Sample s = disordered();
    const RunConfig c = adiabatic_config();
    const LoadingSetup setup = resolve_setup(s, c);
    LoadingSimulation first(s, c, setup);
    CountingSink first_sink;
    // Step until a few steps after a break: the platen is held there.
    int64_t since_break = -1;
    while (first.steps() < 60000) {
        first_sink.last_step_breaks = 0;
        first.step(first_sink);
        if (first_sink.last_step_breaks > 0 && first_sink.events.size() > 10) since_break = 0;
        else if (since_break >= 0 && ++since_break == 5) break;
    }
    REQUIRE(since_break == 5);
    const int64_t held_at_save = first.held_steps();
    checkpoint::ByteWriter out;
    first.save(out);
    LoadingSimulation resumed(s, c, setup);
    checkpoint::ByteReader in(out.bytes());
    resumed.restore(in);
    CHECK(resumed.held_steps() == held_at_save);
    CHECK(resumed.strain() == first.strain());
    const int64_t end = first.steps() + 3000;
    CountingSink resumed_sink;
    while (first.steps() < end) first.step(first_sink);
    while (resumed.steps() < end) resumed.step(resumed_sink);
    CHECK(resumed.held_steps() > held_at_save);  // the hold went on after the restore
    CHECK(resumed.state_hash() == first.state_hash());
    CHECK(resumed.strain() == first.strain());
    CHECK(resumed.held_steps() == first.held_steps());
}
