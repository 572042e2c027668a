// The contact stage applies the damping limit of docs/model.md §4.2 when asked (the loading):
// a small grain pressed fast into a large one gets the limited normal force, and without the
// option (the deposition) the plain law's.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "beam/beam_set.hpp"
#include "contact/contact_stage.hpp"
#include "contact/hertz_mindlin.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"

using namespace rockdem;

TEST_CASE("contact stage limits the normal damping of a pair to m_red over dt when asked, as the loading does",
          "[engine][contact]") {
    // R = 15 at the origin, R = 1 overlapping it by ξ = 0.045 and approaching at 0.01 R_min/τ0:
    // the plain damping k_n √ξ A is ≈ 30, the limit m_red/Δt ≈ 6 at Δt = 0.69.
    const double xi = 0.045, dt = 0.69, approach = 0.01;
    Sample s;
    s.position = {{0, 0, 0}, {16 - xi, 0, 0}};
    s.radius = {15, 1};
    const ContactParams params;
    const contact::PairCoefficients c = contact::sphere_pair_coefficients(
        params.youngs_modulus, params.poisson, params.damping, params.friction, 15, 1);
    const double stiffness = c.k_n * std::sqrt(xi);
    // The normal force on the small grain from a stage with or without the limit.
    auto normal_force = [&](bool limit_damping, double& m_red) {
        ParticleState p = make_particle_state(s, 1.0);
        p.v[1] = {-approach, 0, 0};
        const BeamSet beams(s, p, BeamParams{});
        ContactStage stage(params, dt, ContactStageOptions{.beams = &beams, .limit_damping = limit_damping});
        stage.update_neighbors(p);
        ForceBuffers buffers(1, p.size());
        buffers.clear(p, 0);
        stage.forces_lane(p, buffers, 0);
        buffers.reduce_and_clear(p, 0, p.size());
        m_red = p.mass[0] * p.mass[1] / (p.mass[0] + p.mass[1]);
        CHECK(p.f[0].x == Approx(-p.f[1].x).epsilon(1e-12));
        return p.f[1].x;
    };
    double m_red = 0;
    const double with_limit = normal_force(true, m_red), without = normal_force(false, m_red);
    const double limited = stiffness * xi + m_red / dt * approach;
    const double plain = stiffness * (xi + params.damping * approach);
    INFO("force on the small grain " << with_limit << " (limited law " << limited << "), without the limit "
                                     << without << " (plain law " << plain << ")");
    REQUIRE(stiffness * params.damping > 2 * m_red / dt);  // the case the limit is for
    CHECK(with_limit == Approx(limited).epsilon(1e-9));
    CHECK(without == Approx(plain).epsilon(1e-9));
}
