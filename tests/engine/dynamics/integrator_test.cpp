// Velocity Verlet with quaternions (docs/model.md §5.3) and energy conservation of an undamped
// bonded sample (§3.10 iv) at the §5.4 time step.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "beam/beam_set.hpp"
#include "beam/beam_stage.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/integrator.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {
constexpr double kPi = 3.14159265358979323846;

/// A jittered simple-cubic lattice of polydisperse spheres (R in [1, 2]) bonded along lattice
/// edges: a small disordered bonded solid for dynamics tests.
Sample bonded_lattice(int nx, int ny, int nz, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2), radius(1.0, 2.0);
    Sample s;
    const double a = 3.5;
    auto id = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                s.position.push_back({a * i + jitter(rng), a * j + jitter(rng), a * k + jitter(rng)});
                s.radius.push_back(radius(rng));
            }
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (i + 1 < nx) s.bonds.push_back({id(i, j, k), id(i + 1, j, k)});
                if (j + 1 < ny) s.bonds.push_back({id(i, j, k), id(i, j + 1, k)});
                if (k + 1 < nz) s.bonds.push_back({id(i, j, k), id(i, j, k + 1)});
            }
    return s;
}

double total_beam_energy(const BeamSet& beams, const ParticleState& p) {
    double e = 0;
    for (const BeamRecord& r : beams.active())
        e += beam_energy(r.k, beam_deformation(p.x[r.i], p.x[r.j], rotation_matrix(p.q[r.i]), rotation_matrix(p.q[r.j]), r.frame, r.L0), r.L0)
                 .total();
    return e;
}

/// Relative energy excursion max|E(t) − E(0)|/E(0) of a free vibration over `steps` steps.
double energy_excursion(double dt, int steps, int lanes) {
    const Sample s = bonded_lattice(4, 4, 4, 3);
    ParticleState p = make_particle_state(s, 1);
    BeamSet beams(s, p, BeamParams{});
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g(0, 1e-4);
    for (std::size_t q = 0; q < p.size(); ++q) {
        p.v[q] = {g(rng), g(rng), g(rng)};
        p.w[q] = Vec3{g(rng), g(rng), g(rng)} * 0.5;
    }
    ForceBuffers buffers(lanes, p.size());
    std::vector<BeamLaneOutput> out(lanes);
    BeamStageSettings settings;
    settings.beta = 0;
    settings.breaking = false;
    auto forces = [&] {
        for (int l = 0; l < lanes; ++l) buffers.clear(p, l);
        beam_forces(beams, p, buffers, settings, out);
        buffers.reduce_and_clear(p, 0, p.size());
    };
    forces();
    const double e0 = kinetic_energy(p) + total_beam_energy(beams, p);
    double worst = 0;
    for (int k = 0; k < steps; ++k) {
        half_kick_and_drift(p, dt, ActiveSet::all(lanes));
        forces();
        REQUIRE(second_half_kick(p, dt, ActiveSet::all(lanes)) == -1);
        if (k % 10 == 9) worst = std::max(worst, std::fabs(kinetic_energy(p) + total_beam_energy(beams, p) - e0) / e0);
    }
    return worst;
}
}  // namespace

TEST_CASE("undamped bonded sample keeps its energy to 1e-3 over 1e4 steps at the default dt", "[dynamics][energy]") {
    CHECK(energy_excursion(0.1, 10000, 1) < 1e-3);
}

TEST_CASE("Verlet energy error is bounded and of second order in dt (no drift)", "[dynamics][energy]") {
    // At f_Δt = 0.3 of the §5.4 bound, where Δt² dominates the error, the excursion is a bounded
    // O(Δt²) oscillation, not a drift: 10× more steps do not grow it, and halving Δt divides it by 4.
    const Sample s = bonded_lattice(4, 4, 4, 3);
    const double dt = stable_time_step(s, BeamParams{}, ContactParams{}, 0.3);
    const double short_run = energy_excursion(dt, 1000, 1);
    const double long_run = energy_excursion(dt, 10000, 1);
    const double half_dt = energy_excursion(dt / 2, 2000, 1);
    INFO("dt " << dt << ": " << short_run << " (1e3 steps), " << long_run << " (1e4), " << half_dt << " (dt/2)");
    CHECK(long_run < 1.05 * short_run);
    CHECK(short_run / half_dt == Approx(4).epsilon(0.15));
    CHECK(long_run < 1e-2);
}

TEST_CASE("a free spinning sphere's orientation follows exp(omega t) exactly", "[dynamics]") {
    Sample s;
    s.position = {{0, 0, 0}};
    s.radius = {2};
    ParticleState p = make_particle_state(s, 1);
    const Vec3 w{0.01, -0.02, 0.03};
    p.w[0] = w;
    const double dt = 0.1;
    for (int k = 0; k < 1000; ++k) {
        half_kick_and_drift(p, dt, ActiveSet::all(1));
        second_half_kick(p, dt, ActiveSet::all(1));
    }
    const Mat3 expected = rotation_matrix(exp_map(w * (1000 * dt)));
    const Mat3 got = rotation_matrix(p.q[0]);
    for (int e = 0; e < 9; ++e) CHECK(got.m[e] == Approx(expected.m[e]).margin(1e-12));
}

TEST_CASE("constant force gives uniform acceleration x = F t^2 / 2m", "[dynamics]") {
    Sample s;
    s.position = {{0, 0, 0}};
    s.radius = {1};
    ParticleState p = make_particle_state(s, 1);
    const double m = 4.0 / 3.0 * kPi, F = 1e-3, dt = 0.1;
    for (int k = 0; k < 100; ++k) {
        p.f[0] = {0, 0, F};
        half_kick_and_drift(p, dt, ActiveSet::all(1));
        p.f[0] = {0, 0, F};
        second_half_kick(p, dt, ActiveSet::all(1));
    }
    CHECK(p.x[0].z == Approx(F * 100 * dt * 100 * dt / (2 * m)).epsilon(1e-12));
}

TEST_CASE("the non-finite check names the first bad particle", "[dynamics]") {
    Sample s;
    s.position = {{0, 0, 0}, {5, 0, 0}, {10, 0, 0}};
    s.radius = {1, 1, 1};
    ParticleState p = make_particle_state(s, 1);
    CHECK(second_half_kick(p, 0.1, ActiveSet::all(1)) == -1);
    p.f[2] = {std::nan(""), 0, 0};
    p.f[1] = {0, INFINITY, 0};
    CHECK(second_half_kick(p, 0.1, ActiveSet::all(2)) == 1);
}

TEST_CASE("a listed active set integrates its particles as the full set does and leaves the others alone",
          "[dynamics]") {
    Sample s;
    s.position = {{0, 0, 0}, {5, 0, 0}, {10, 0, 0}};
    s.radius = {1, 2, 1.5};
    ParticleState all = make_particle_state(s, 1);
    for (std::size_t p = 0; p < all.size(); ++p) {
        all.v[p] = {0.01 * double(p + 1), -0.02, 0.005};
        all.w[p] = {0.003, 0.001 * double(p), -0.002};
        all.f[p] = {1e-3, 2e-3 * double(p), -1e-3};
        all.t[p] = {-1e-4, 3e-4, 1e-4 * double(p)};
    }
    ParticleState listed = all;
    const double dt = 0.1;
    const std::vector<int32_t> ids = {2, 0};
    half_kick_and_drift(all, dt, ActiveSet::all(1));
    half_kick_and_drift(listed, dt, ActiveSet::listed(ids), Orientations::track, /*clear_forces=*/true);
    for (const int32_t p : ids) {
        for (int c = 0; c < 3; ++c) {
            CHECK(listed.x[p][c] == Approx(all.x[p][c]).epsilon(1e-14));
            CHECK(listed.v[p][c] == Approx(all.v[p][c]).epsilon(1e-14));
            CHECK(listed.w[p][c] == Approx(all.w[p][c]).epsilon(1e-14));
        }
        CHECK(listed.q[p].w == Approx(all.q[p].w).epsilon(1e-14));
        CHECK(listed.q[p].z == Approx(all.q[p].z).epsilon(1e-14));
        CHECK(norm2(listed.f[p]) == 0);  // cleared once used
        CHECK(norm2(listed.t[p]) == 0);
    }
    // Particle 1 is not in the set: not moved, forces kept.
    CHECK(listed.x[1].x == 5);
    CHECK(listed.v[1].x == Approx(0.02).epsilon(0));
    CHECK(listed.f[1].y == Approx(2e-3).epsilon(0));

    // Orientations::ignore drifts but does not turn.
    ParticleState still = make_particle_state(s, 1);
    still.w[0] = {0.1, 0, 0};
    half_kick_and_drift(still, dt, ActiveSet::listed(ids), Orientations::ignore);
    CHECK(still.q[0].w == 1);
    CHECK(still.q[0].x == 0);

    // The probe of the second half reports the first bad particle in list order.
    listed.f[0] = {std::nan(""), 0, 0};
    listed.f[2] = {0, INFINITY, 0};
    CHECK(second_half_kick(listed, dt, ActiveSet::listed(ids)) == 2);
    CHECK(second_half_kick(listed, dt, ActiveSet::listed(std::span<const int32_t>(ids).subspan(1))) == 0);
    CHECK(second_half_kick(listed, dt, ActiveSet::listed({})) == -1);
}
