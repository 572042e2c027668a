// The pulse measurement of the P-wave speed c_L (docs/model.md §6.5). The bonded, unloaded sample
// sits between its clamps; the top clamp makes one half-sine velocity pulse (a smooth step of
// its displacement), which launches a compressive stress pulse σ ≈ ρ_eff c_L v(t) downwards;
// the bottom clamp's force is recorded until the pulse's first peak there has passed.
//
// What is timed. t_arrival = (pulse start → 10 % of the first peak of σ_bottom) minus (pulse
// start → 10 % of the first peak of σ_top). σ_top is the force of the free particles on the
// moving clamp, so it is the pulse as the sample receives it; both times are read the same way
// from the same kind of signal (the force across a clamp interface), so the pulse's own rise
// (0.032 T to 10 % of a half-sine) and the lag of the boundary beams cancel, and t_arrival is the
// travel time between the two interfaces. The distance travelled is therefore the distance
// between the interfaces (ClampInterfaces), not H_s: the clamps are rigid, a wave crosses them
// in no time, and H_s would add both clamp thicknesses to the path (≈ 7 % at N = 2000).
//
// Contacts, breaking and beam damping are off: the sample is unloaded, so unbonded pairs only
// touch where the packing overlaps without a beam, and such a pair would push the sample from
// the first step and bury the 1e-5 pulse; beams carry the wave. Damping (Kelvin–Voigt, β)
// hardly changes the speed (by (ωβ)² ≈ 1e-5) but smears the front diffusively, σ_t² = β x/c,
// which moves its 10 % point earlier (measured on a lattice column: c_L 1 % high for a 50 τ0
// pulse); the elastic speed is the one that defines the crossing time.
#include "loading/wave_speed.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "loading/loading_simulation.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

namespace {
/// The arrival at the bottom is read once σ_bottom has risen to this share of the top's first
/// peak (a rigid wall doubles the incident stress, so the real peak is ≈ 2×) and fallen back
/// to half its maximum: the first peak is past. Keeps early scattered precursors from counting.
constexpr double kPeakGate = 0.25;
constexpr double kPeakPassed = 0.5;
constexpr double kLevel = 0.1;  ///< t_arrival at 10 % of the first peak (§6.5)
/// Give up when the front has not arrived within this many affine crossing times (c_L would be
/// below a tenth of its upper bound: the clamps are not connected through the network).
constexpr double kMaxAffineCrossings = 10;
}  // namespace

ClampInterfaces clamp_interfaces(const LoadingSimulation& sim) {
    const ParticleState& p = sim.particles();
    double top_w = 0, top_z = 0, bottom_w = 0, bottom_z = 0;
    for (const BeamRecord& r : sim.beams().active()) {
        const ParticleKind ki = p.kind[r.i], kj = p.kind[r.j];
        if ((ki == ParticleKind::free) == (kj == ParticleKind::free)) continue;  // free–free or clamp–clamp
        const Vec3 d = p.x[r.j] - p.x[r.i];
        const double nz = d.z / norm(d);
        const double w = r.k.k_a * nz * nz;
        const bool i_clamped = ki != ParticleKind::free;
        const ParticleKind clamp = i_clamped ? ki : kj;
        if (clamp == ParticleKind::top_clamp) {
            top_w += w;
            top_z += w * 0.5 * (p.x[r.i].z + p.x[r.j].z);
        } else {
            bottom_w += w;
            bottom_z += w * p.x[i_clamped ? r.i : r.j].z;
        }
    }
    if (!(top_w > 0) || !(bottom_w > 0))
        throw std::invalid_argument("wave speed: no beam joins a free particle to the " +
                                    std::string(top_w > 0 ? "bottom" : "top") + " clamp along z");
    return {top_z / top_w, bottom_z / bottom_w};
}

double rise_time(const std::vector<double>& series, std::size_t peak, double level, double dt) {
    if (series.empty()) return 0;
    std::size_t k = std::min(peak, series.size() - 1);
    while (k > 0 && series[k - 1] >= level) --k;
    // Sample k sits at time (k + 1) dt; before the first sample (time 0) the sample is at rest.
    const double a = k > 0 ? series[k - 1] : 0.0, b = series[k];
    if (!(b > a)) return dt * static_cast<double>(k + 1);
    return dt * (static_cast<double>(k) + std::clamp((level - a) / (b - a), 0.0, 1.0));
}

WaveSpeed measure_wave_speed(const Sample& sample, const RunConfig& config, const WavePulse& pulse,
                             const CancelFlag* cancel) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    if (!(pulse.duration > 0) || !std::isfinite(pulse.duration))
        throw std::invalid_argument("wave speed: pulse duration " + std::to_string(pulse.duration) + " must be > 0");
    if (!(pulse.amplitude > 0) || !(pulse.amplitude < 1e-2))
        throw std::invalid_argument("wave speed: pulse amplitude " + std::to_string(pulse.amplitude) +
                                    " must be in (0, 1e-2)");
    if (sample.size() == 0 || sample.bonds.empty()) throw std::invalid_argument("sample has no particles or no beams");

    LoadingSetup setup;
    // The wave speed does not depend on Δt (numerical dispersion at the pulse's frequencies is
    // O((ωΔt)²) ≈ 1e-5), so the measurement runs at the automatic Δt whatever the run uses.
    setup.time_scale.dt = stable_time_step(sample, config.beams, config.contacts, config.loading.dt_factor) * std::sqrt(config.sample.density);
    setup.time_scale.strain_per_step = 0;
    setup.time_scale.ramp_steps = 0;
    setup.lanes = config.threads > 0 ? config.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    setup.curve_interval = INT_MAX;
    setup.progress_interval = INT_MAX;
    setup.breaking = false;
    setup.contacts = false;
    RunConfig elastic = config;
    elastic.beams.damping = 0;
    LoadingSimulation sim(sample, elastic, setup);

    WaveSpeed w;
    w.dt = setup.time_scale.dt;
    w.height = sim.clamps().height();
    w.path = clamp_interfaces(sim).distance();
    const double c_affine = estimated_wave_speed(sample, config.beams, config.sample.density);
    const double affine_crossing = w.path / c_affine;
    w.pulse_duration = std::min(pulse.duration, affine_crossing);
    const HalfSinePulse shape{w.pulse_duration, pulse.amplitude * w.height};
    const int64_t max_steps =
        static_cast<int64_t>(std::ceil((kMaxAffineCrossings * affine_crossing + 2 * w.pulse_duration) / w.dt));

    std::vector<double> top, bottom;
    top.reserve(static_cast<std::size_t>(std::min<int64_t>(max_steps, 1 << 22)));
    bottom.reserve(top.capacity());
    NullSink sink;
    std::size_t top_peak = 0, bottom_peak = 0;
    bool passed = false;
    for (int64_t k = 1; k <= max_steps && !passed; ++k) {
        if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
        const double t = static_cast<double>(k) * w.dt;
        sim.prescribe_top_clamp(shape.displacement(t), shape.speed(t));
        sim.step(sink);
        top.push_back(sim.stress_top());
        bottom.push_back(sim.stress_bottom());
        const std::size_t i = top.size() - 1;
        if (t <= w.pulse_duration && top[i] > top[top_peak]) top_peak = i;
        if (bottom[i] > bottom[bottom_peak]) bottom_peak = i;
        passed = t > w.pulse_duration && bottom[bottom_peak] > kPeakGate * top[top_peak] &&
                 bottom[i] < kPeakPassed * bottom[bottom_peak];
    }
    w.steps_run = static_cast<int64_t>(top.size());
    if (!passed)
        throw std::invalid_argument("wave speed: the pulse did not reach the bottom clamp within " +
                                    std::to_string(max_steps) + " steps (c_L below a tenth of its affine bound " +
                                    std::to_string(c_affine) + ")");
    w.top_peak = top[top_peak];
    w.bottom_peak = bottom[bottom_peak];
    w.top_time = rise_time(top, top_peak, kLevel * w.top_peak, w.dt);
    w.bottom_time = rise_time(bottom, bottom_peak, kLevel * w.bottom_peak, w.dt);
    w.arrival_time = w.bottom_time - w.top_time;
    if (!(w.arrival_time > 0))
        throw std::invalid_argument("wave speed: the bottom clamp felt the pulse before the top (arrival " +
                                    std::to_string(w.arrival_time) + " τ0)");
    w.arrival_steps = w.arrival_time / w.dt;
    w.c_l = w.path / w.arrival_time;
    w.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return w;
}

}  // namespace rockdem
