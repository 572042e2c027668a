// The error budget of the single-precision beam kernel against the double reference, on the real
// beams of the N = 2000 sample (tests/data) under deformations from barely loaded (strains and
// angles of 1e-5) to past the breaking rule (1e-2): forces and torques of every particle, f_break
// of every beam, the energy, and the break decisions, which must be exactly the double kernel's.
// The bounds are a few times the measured errors and far below what a wrong sign or a dropped
// term would give (without the twist rate in end j's bending rate: torque error 4.2); at the
// smallest deformation they also fail for a kernel that takes the stretch as L − L0 in float
// (force error 8.6e-2: L's rounding, 6e-8 L0, against a stretch of ≈ 1e-5 L0).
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

/// Loading-like motion since bonding: the sample shortened by `strain` along z about its middle,
/// plus random displacements `dx` and rotations `rot` per particle, velocities and spins of the
/// same order per time unit.
void deform(ParticleState& p, std::mt19937_64& rng, double strain, double dx, double rot) {
    std::normal_distribution<double> g;
    auto vec = [&](double s) { return Vec3{g(rng) * s, g(rng) * s, g(rng) * s}; };
    double z_mid = 0;
    for (std::size_t q = 0; q < p.size(); ++q) z_mid += p.x[q].z / static_cast<double>(p.size());
    for (std::size_t q = 0; q < p.size(); ++q) {
        p.x[q].z -= strain * (p.x[q].z - z_mid);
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

/// The largest errors of the single-precision path, relative to the scales named.
struct Budget {
    double force = 0;       ///< max |Δf| / |f| over particles with |f| ≥ 1e-3 of the largest
    double torque = 0;      ///< the same for torques
    double force_abs = 0;   ///< max |Δf| over all particles / the largest |f|
    double torque_abs = 0;  ///< the same for torques
    double value = 0;       ///< max |Δ f_break| over beams
    double energy = 0;      ///< |ΔU| / U summed over lanes
    std::size_t breaks = 0, rechecked = 0, fallback = 0;
};

Budget measure(const BeamSet& beams, PathResult& ref, PathResult& sgl, int lanes) {
    Budget b;
    const std::size_t n = ref.p.size();
    for (std::size_t s = 0; s < beams.size(); ++s) {
        INFO("beam slot " << s);
        REQUIRE(ref.break_value[s] >= 0);
        REQUIRE(sgl.break_value[s] >= 0);
        b.value = std::max(b.value, std::fabs(ref.break_value[s] - sgl.break_value[s]));
    }
    double u_ref = 0, u_sgl = 0;
    for (int lane = 0; lane < lanes; ++lane) {
        INFO("lane " << lane);
        const auto& x = ref.out[lane].breaks;
        const auto& y = sgl.out[lane].breaks;
        // The same beams break, and their events are the double kernel's.
        REQUIRE(x.size() == y.size());
        for (std::size_t k = 0; k < x.size(); ++k) {
            REQUIRE(x[k].slot == y[k].slot);
            CHECK(x[k].event.beam_id == y[k].event.beam_id);
            CHECK(x[k].event.energy == y[k].event.energy);
            CHECK(x[k].event.stretch_term == y[k].event.stretch_term);
            CHECK(x[k].event.bend_term == y[k].event.bend_term);
        }
        b.breaks += x.size();
        b.rechecked += static_cast<std::size_t>(sgl.out[lane].rechecked_beams);
        b.fallback += static_cast<std::size_t>(sgl.out[lane].fallback_beams);
        u_ref += ref.out[lane].energy;
        u_sgl += sgl.out[lane].energy;
        const Vec3* fa = ref.buffers.force(ref.p, lane);
        const Vec3* fb = sgl.buffers.force(sgl.p, lane);
        const Vec3* ta = ref.buffers.torque(ref.p, lane);
        const Vec3* tb = sgl.buffers.torque(sgl.p, lane);
        double f_max = 0, t_max = 0;
        for (std::size_t q = 0; q < n; ++q) {
            f_max = std::max(f_max, norm(fa[q]));
            t_max = std::max(t_max, norm(ta[q]));
        }
        REQUIRE(f_max > 0);
        REQUIRE(t_max > 0);
        for (std::size_t q = 0; q < n; ++q) {
            const double df = norm(fa[q] - fb[q]), dt = norm(ta[q] - tb[q]);
            b.force_abs = std::max(b.force_abs, df / f_max);
            b.torque_abs = std::max(b.torque_abs, dt / t_max);
            if (norm(fa[q]) >= 1e-3 * f_max) b.force = std::max(b.force, df / norm(fa[q]));
            if (norm(ta[q]) >= 1e-3 * t_max) b.torque = std::max(b.torque, dt / norm(ta[q]));
        }
    }
    if (u_ref > 0) b.energy = std::fabs(u_ref - u_sgl) / u_ref;
    return b;
}

}  // namespace

TEST_CASE("single-precision beam kernel stays within its error budget of the double kernel", "[beam][simd]") {
    const Sample sample = peer_sample();
    ParticleState p = make_particle_state(sample, 1.0);
    select_clamp_layers(p, 15.0);
    INFO("float batch width " << beam_single_width());

    struct Case {
        const char* name;
        double strain, dx, rot;
        bool timoshenko, tension_only, twist;
        bool expect_breaks;
    };
    // Magnitudes in R_min and radians: 1e-5 is the start of the loading, 1e-3 the middle of the
    // pre-peak branch (f_break ≈ 0.1–0.5), 1e-2 beyond the rule for part of the beams.
    const Case cases[] = {{"barely loaded", 1e-5, 1e-5, 1e-5, false, false, false, false},
                          {"pre-peak", 1e-3, 1e-3, 1e-3, false, false, false, false},
                          {"breaking, Euler-Bernoulli", 3e-3, 1e-2, 1e-2, false, false, false, true},
                          {"breaking, Timoshenko, tension only", 3e-3, 1e-2, 1e-2, true, true, false, true},
                          {"breaking, twist in theta", 3e-3, 1e-2, 1e-2, false, false, true, true}};
    for (const Case& c : cases) {
        DYNAMIC_SECTION(c.name) {
            BeamParams params;
            params.theory = c.timoshenko ? BeamTheory::timoshenko : BeamTheory::euler_bernoulli;
            BeamSet beams(sample, p, params);
            // A few beams removed before: batches start at odd slots of the columns.
            std::vector<int32_t> gone;
            for (int32_t s = 3; s < static_cast<int32_t>(beams.size()); s += 23) gone.push_back(s);
            beams.remove(gone);
            ParticleState deformed = p;
            std::mt19937_64 rng(20261223);
            deform(deformed, rng, c.strain, c.dx, c.rot);
            BeamStageSettings settings;
            settings.beta = 0.1;
            settings.rule.tension_only = c.tension_only;
            settings.rule.theta_includes_twist = c.twist;
            settings.want_energy = true;
            const int lanes = 3;
            PathResult ref = evaluate(beams, deformed, lanes, settings, BeamKernelPath::reference);
            PathResult sgl = evaluate(beams, deformed, lanes, settings, BeamKernelPath::single);
            const Budget b = measure(beams, ref, sgl, lanes);
            INFO("force " << b.force << " (abs " << b.force_abs << "), torque " << b.torque << " (abs " << b.torque_abs
                          << "), f_break " << b.value << ", energy " << b.energy << "; breaks " << b.breaks
                          << ", rechecked " << b.rechecked);
            CHECK(b.fallback == 0);  // every batch ran in single precision
            // Measured (AVX-512): force ≤ 4.0e-6 (abs 2.6e-7), torque ≤ 5.0e-6 (abs 1.4e-7),
            // f_break ≤ 3.3e-7, energy ≤ 1.2e-8.
            CHECK(b.force <= 2e-5);
            CHECK(b.torque <= 2e-5);
            CHECK(b.force_abs <= 1e-6);
            CHECK(b.torque_abs <= 1e-6);
            CHECK(b.value <= 2e-6);  // far below the recheck margin of 1e-3
            CHECK(b.energy <= 1e-7);
            if (c.expect_breaks) {
                CHECK(b.breaks > beams.size() / 200);
                CHECK(b.rechecked >= b.breaks);
            } else {
                CHECK(b.breaks == 0);
            }
        }
    }
}
