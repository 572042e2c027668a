// The batched beam kernel against the scalar reference on the real beams of the N = 2000 sample
// (tests/data): the same configuration with random small deformations (stretch, bending, twist,
// velocities, spins), some beams already broken and swap-removed, the clamp layers in place,
// three lanes so batches start at odd slots and end in partial batches. Forces and torques of
// every particle, f_break of every beam, the break events and the energy must agree to a tight
// relative tolerance; the rule switches and beam theories are varied, and a case with large
// rotations takes the batched path's fallback to the reference.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "beam/beam_set.hpp"
#include "beam/beam_stage.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "loading/clamp_layers.hpp"
#include "rockdem/prepare.hpp"

using namespace rockdem;

namespace {

Sample peer_sample() {
    const std::string dir = ROCKDEM_TEST_DATA_DIR;
    return load_sample(dir + "/sample_2000.txt", dir + "/bonds_2000.txt", BeamParams{});
}

/// Random small motion of every particle since bonding: displacement `dx` (per component, normal),
/// rotation vector `rot` (radians), velocity and spin of the same order per time unit.
void deform(ParticleState& p, std::mt19937_64& rng, double dx, double rot) {
    std::normal_distribution<double> g;
    auto vec = [&](double s) { return Vec3{g(rng) * s, g(rng) * s, g(rng) * s}; };
    for (std::size_t q = 0; q < p.size(); ++q) {
        p.x[q] += vec(dx);
        p.q[q] = normalized(exp_map(vec(rot)) * p.q[q]);
        p.v[q] = vec(dx);
        p.w[q] = vec(rot);
    }
}

struct PathResult {
    ParticleState p;
    ForceBuffers buffers;
    std::vector<BeamLaneOutput> out;
    std::vector<double> break_value;
};

PathResult evaluate(const BeamSet& beams, const ParticleState& p0, int lanes, BeamStageSettings settings,
                    BeamKernelPath path) {
    PathResult r{p0, ForceBuffers(lanes, p0.size()), std::vector<BeamLaneOutput>(lanes),
                 std::vector<double>(beams.size(), -1.0)};
    settings.path = path;
    for (int lane = 0; lane < lanes; ++lane) {
        r.buffers.clear(r.p, lane);
        r.out[lane].break_value = r.break_value.data();
        beam_forces_lane(beams, r.p, r.buffers, lane, settings, r.out[lane]);
    }
    return r;
}

bool close(double a, double b, double rel, double abs_floor) {
    return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)) + abs_floor;
}

double max_norm(const Vec3* v, std::size_t n) {
    double m = 0;
    for (std::size_t k = 0; k < n; ++k) m = std::max(m, norm(v[k]));
    return m;
}

/// Compares the two paths' outputs; returns the number of breaks.
std::size_t require_agreement(const BeamSet& beams, PathResult& ref, PathResult& bat, int lanes) {
    constexpr double rel = 1e-11;
    const std::size_t n = ref.p.size();
    for (std::size_t s = 0; s < beams.size(); ++s) {
        INFO("beam slot " << s << " bond " << beams.bond(s));
        REQUIRE(ref.break_value[s] >= 0);
        REQUIRE(close(ref.break_value[s], bat.break_value[s], rel, 1e-15));
    }
    std::size_t breaks = 0;
    for (int lane = 0; lane < lanes; ++lane) {
        INFO("lane " << lane);
        const auto& a = ref.out[lane].breaks;
        const auto& b = bat.out[lane].breaks;
        REQUIRE(a.size() == b.size());
        breaks += a.size();
        for (std::size_t k = 0; k < a.size(); ++k) {
            INFO("break " << k << " slot " << a[k].slot);
            REQUIRE(a[k].slot == b[k].slot);
            const BreakEvent &ea = a[k].event, &eb = b[k].event;
            CHECK(ea.beam_id == eb.beam_id);
            CHECK(ea.clamped == eb.clamped);
            CHECK(ea.mode == eb.mode);
            CHECK(close(ea.energy, eb.energy, rel, 1e-18));
            CHECK(close(ea.energy_axial, eb.energy_axial, rel, 1e-18));
            CHECK(close(ea.energy_bend, eb.energy_bend, rel, 1e-18));
            CHECK(close(ea.energy_torsion, eb.energy_torsion, rel, 1e-18));
            CHECK(close(ea.stretch_term, eb.stretch_term, rel, 1e-15));
            CHECK(close(ea.bend_term, eb.bend_term, rel, 1e-15));
            CHECK(close(ea.axial_strain, eb.axial_strain, rel, 1e-17));
            CHECK(close(ea.theta_i, eb.theta_i, rel, 1e-17));
            CHECK(close(ea.theta_j, eb.theta_j, rel, 1e-17));
            CHECK(close(ea.psi, eb.psi, rel, 1e-17));
        }
        CHECK(close(ref.out[lane].energy, bat.out[lane].energy, rel, 1e-18));
        const Vec3* fa = ref.buffers.force(ref.p, lane);
        const Vec3* fb = bat.buffers.force(bat.p, lane);
        const Vec3* ta = ref.buffers.torque(ref.p, lane);
        const Vec3* tb = bat.buffers.torque(bat.p, lane);
        // Sums over a particle's beams may cancel: the floor is a small fraction of the largest load.
        const double f_floor = 1e-13 * max_norm(fa, n), t_floor = 1e-13 * max_norm(ta, n);
        REQUIRE(f_floor > 0);
        for (std::size_t q = 0; q < n; ++q) {
            INFO("particle " << q);
            REQUIRE(norm(fa[q] - fb[q]) <= rel * norm(fa[q]) + f_floor);
            REQUIRE(norm(ta[q] - tb[q]) <= rel * norm(ta[q]) + t_floor);
        }
    }
    return breaks;
}

}  // namespace

TEST_CASE("batched beam kernel matches the scalar reference on real beams with small deformations",
          "[beam][simd]") {
    const Sample sample = peer_sample();
    ParticleState p = make_particle_state(sample, 1.0);
    select_clamp_layers(p, 15.0);
    REQUIRE(beam_batch_width() >= 1);
    INFO("batch width " << beam_batch_width() << " (" << beam_batch_arch() << ")");

    struct Variant {
        const char* name;
        bool timoshenko, tension_only, twist, want_energy;
        double beta;
    };
    const Variant variants[] = {{"Euler-Bernoulli, defaults", false, false, false, true, 0.1},
                                {"Timoshenko, tension only", true, true, false, false, 0.1},
                                {"twist in theta, no damping", false, false, true, true, 0.0}};
    for (const Variant& v : variants) {
        DYNAMIC_SECTION(v.name) {
            BeamParams params;
            params.theory = v.timoshenko ? BeamTheory::timoshenko : BeamTheory::euler_bernoulli;
            BeamSet beams(sample, p, params);
            REQUIRE(beams.size() > 5000);
            // A few beams broken and swap-removed before: the slots are no longer sorted.
            std::vector<int32_t> gone;
            for (int32_t s = 3; s < static_cast<int32_t>(beams.size()); s += 19) gone.push_back(s);
            beams.remove(gone);
            bool clamped = false;
            for (std::size_t s = 0; s < beams.size(); ++s) clamped = clamped || beams.clamped_end(s);
            REQUIRE(clamped);

            ParticleState deformed = p;
            std::mt19937_64 rng(20261217);
            deform(deformed, rng, 0.01, 0.01);
            BeamStageSettings settings;
            settings.beta = v.beta;
            settings.rule.tension_only = v.tension_only;
            settings.rule.theta_includes_twist = v.twist;
            settings.want_energy = v.want_energy;
            const int lanes = 3;
            PathResult ref = evaluate(beams, deformed, lanes, settings, BeamKernelPath::reference);
            PathResult bat = evaluate(beams, deformed, lanes, settings, BeamKernelPath::batched);
            const std::size_t breaks = require_agreement(beams, ref, bat, lanes);
            // Every batch ran the batched kernel: a fallback to the scalar one would hide it.
            for (int lane = 0; lane < lanes; ++lane) CHECK(bat.out[lane].fallback_beams == 0);
            // Both outcomes occur: the comparison covers breaking and loaded beams alike.
            CHECK(breaks > beams.size() / 100);
            CHECK(breaks < beams.size() / 2);
            if (v.want_energy) CHECK(ref.out[0].energy > 0);
        }
    }
}

TEST_CASE("batched beam kernel falls back to the reference for large rotations", "[beam][simd]") {
    const Sample sample = peer_sample();
    ParticleState p = make_particle_state(sample, 1.0);
    select_clamp_layers(p, 15.0);
    BeamSet beams(sample, p, BeamParams{});
    ParticleState deformed = p;
    std::mt19937_64 rng(7);
    // Small motions everywhere, and every 50th particle turned by ≈ 0.2 rad more: its beams
    // leave the small-angle series, so batches with one of them fall back and the others not.
    deform(deformed, rng, 0.02, 0.01);
    for (std::size_t q = 0; q < deformed.size(); q += 50)
        deformed.q[q] = normalized(exp_map(Vec3{0.12, -0.1, 0.11}) * deformed.q[q]);
    BeamStageSettings settings;
    settings.beta = 0.1;
    settings.breaking = false;
    settings.want_energy = true;
    PathResult ref = evaluate(beams, deformed, 2, settings, BeamKernelPath::reference);
    PathResult bat = evaluate(beams, deformed, 2, settings, BeamKernelPath::batched);
    CHECK(require_agreement(beams, ref, bat, 2) == 0);
    // Both kinds of batch occurred.
    const int64_t fallback = bat.out[0].fallback_beams + bat.out[1].fallback_beams;
    CHECK(fallback > 0);
    CHECK(fallback < static_cast<int64_t>(beams.size()));
}

TEST_CASE("beam columns keep every field of a beam through swap-removal, for both beam theories", "[beam]") {
    const Sample sample = peer_sample();
    ParticleState p = make_particle_state(sample, 1.0);
    for (const bool timoshenko : {false, true}) {
        INFO((timoshenko ? "Timoshenko" : "Euler-Bernoulli"));
        BeamParams params;
        params.theory = timoshenko ? BeamTheory::timoshenko : BeamTheory::euler_bernoulli;
        BeamSet beams(sample, p, params);
        std::vector<BeamRecord> before(beams.active().begin(), beams.active().end());
        std::vector<int32_t> gone = {0, 5, static_cast<int32_t>(beams.size()) - 1};
        beams.remove(gone);
        // Every remaining beam is found with all its fields intact, under its bond id.
        for (const BeamRecord& r : beams.active()) {
            const auto it =
                std::find_if(before.begin(), before.end(), [&](const BeamRecord& b) { return b.bond == r.bond; });
            REQUIRE(it != before.end());
            CHECK(it->i == r.i);
            CHECK(it->j == r.j);
            CHECK(it->L0 == r.L0);
            CHECK(it->k.k_a == r.k.k_a);
            CHECK(it->k.kb4 == r.k.kb4);
            CHECK(it->k.kb2 == r.k.kb2);
            CHECK(it->k.ks6 == r.k.ks6);
            CHECK(it->k.k_t == r.k.k_t);
            CHECK(norm(it->frame.a_i - r.frame.a_i) == 0);
            CHECK(norm(it->frame.b_i - r.frame.b_i) == 0);
            CHECK(it->clamped_end == r.clamped_end);
        }
        CHECK(beams.size() == before.size() - 3);
        for (const int32_t s : {0, 5}) CHECK_FALSE(beams.intact(before[static_cast<std::size_t>(s)].bond));
    }
}
