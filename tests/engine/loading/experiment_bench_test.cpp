// The whole-experiment benchmark (bench_experiment): it drives the same run as run_loading
// (same final state, steps, held steps and breaks) and its strain bands partition that run:
// contiguous edges of the requested width, steps, held steps, breaks and rebuilds adding up to
// the run's, each band's stages adding up to the run's stages.
#include <catch2/catch.hpp>

#include <cmath>

#include "lattice_samples.hpp"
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

RunConfig adiabatic_config() {
    RunConfig c;
    c.threads = 1;
    c.loading.clamp_thickness = 2.5;
    c.loading.strain_rate_per_step = 2e-6;
    c.loading.ramp_steps = 200;
    c.loading.curve_interval = 10;
    c.loading.wave_speed = WaveSpeedSource::affine;
    c.loading.driving = Driving::adiabatic;
    c.loading.max_strain = 0.004;  // the stress peaks at 0.0016: breaks, holds, no stop before
    c.analysis.tc = 30;
    return c;
}

struct Drop final : EventSink {
    int64_t breaks = 0;
    void on_breaks(std::span<const BreakEvent> e) override { breaks += static_cast<int64_t>(e.size()); }
    void on_curve(const CurvePoint&) override {}
    void on_progress(const Progress&) override {}
};

}  // namespace

TEST_CASE("the experiment benchmark runs what run_loading runs and its strain bands add up to the run",
          "[loading][bench]") {
    const Sample s = disordered();
    const RunConfig c = adiabatic_config();
    Drop plain_sink, bench_sink;
    const LoadingResult plain = run_loading(s, c, plain_sink);
    ExperimentOptions options;
    options.band_strain = 0.0005;
    const ExperimentResult x = bench_experiment(s, c, bench_sink, options);

    REQUIRE(plain.stop_reason == "max_strain");
    REQUIRE(plain.breaks > 10);
    REQUIRE(plain.held_steps > 0);
    CHECK(x.run.state_hash == plain.state_hash);
    CHECK(x.run.steps == plain.steps);
    CHECK(x.run.held_steps == plain.held_steps);
    CHECK(x.run.breaks == plain.breaks);
    CHECK(bench_sink.breaks == plain_sink.breaks);

    // 0.004 in bands of 0.0005: eight bands, the last one closed by the stop at 0.004.
    REQUIRE(x.bands.size() == 8);
    int64_t steps = 0, held = 0, breaks = 0, builds = 0;
    double beams = 0, total = 0;
    for (std::size_t k = 0; k < x.bands.size(); ++k) {
        const ExperimentBand& b = x.bands[k];
        INFO("band " << k << ": " << b.strain_begin << " .. " << b.strain_end);
        CHECK(b.strain_end >= 0.0005 * static_cast<double>(k + 1) - 1e-12);
        CHECK(b.strain_end < 0.0005 * static_cast<double>(k + 1) + 2.1e-6);  // one step (ε̇Δt = 2e-6) past the edge at most
        if (k > 0) CHECK(b.strain_begin == x.bands[k - 1].strain_end);
        CHECK(b.held_steps <= b.steps);
        CHECK(b.seconds > 0);
        steps += b.steps;
        held += b.held_steps;
        breaks += b.breaks;
        builds += b.neighbor_builds;
        beams += b.stages.beams;
        total += b.stages.total();
    }
    CHECK(x.bands.front().strain_begin == 0);
    // Broken beams re-admit their pairs to the Verlet list: the candidates grow with the breaks.
    CHECK(x.bands.back().contact_pairs > x.bands.front().contact_pairs);
    CHECK(steps == x.run.steps);
    CHECK(held == x.run.held_steps);
    CHECK(breaks == x.run.breaks);
    CHECK(builds == x.neighbor_builds);
    CHECK(beams == Approx(x.run.stages.beams).epsilon(1e-9));
    CHECK(total == Approx(x.run.stages.total()).epsilon(1e-9));
    CHECK(x.run.stages.monitor > 0);
}

TEST_CASE("the experiment benchmark refuses a band width that is not positive", "[loading][bench]") {
    Drop sink;
    ExperimentOptions options;
    options.band_strain = 0;
    CHECK_THROWS_WITH(bench_experiment(disordered(), adiabatic_config(), sink, options),
                      Catch::Contains("band strain"));
}
