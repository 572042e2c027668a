// The time step of physical mode (docs/model.md §5.4, §6.5): Δt is purely numerical there, so the
// run takes the automatic one, f_Δt = 0.6 of the stiffness bound. Checked the way §5.4 asks: the
// bonded, unloaded sample (no damping, no breaking) with small random velocities keeps kinetic +
// beam elastic energy to 5e-3 over 1e4 steps at that Δt, the excursion does not grow from the
// first 2e3 steps to 1e4 (no drift), and a Δt three times larger breaks the 5e-3, so the check
// can fail. (The excursion is a bounded O(Δt²) oscillation: ≈ 2e-3 at 0.6, ≈ 1.4e-2 at 1.8.)
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "beam/beam_set.hpp"
#include "beam/beam_stage.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/integrator.hpp"
#include "loading/loading_simulation.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

/// A small prepared sample (sedimented, contact-network beams), as a run would use.
const Sample& prepared_sample() {
    static const Sample s = [] {
        SampleParams p;
        p.particles = 400;
        return prepare_sample(p, BeamParams{}, 1);
    }();
    return s;
}

double beam_energy_of(const BeamSet& beams, const ParticleState& p) {
    double e = 0;
    for (const BeamRecord& r : beams.active())
        e += beam_energy(r.k, beam_deformation(p.x[r.i], p.x[r.j], rotation_matrix(p.q[r.i]), rotation_matrix(p.q[r.j]), r.frame, r.L0), r.L0)
                 .total();
    return e;
}

struct EnergyRun {
    double max_change = 0;  ///< max over the run of |E(t) − E(0)| / E(0)
    bool blew_up = false;
};

/// Free vibration of the whole sample (nothing clamped) from random velocities of 1e-4 c_b
/// and angular velocities of 1e-4 / τ0, beam damping off, no breaking, velocity Verlet at `dt`.
EnergyRun free_vibration(const Sample& s, double dt, int steps) {
    ParticleState p = make_particle_state(s, 1);
    BeamSet beams(s, p, BeamParams{});
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g(0, 1e-4);
    for (std::size_t q = 0; q < p.size(); ++q) {
        p.v[q] = {g(rng), g(rng), g(rng)};
        p.w[q] = {g(rng), g(rng), g(rng)};
    }
    ForceBuffers buffers(1, p.size());
    std::vector<BeamLaneOutput> out(1);
    BeamStageSettings settings;
    settings.beta = 0;
    settings.breaking = false;
    auto forces = [&] {
        buffers.clear(p, 0);
        beam_forces(beams, p, buffers, settings, out);
        buffers.reduce_and_clear(p, 0, p.size());
    };
    forces();
    const double e0 = kinetic_energy(p) + beam_energy_of(beams, p);
    EnergyRun r;
    for (int k = 0; k < steps; ++k) {
        half_kick_and_drift(p, dt, ActiveSet::all(1));
        forces();
        if (second_half_kick(p, dt, ActiveSet::all(1)) != -1) {
            r.blew_up = true;
            r.max_change = INFINITY;
            return r;
        }
        if (k % 10 == 9) {
            const double e = kinetic_energy(p) + beam_energy_of(beams, p);
            r.max_change = std::max(r.max_change, std::fabs(e - e0) / e0);
            if (!std::isfinite(e)) r.blew_up = true;
        }
    }
    return r;
}

}  // namespace

TEST_CASE("physical mode's automatic dt conserves energy to 5e-3 over 1e4 steps without drift, three times that dt does not",
          "[loading][energy]") {
    const Sample& s = prepared_sample();
    REQUIRE(s.size() > 300);
    RunConfig config;
    config.threads = 1;
    config.loading.time_mode = TimeMode::physical;
    config.loading.dt_auto = true;
    config.loading.wave_speed = WaveSpeedSource::affine;  // Δt is what is checked here
    const double dt = resolve_setup(s, config).time_scale.dt;
    CHECK(dt == Approx(stable_time_step(s, config.beams, config.contacts, config.loading.dt_factor)).epsilon(1e-12));
    const EnergyRun early = free_vibration(s, dt, 2000);
    const EnergyRun at_bound = free_vibration(s, dt, 10000);
    const EnergyRun too_large = free_vibration(s, 3 * dt, 10000);
    INFO("auto dt " << dt << " tau0: max relative energy change " << at_bound.max_change << " (first 2e3 steps "
                    << early.max_change << "); at 3 dt " << too_large.max_change
                    << (too_large.blew_up ? " (blew up)" : ""));
    CHECK_FALSE(at_bound.blew_up);
    CHECK(at_bound.max_change < 5e-3);
    CHECK(at_bound.max_change < 1.2 * early.max_change);
    CHECK(too_large.max_change > 5e-3);
}
