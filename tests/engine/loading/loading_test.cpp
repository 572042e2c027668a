// Strain-controlled compression (docs/model.md §6) on hand-built lattices: the closed-form
// strength and stiffness of a simple-cubic lattice, the life cycle of a disordered sample
// (linear start, peak, drop), the event stream, cancellation, non-finite detection, and
// determinism per thread count (state hash).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lattice_samples.hpp"
#include "loading/loading_simulation.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;
using rockdem::testing::LatticeSpec;
using rockdem::testing::lattice_sample;

namespace {
constexpr double kPi = 3.14159265358979323846;

/// Keeps everything; checks the per-call ordering guarantee on the way.
struct RecordingSink final : EventSink {
    std::vector<BreakEvent> breaks;
    std::vector<CurvePoint> curve;
    std::vector<Progress> progress;
    int break_calls = 0;
    void on_breaks(std::span<const BreakEvent> events) override {
        ++break_calls;
        REQUIRE(!events.empty());
        for (std::size_t k = 1; k < events.size(); ++k) {
            CHECK(events[k - 1].beam_id < events[k].beam_id);
            CHECK(events[k].step == events[0].step);
        }
        if (!breaks.empty()) CHECK(events[0].step > breaks.back().step);
        breaks.insert(breaks.end(), events.begin(), events.end());
    }
    void on_curve(const CurvePoint& p) override { curve.push_back(p); }
    void on_progress(const Progress& p) override { progress.push_back(p); }
};

RunConfig lattice_config() {
    RunConfig c;
    c.threads = 1;
    c.loading.clamp_thickness = 1.5;  // one lattice layer top and bottom
    c.loading.ramp_steps = 1000;
    c.loading.strain_rate_per_step = 2e-7;
    c.loading.curve_interval = 1;
    c.loading.max_strain = 0.006;
    return c;
}
}  // namespace

TEST_CASE("simple-cubic lattice: stiffness and strength match the column model", "[loading]") {
    // nx·ny columns of nz−1 beams in series between rigid clamps. Quasi-statically every
    // column beam carries the strain u/((nz−1)a) of the top displacement u = ε H_s, so
    //   σ = (E π r_b² / a²) · ε H_s / ((nz−1) a),   ε_c = ε_th (nz−1) a / H_s,   σ_c = E π r_b² ε_th / a².
    LatticeSpec spec;
    const Sample s = lattice_sample(spec);
    const RunConfig config = lattice_config();
    RecordingSink sink;
    const LoadingResult r = run_loading(s, config, sink);
    const double a = spec.spacing, H = (spec.nz - 1) * a + 2, L_free = (spec.nz - 1) * a;
    const double sigma_c = kPi * config.beams.eps_th / (a * a);
    const double eps_c = config.beams.eps_th * L_free / H;
    const auto peak = std::max_element(sink.curve.begin(), sink.curve.end(),
                                       [](const CurvePoint& x, const CurvePoint& y) { return x.stress < y.stress; });
    INFO("peak " << peak->stress << " at " << peak->strain << "; closed form " << sigma_c << " at " << eps_c);
    CHECK(peak->stress == Approx(sigma_c).epsilon(0.05));
    CHECK(peak->strain == Approx(eps_c).epsilon(0.05));
    // Stiffness at half the peak strain.
    const auto half = std::find_if(sink.curve.begin(), sink.curve.end(),
                                   [&](const CurvePoint& p) { return p.strain >= eps_c / 2; });
    REQUIRE(half != sink.curve.end());
    CHECK(half->stress / half->strain == Approx(sigma_c / eps_c).epsilon(0.05));
    // The first break happens at the peak and is a stretch (compression) break.
    REQUIRE(!sink.breaks.empty());
    CHECK(r.first_break_strain == Approx(eps_c).epsilon(0.05));
    CHECK(sink.breaks.front().mode == BreakMode::stretch);
    CHECK(sink.breaks.front().axial_strain < 0);
    CHECK(sink.breaks.front().energy == Approx(0.5 * kPi / a * std::pow(config.beams.eps_th * a, 2)).epsilon(0.05));
    CHECK(r.breaks == static_cast<int64_t>(sink.breaks.size()));
    CHECK(r.beams == static_cast<int64_t>(s.bonds.size()));
}

TEST_CASE("disordered bonded sample: linear start, a peak, a drop", "[loading]") {
    LatticeSpec spec;
    spec.nx = 5, spec.ny = 5, spec.nz = 12;  // 300 polydisperse particles, jittered
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = 5;
    const Sample s = lattice_sample(spec);
    RunConfig config;
    config.threads = 1;
    config.loading.clamp_thickness = 2.5;
    config.loading.strain_rate_per_step = 2e-6;
    config.loading.ramp_steps = -1;  // 2 H_s / c_L
    config.loading.curve_interval = 10;
    RecordingSink sink;
    const LoadingResult r = run_loading(s, config, sink);
    const auto peak = *std::max_element(sink.curve.begin(), sink.curve.end(),
                                        [](const CurvePoint& x, const CurvePoint& y) { return x.stress < y.stress; });
    INFO("steps " << r.steps << " peak " << peak.stress << " at " << peak.strain << " (smoothed " << r.peak_stress
                  << " at " << r.peak_strain << ") first break " << r.first_break_strain << " breaks " << r.breaks
                  << " stop " << r.stop_reason);
    CHECK((r.stop_reason == "stress_dropped" || r.stop_reason == "three_peak_strain"));
    CHECK(r.time_scale.ramp_steps > 0);
    CHECK(r.peak_stress > 0);
    CHECK(r.peak_stress <= peak.stress);
    CHECK(r.first_break_strain > 0);
    CHECK(r.first_break_strain <= peak.strain);
    CHECK(r.breaks > 30);
    // Linear start: secant moduli at ε_c/4 and ε_c/2 agree within 10 %.
    auto at = [&](double eps) {
        return *std::find_if(sink.curve.begin(), sink.curve.end(), [&](const CurvePoint& p) { return p.strain >= eps; });
    };
    const CurvePoint q = at(peak.strain / 4), h = at(peak.strain / 2);
    CHECK(q.stress / q.strain == Approx(h.stress / h.strain).epsilon(0.10));
    // The drop: the last stretch of the curve lies far below the peak.
    double tail = 0;
    for (std::size_t k = sink.curve.size() - 20; k < sink.curve.size(); ++k) tail += sink.curve[k].stress / 20;
    CHECK(tail < 0.5 * peak.stress);
    // Progress: phase loading, ends at 1.
    REQUIRE(!sink.progress.empty());
    CHECK(sink.progress.back().fraction == 1.0);
    // ... and only there: the bar neither jumps ahead during the ramp nor claims the end early.
    CHECK(sink.progress[sink.progress.size() - 2].fraction < 1.0);
    for (const Progress& p : sink.progress)
        if (p.strain <= peak.strain) CHECK(p.fraction <= 0.6);
    for (std::size_t k = 1; k < sink.progress.size(); ++k) {
        CHECK(sink.progress[k].fraction >= sink.progress[k - 1].fraction);
        CHECK(sink.progress[k].step > sink.progress[k - 1].step);
    }
    CHECK(sink.progress.back().phase == Phase::loading);
    // Curve bookkeeping: broken count is cumulative, energies are sane.
    for (std::size_t k = 1; k < sink.curve.size(); ++k) CHECK(sink.curve[k].broken >= sink.curve[k - 1].broken);
    CHECK(sink.curve.back().broken == r.breaks);
    CHECK(sink.curve.back().beam_energy >= 0);
    CHECK(r.breaks == static_cast<int64_t>(sink.breaks.size()));
}

namespace {
Sample disordered_sample() {
    LatticeSpec spec;
    spec.nx = 5, spec.ny = 5, spec.nz = 10;
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = 9;
    return lattice_sample(spec);
}

struct Probe {
    uint64_t hash;
    int64_t broken;
    std::vector<Vec3> x;
};
Probe run_steps(const Sample& s, int threads, int steps) {
    RunConfig config;
    config.threads = threads;
    config.loading.clamp_thickness = 2.5;
    config.loading.strain_rate_per_step = 1e-5;
    config.loading.ramp_steps = 100;
    LoadingSetup setup = resolve_setup(s, config);
    LoadingSimulation sim(s, config, setup);
    NullSink sink;
    for (int k = 0; k < steps; ++k) sim.step(sink);
    return {sim.state_hash(), sim.broken(), sim.particles().x};
}
}  // namespace

TEST_CASE("runs are bit-identical for a given thread count", "[loading][determinism]") {
    const Sample s = disordered_sample();
    const Probe one_a = run_steps(s, 1, 500), one_b = run_steps(s, 1, 500);
    const Probe two_a = run_steps(s, 2, 500), two_b = run_steps(s, 2, 500);
    REQUIRE(one_a.broken > 0);  // the window includes breaking and contacts
    CHECK(one_a.hash == one_b.hash);
    CHECK(two_a.hash == two_b.hash);
    // 1 vs 2 threads differ at most by summation order: same physics to round-off scale.
    double worst = 0;
    for (std::size_t p = 0; p < one_a.x.size(); ++p) worst = std::max(worst, norm(one_a.x[p] - two_a.x[p]));
    CHECK(worst < 1e-3);
}

TEST_CASE("a cancelled run throws Cancelled between steps", "[loading]") {
    const Sample s = disordered_sample();
    RunConfig config;
    config.threads = 1;
    config.loading.clamp_thickness = 2.5;
    CancelFlag flag{true};
    NullSink sink;
    CHECK_THROWS_AS(run_loading(s, config, sink, &flag), Cancelled);
}

TEST_CASE("an unstable time step ends the run with NonFiniteError naming step and particle", "[loading]") {
    const Sample s = disordered_sample();
    RunConfig config;
    config.threads = 1;
    config.loading.clamp_thickness = 2.5;
    config.loading.dt = 10;  // the largest the configuration allows, far above the §5.4 bound
    config.loading.strain_rate_per_step = 1e-6;
    config.loading.max_strain = 0.5;
    config.beams.eps_th = 1;  // as unbreakable as allowed: a breaking beam would stop the blow-up
    config.beams.theta_th_deg = 180;
    config.loading.ramp_steps = 0;
    NullSink sink;
    try {
        run_loading(s, config, sink);
        FAIL("no exception");
    } catch (const NonFiniteError& e) {
        CHECK(e.step > 0);
        CHECK(e.particle >= 0);
        CHECK(e.particle < static_cast<int64_t>(s.size()));
        CHECK(std::string(e.what()).find("step " + std::to_string(e.step)) != std::string::npos);
    }
}

TEST_CASE("invalid loading parameters are rejected with the field name", "[loading]") {
    const Sample s = disordered_sample();
    RunConfig config;
    config.loading.dt = -1;
    NullSink sink;
    CHECK_THROWS_WITH(run_loading(s, config, sink), Catch::Contains("loading.dt"));
    config = RunConfig{};
    config.loading.strain_rate_per_step = 0;
    CHECK_THROWS_WITH(run_loading(s, config, sink), Catch::Contains("loading.strain_rate_per_step"));
    config = RunConfig{};
    config.loading.clamp_thickness = 1000;
    CHECK_THROWS_WITH(run_loading(s, config, sink), Catch::Contains("clamp_thickness"));
}

TEST_CASE("wave-speed estimate of a simple-cubic lattice is the chain speed a sqrt(k_a/m)", "[loading]") {
    // Only the z beams stretch under a uniform ε_zz; lateral beams are transverse to z with
    // n_z = 0 and contribute nothing: c² = (nz−1)/nz · k_a a² / m.
    LatticeSpec spec;
    const Sample s = lattice_sample(spec);
    const double a = spec.spacing, k_a = kPi / a, m = 4.0 / 3.0 * kPi;
    const double expected = std::sqrt((spec.nz - 1.0) / spec.nz * k_a * a * a / m);
    CHECK(estimated_wave_speed(s, BeamParams{}, 1.0) == Approx(expected).epsilon(1e-12));
    // The platen ramp of §6.2 is T_ramp = 2 H_s / c_L.
    RunConfig config = lattice_config();
    config.loading.ramp_steps = -1;
    const LoadingSetup setup = resolve_setup(s, config);
    const double H = (spec.nz - 1) * a + 2;
    CHECK(setup.time_scale.ramp_steps == static_cast<int64_t>(std::ceil(2 * H / expected / config.loading.dt)));
    // Physical time mode (§6.5) on the affine c_L: ε̇Δt = 4.5e-6 Δt c_L / (D0/2).
    config.loading.time_mode = TimeMode::physical;
    config.loading.wave_speed = WaveSpeedSource::affine;
    CHECK(resolve_setup(s, config).time_scale.strain_per_step ==
          Approx(4.5e-6 * config.loading.dt * expected / (0.5 * s.diameter)).epsilon(1e-12));
}
