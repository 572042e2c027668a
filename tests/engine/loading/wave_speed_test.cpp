// The pulse measurement of c_L (docs/model.md §6.5) against the closed-form wave speed of a
// simple-cubic lattice, and the physical time mode built on it: t_c = (D0/2)/c_L in steps and
// ε̇ = strain_per_tc / t_c from the measured c_L.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "lattice_samples.hpp"
#include "loading/loading_simulation.hpp"
#include "loading/wave_speed.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;
using rockdem::testing::LatticeSpec;
using rockdem::testing::lattice_sample;

namespace {
constexpr double kPi = 3.14159265358979323846;

RunConfig column_config() {
    RunConfig c;
    c.threads = 1;
    c.loading.clamp_thickness = 1.5;  // one lattice layer top and bottom
    return c;
}

/// A long simple-cubic column: nz layers of nx·ny unit spheres, spacing a, beams along the axes.
LatticeSpec column(int nx, int nz) {
    LatticeSpec spec;
    spec.nx = spec.ny = nx;
    spec.nz = nz;
    spec.spacing = 2.2;
    return spec;
}

/// Long-wavelength P-wave speed of the lattice. A plane wave along z moves every particle of a
/// layer alike, so the x and y beams join particles with equal displacements: they neither
/// stretch nor shear, no lateral strain couples in (Poisson coupling zero), and each column is
/// a chain of masses m and springs k_a = E_b π r_b²/a: c = a √(k_a/m). (Its dispersion,
/// ω = 2√(k_a/m) sin(qa/2), slows the pulse's frequencies ω ≲ 2π/200 τ0 by < 0.1 %.)
double lattice_wave_speed(const LatticeSpec& spec) {
    const double a = spec.spacing, r = spec.r_min;
    const double k_a = kPi * r * r / a, m = 4.0 / 3.0 * kPi * r * r * r;
    return a * std::sqrt(k_a / m);
}
}  // namespace

TEST_CASE("half-sine pulse: speed integrates to displacement, ends at rest at its final displacement",
          "[loading][wave]") {
    const HalfSinePulse p{200, 0.01};
    double u = 0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) u += p.speed((k + 0.5) * 200.0 / n) * 200.0 / n;
    CHECK(u == Approx(0.01).epsilon(1e-6));
    CHECK(p.displacement(100) == Approx(0.005));
    CHECK(p.displacement(250) == 0.01);
    CHECK(p.speed(250) == 0);
    CHECK(p.speed(100) == Approx(0.01 * kPi / 400));
}

TEST_CASE("rise time interpolates the last upward crossing before the peak", "[loading][wave]") {
    // Samples at t = dt, 2dt, ...: a precursor crosses the level and falls back; the front
    // that leads to the peak crosses it between samples 5 and 6.
    const std::vector<double> s = {0, 0.3, 0.05, 0, 0, 0.1, 0.5, 1.0, 0.6};
    CHECK(rise_time(s, 7, 0.2, 0.5) == Approx(0.5 * (6 + 0.25)));
    // Above the level from the first sample: interpolated from rest at t = 0.
    CHECK(rise_time(std::vector<double>{0.4, 1.0}, 1, 0.2, 1.0) == Approx(0.5));
}

TEST_CASE("measured wave speed of a simple-cubic column matches the closed form a sqrt(k_a/m)", "[loading][wave]") {
    const LatticeSpec spec = column(2, 300);
    const Sample s = lattice_sample(spec);
    const WaveSpeed w = measure_wave_speed(s, column_config());
    const double expected = lattice_wave_speed(spec);
    INFO("c_L " << w.c_l << " (closed form " << expected << "), arrival " << w.arrival_time << " tau0 = "
                << w.arrival_steps << " steps of " << w.dt << ", path " << w.path << ", H_s " << w.height
                << ", pulse " << w.pulse_duration << ", steps " << w.steps_run << ", top/bottom 10 % at " << w.top_time
                << " / " << w.bottom_time << ", peaks " << w.top_peak << " / " << w.bottom_peak);
    CHECK(w.c_l == Approx(expected).epsilon(0.05));
    // The wave is timed from the midpoints of the top clamp's beams to the bottom clamp's
    // particles, (nz − 1.5) a; H_s also counts the rigid clamps' radii.
    CHECK(w.path == Approx((spec.nz - 1.5) * spec.spacing).epsilon(1e-9));
    CHECK(w.height == Approx((spec.nz - 1) * spec.spacing + 2).epsilon(1e-9));
    CHECK(w.pulse_duration == 200);
    CHECK(w.dt == Approx(stable_time_step(s, BeamParams{}, ContactParams{}, LoadingParams{}.dt_factor)));
    // A rigid bottom doubles the incident pulse: the bottom's first peak is about twice the top's.
    CHECK(w.bottom_peak == Approx(2 * w.top_peak).epsilon(0.1));
    // Stopped soon after the first peak at the bottom (arrival + T/2), not at the step cap.
    CHECK(w.steps_run * w.dt < w.top_time + w.arrival_time + w.pulse_duration);
}

TEST_CASE("wave speed of a wide simple-cubic block is the same chain speed: no Poisson coupling",
          "[loading][wave]") {
    const LatticeSpec spec = column(4, 160);
    const WaveSpeed w = measure_wave_speed(lattice_sample(spec), column_config());
    INFO("c_L " << w.c_l << " arrival " << w.arrival_time << " pulse " << w.pulse_duration);
    CHECK(w.c_l == Approx(lattice_wave_speed(spec)).epsilon(0.05));
}

TEST_CASE("the arrival is referenced to the pulse's own rise: c_L does not depend on the pulse length",
          "[loading][wave]") {
    // Timing the bottom's 10 % from the pulse start alone would add the pulse's rise to 10 %
    // (0.032 T) to the travel time: 6.4 τ0 for T = 200 τ0, 2 % of this column's 340 τ0.
    // What remains is the chain's dispersion acting on the 10 % point: ±0.3 % for T = 200 and
    // 50 τ0 (the engine's column reproduces a hand-written 1D mass–spring chain to all printed
    // digits). With beam damping the front would also smear, σ_t² = β x/c, and a 50 τ0 pulse
    // came out 1 % fast: the measurement runs undamped.
    const LatticeSpec spec = column(2, 200);
    const Sample s = lattice_sample(spec);
    const WaveSpeed a = measure_wave_speed(s, column_config(), WavePulse{200, 1e-5});
    const WaveSpeed b = measure_wave_speed(s, column_config(), WavePulse{50, 1e-5});
    INFO("T = 200: c_L " << a.c_l << " bottom 10 % at " << a.bottom_time << "; T = 50: c_L " << b.c_l
                         << " bottom 10 % at " << b.bottom_time);
    CHECK(b.c_l == Approx(a.c_l).epsilon(0.01));
    // Unreferenced, path / bottom_time, the two pulses would disagree by 2 %.
    CHECK(b.path / b.bottom_time > 1.015 * a.path / a.bottom_time);
    CHECK(a.c_l == Approx(lattice_wave_speed(spec)).epsilon(0.01));
    CHECK(b.c_l == Approx(lattice_wave_speed(spec)).epsilon(0.01));
}

TEST_CASE("a bad pulse is rejected", "[loading][wave]") {
    const Sample s = lattice_sample(column(2, 20));
    CHECK_THROWS_WITH(measure_wave_speed(s, column_config(), WavePulse{0, 1e-5}), Catch::Contains("pulse duration"));
    CHECK_THROWS_WITH(measure_wave_speed(s, column_config(), WavePulse{200, 0.5}), Catch::Contains("pulse amplitude"));
}

TEST_CASE("physical time mode takes dt from the stable bound and t_c and the rate from the measured c_L",
          "[loading][wave]") {
    LatticeSpec spec;  // a jittered, polydisperse block: measured and affine c_L differ
    spec.nx = spec.ny = 5, spec.nz = 40;
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = 5;
    const Sample s = lattice_sample(spec);
    RunConfig config;
    config.threads = 1;
    config.loading.clamp_thickness = 2.5;
    config.loading.time_mode = TimeMode::physical;
    config.loading.dt_auto = true;
    config.analysis.tc_auto = true;
    config.loading.strain_per_tc = 4.5e-6;
    const TimeScale t = resolve_setup(s, config).time_scale;
    const WaveSpeed w = measure_wave_speed(s, config);
    const double half_d = 0.5 * s.diameter;
    INFO("c_L " << t.wave_speed << " (affine " << t.wave_speed_affine << "), dt " << t.dt << ", t_c " << t.tc_steps
                << " steps, rate " << t.strain_per_step << ", Q_H " << t.q_h);
    CHECK(t.dt == Approx(stable_time_step(s, config.beams, config.contacts, config.loading.dt_factor)).epsilon(1e-12));
    CHECK(t.wave_speed == Approx(w.c_l).epsilon(1e-12));
    CHECK(t.wave.c_l == Approx(w.c_l).epsilon(1e-12));
    // The measurement, not the bound (1.6 % apart on this block).
    CHECK(std::fabs(t.wave_speed / t.wave_speed_affine - 1) > 5e-3);
    CHECK(t.tc_steps * t.dt * t.wave_speed == Approx(half_d).epsilon(1e-12));
    CHECK(t.crossing_steps == Approx(t.tc_steps).epsilon(1e-12));
    CHECK(t.strain_per_step == Approx(config.loading.strain_per_tc / t.tc_steps).epsilon(1e-12));
    CHECK(t.q_h == Approx(t.strain_per_step / t.dt * w.height / t.wave_speed).epsilon(1e-12));
    CHECK(t.ramp_steps == static_cast<int64_t>(std::ceil(2 * w.height / t.wave_speed / t.dt)));  // T_ramp = 2 H_s / c_L

    // A t_c that is given is kept; the rate still follows the crossing time.
    RunConfig fixed = config;
    fixed.analysis.tc_auto = false;
    fixed.analysis.tc = 600;
    const TimeScale f = resolve_setup(s, fixed).time_scale;
    CHECK(f.tc_steps == 600);
    CHECK(f.strain_per_step == Approx(t.strain_per_step).epsilon(1e-12));

    // The affine choice skips the measurement and uses the upper bound.
    RunConfig affine = config;
    affine.loading.wave_speed = WaveSpeedSource::affine;
    const TimeScale a = resolve_setup(s, affine).time_scale;
    CHECK(a.wave.c_l == 0);
    CHECK(a.wave_speed == Approx(estimated_wave_speed(s, config.beams, 1.0)).epsilon(1e-12));
    CHECK(a.tc_steps * a.dt * a.wave_speed == Approx(half_d).epsilon(1e-12));

    // Literal mode: the paper's 25 steps and ε̇Δt, c_L still measured for Q_H.
    RunConfig literal = config;
    literal.loading.time_mode = TimeMode::literal;
    const TimeScale l = resolve_setup(s, literal).time_scale;
    CHECK(l.tc_steps == 25);
    CHECK(l.strain_per_step == Approx(1.8e-7));
    CHECK(l.wave_speed == Approx(w.c_l).epsilon(1e-12));
    CHECK(l.q_h == Approx(1.8e-7 / l.dt * w.height / w.c_l).epsilon(1e-12));
}

TEST_CASE("run_loading reports the time scales it ran with", "[loading][wave]") {
    LatticeSpec spec;
    spec.nx = spec.ny = 5, spec.nz = 10;
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = 9;
    const Sample s = lattice_sample(spec);
    RunConfig config;
    config.threads = 1;
    config.loading.clamp_thickness = 2.5;
    config.loading.time_mode = TimeMode::physical;
    config.loading.dt_auto = true;
    config.analysis.tc_auto = true;
    config.loading.strain_per_tc = 4e-4;  // fast: the test only reads the record
    config.loading.max_strain = 2e-4;
    NullSink sink;
    const LoadingResult r = run_loading(s, config, sink);
    const TimeScale t = resolve_setup(s, config).time_scale;
    CHECK(r.time_scale.dt == t.dt);
    CHECK(r.time_scale.wave_speed == t.wave_speed);
    CHECK(r.time_scale.wave_speed_affine == t.wave_speed_affine);
    CHECK(r.time_scale.tc_steps == t.tc_steps);
    CHECK(r.time_scale.crossing_steps == t.crossing_steps);
    CHECK(r.time_scale.q_h == t.q_h);
    CHECK(r.time_scale.strain_per_step == t.strain_per_step);
    CHECK(r.time_scale.ramp_steps == t.ramp_steps);
    CHECK(r.time_scale.wave.arrival_steps == t.wave.arrival_steps);
    CHECK(r.time_scale.wave.c_l > 0);
}

TEST_CASE("physical mode rejects a strain per t_c out of range with the field name", "[loading][wave]") {
    const Sample s = lattice_sample(column(2, 20));
    RunConfig config = column_config();
    config.loading.time_mode = TimeMode::physical;
    config.loading.strain_per_tc = 0;
    CHECK_THROWS_WITH(resolve_setup(s, config), Catch::Contains("loading.strain_per_tc"));
    config.loading.strain_per_tc = 0.5;
    CHECK_THROWS_WITH(resolve_setup(s, config), Catch::Contains("loading.strain_per_tc"));
}
