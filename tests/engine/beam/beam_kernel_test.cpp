// One beam against closed-form beam theory (docs/model.md §3.10): axial stiffness EA/L0,
// torsional stiffness GJ/L0, cantilever tip deflection PL³/3EI (and the Timoshenko shear term),
// exact force and angular-momentum balance, objectivity under rigid motion, and breaking
// exactly at f = 1.
#include <catch2/catch.hpp>

#include <eigen3/Eigen/Dense>  // header-only; the test target does not link Eigen3::Eigen
#include <cmath>
#include <random>
#include <vector>

#include "beam/beam_kernel.hpp"
#include "beam/beam_set.hpp"
#include "beam/beam_stage.hpp"
#include "dynamics/force_buffers.hpp"

using namespace rockdem;

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Pair {
    Vec3 x_i, x_j;
    Mat3 r_i, r_j;
    BeamFrame frame;
    double L0;
    Quat q_i{}, q_j{};  ///< the orientations behind r_i, r_j where the beam stage is run
};

/// Spheres at x_i and x_j bonded in the identity orientation.
Pair bonded_pair(Vec3 x_i, Vec3 x_j) {
    Pair p{x_i, x_j, {}, {}, {}, norm(x_j - x_i)};
    p.frame = beam_frame(x_i, x_j, p.r_i, p.r_j);
    return p;
}

BeamLoads loads_of(const Pair& p, const BeamStiffness& k, Vec3 v_i = {}, Vec3 v_j = {}, Vec3 w_i = {},
                   Vec3 w_j = {}, double beta = 0) {
    const BeamDeformation d = beam_deformation(p.x_i, p.x_j, p.r_i, p.r_j, p.frame, p.L0);
    return beam_loads(k, d, p.L0, beam_rates(d, v_i, v_j, w_i, w_j), beta);
}

Mat3 rotation(Vec3 theta) { return rotation_matrix(exp_map(theta)); }

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    Vec3 v{g(rng), g(rng), g(rng)};
    return v / norm(v);
}
}  // namespace

TEST_CASE("beam axial stiffness is E A / L0", "[beam]") {
    const double r_b = 1, L0 = 3;
    const BeamStiffness k = beam_stiffness(r_b, L0, 1.0, 0.3, false);
    const Vec3 n = Vec3{1, 2, -0.5} / norm(Vec3{1, 2, -0.5});
    for (const double delta : {1e-4, -1e-4}) {
        Pair p = bonded_pair({0, 0, 0}, n * L0);
        p.x_j = n * (L0 + delta);
        const BeamLoads l = loads_of(p, k);
        const double stiffness = -dot(l.f_j, n) / delta;
        CHECK(stiffness == Approx(kPi * r_b * r_b / L0).epsilon(0.01));
        CHECK(norm(l.f_j - n * dot(l.f_j, n)) < 1e-12);  // purely axial
    }
}

TEST_CASE("beam torsional stiffness is G J / L0", "[beam]") {
    const double r_b = 1.5, L0 = 3, nu = 0.3;
    const BeamStiffness k = beam_stiffness(r_b, L0, 1.0, nu, false);
    const Vec3 n = Vec3{0.3, -1, 0.2} / norm(Vec3{0.3, -1, 0.2});
    const double alpha = 1e-3;
    Pair p = bonded_pair({1, 2, 3}, Vec3{1, 2, 3} + n * L0);
    p.r_j = rotation(n * alpha);
    const BeamLoads l = loads_of(p, k);
    const double G = 1.0 / (2 * (1 + nu)), J = kPi * std::pow(r_b, 4) / 2;
    CHECK(-dot(l.t_j, n) / alpha == Approx(G * J / L0).epsilon(0.01));
    CHECK(dot(l.t_i, n) / alpha == Approx(G * J / L0).epsilon(0.01));
    CHECK(norm(l.f_j) < 1e-12);
}

namespace {
/// Static tip deflection of a cantilever chain of `beams` beams (equal spheres R = 1 on the
/// x axis, spacing L0 = 2, node 0 clamped) under a transverse tip force P e_y. The stiffness
/// matrix is the central-difference derivative of the kernel's nodal forces; the linear
/// system is solved exactly.
struct Cantilever {
    double deflection, rotation, length, I, A, G;
};
Cantilever cantilever(int beams, bool timoshenko, double P) {
    const double L0 = 2, r_b = 1, nu = 0.3;
    const int nodes = beams + 1, dof = 6 * beams;
    std::vector<Vec3> x0(nodes);
    for (int k = 0; k < nodes; ++k) x0[k] = {L0 * k, 0, 0};
    const BeamStiffness stiff = beam_stiffness(r_b, L0, 1.0, nu, timoshenko);
    std::vector<BeamFrame> frames;
    for (int b = 0; b < beams; ++b) frames.push_back(beam_frame(x0[b], x0[b + 1], Mat3{}, Mat3{}));
    auto nodal_loads = [&](const Eigen::VectorXd& u) {
        std::vector<Vec3> x = x0;
        std::vector<Mat3> r(nodes);
        for (int k = 1; k < nodes; ++k) {
            const int o = 6 * (k - 1);
            x[k] += Vec3{u[o], u[o + 1], u[o + 2]};
            r[k] = rotation({u[o + 3], u[o + 4], u[o + 5]});
        }
        Eigen::VectorXd g = Eigen::VectorXd::Zero(dof);
        for (int b = 0; b < beams; ++b) {
            const BeamDeformation d = beam_deformation(x[b], x[b + 1], r[b], r[b + 1], frames[b], L0);
            const BeamLoads l = beam_loads(stiff, d, L0, {}, 0);
            auto add = [&](int node, Vec3 f, Vec3 t) {
                if (node == 0) return;
                const int o = 6 * (node - 1);
                g[o] += f.x, g[o + 1] += f.y, g[o + 2] += f.z, g[o + 3] += t.x, g[o + 4] += t.y, g[o + 5] += t.z;
            };
            add(b, -l.f_j, l.t_i);
            add(b + 1, l.f_j, l.t_j);
        }
        return g;
    };
    Eigen::MatrixXd K(dof, dof);
    const double h = 1e-6;
    for (int c = 0; c < dof; ++c) {
        Eigen::VectorXd up = Eigen::VectorXd::Zero(dof), um = Eigen::VectorXd::Zero(dof);
        up[c] = h;
        um[c] = -h;
        K.col(c) = -(nodal_loads(up) - nodal_loads(um)) / (2 * h);
    }
    Eigen::VectorXd f = Eigen::VectorXd::Zero(dof);
    f[6 * (beams - 1) + 1] = P;
    const Eigen::VectorXd u = K.fullPivLu().solve(f);
    const double I = kPi / 4, A = kPi, G = 1.0 / (2 * (1 + nu));
    return {u[6 * (beams - 1) + 1], u[6 * (beams - 1) + 5], L0 * beams, I, A, G};
}
}  // namespace

TEST_CASE("cantilever chain tip deflection is P L^3 / 3EI (Euler-Bernoulli)", "[beam]") {
    const int beams = GENERATE(1, 4);
    const double P = 1e-5;
    const Cantilever c = cantilever(beams, false, P);
    INFO("beams " << beams);
    CHECK(c.deflection == Approx(P * std::pow(c.length, 3) / (3 * c.I)).epsilon(0.01));
    CHECK(c.rotation == Approx(P * c.length * c.length / (2 * c.I)).epsilon(0.01));
}

TEST_CASE("Timoshenko cantilever adds the shear deflection P L / (kappa G A)", "[beam]") {
    const double P = 1e-5, nu = 0.3, kappa = 6 * (1 + nu) / (7 + 6 * nu);
    const Cantilever c = cantilever(3, true, P);
    CHECK(c.deflection == Approx(P * std::pow(c.length, 3) / (3 * c.I) + P * c.length / (kappa * c.G * c.A))
                              .epsilon(0.01));
}

TEST_CASE("beam loads balance: F_i + F_j = 0 and T_i + T_j + d x F_j = 0", "[beam]") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    const BeamStiffness k = beam_stiffness(1.2, 2.5, 1.0, 0.3, GENERATE(false, true));
    for (int trial = 0; trial < 50; ++trial) {
        const Vec3 x_i{u(rng), u(rng), u(rng)};
        Pair p = bonded_pair(x_i, x_i + random_unit(rng) * 2.5);
        p.x_j += Vec3{u(rng), u(rng), u(rng)} * 0.05;
        p.r_i = rotation(Vec3{u(rng), u(rng), u(rng)} * 0.05);
        p.r_j = rotation(Vec3{u(rng), u(rng), u(rng)} * 0.05);
        const Vec3 v_i{u(rng), u(rng), u(rng)}, v_j{u(rng), u(rng), u(rng)};
        const Vec3 w_i{u(rng), u(rng), u(rng)}, w_j{u(rng), u(rng), u(rng)};
        const BeamLoads l = loads_of(p, k, v_i, v_j, w_i, w_j, 0.1);
        // F_i = −F_j by construction of BeamLoads; the torque balance is the real test.
        const Vec3 residual = l.t_i + l.t_j + cross(p.x_j - p.x_i, l.f_j);
        const double scale = norm(l.t_i) + norm(l.t_j) + 2.5 * norm(l.f_j);
        CHECK(norm(residual) < 1e-12 * scale);
    }
}

TEST_CASE("rigid rotation and translation of a bonded pair produce no load", "[beam]") {
    const BeamStiffness k = beam_stiffness(1, 3, 1.0, 0.3, false);
    const Vec3 axis = Vec3{0.2, 0.7, -0.4};
    const Vec3 theta = axis / norm(axis) * 1.3;  // a large rotation
    const Mat3 R = rotation(theta);
    Pair p = bonded_pair({0.5, -1, 2}, {3.1, 0.2, 1.2});
    const Vec3 shift{10, -4, 7};
    p.x_i = apply(R, p.x_i) + shift;
    p.x_j = apply(R, p.x_j) + shift;
    p.r_i = p.r_j = R;
    // Rigid-body velocities: v = V + Ω × x, ω = Ω for both ends (damping must vanish too).
    const Vec3 V{0.1, 0.2, -0.3}, W{0.05, -0.02, 0.04};
    const BeamLoads l = loads_of(p, k, V + cross(W, p.x_i), V + cross(W, p.x_j), W, W, 0.1);
    CHECK(norm(l.f_j) < 1e-13);
    CHECK(norm(l.t_i) < 1e-13);
    CHECK(norm(l.t_j) < 1e-13);
    const BeamDeformation d = beam_deformation(p.x_i, p.x_j, p.r_i, p.r_j, p.frame, p.L0);
    CHECK(std::fabs(d.eps) < 1e-14);
    CHECK(d.theta_i < 1e-7);  // atan2 near 0 of round-off sized sines
    CHECK(std::fabs(d.psi) < 1e-14);
}

namespace {
/// Runs the beam stage on one beam in the given configuration; true if it was flagged.
bool stage_breaks(const Pair& p, const BreakRule& rule) {
    Sample s;
    s.position = {p.x_i, p.x_j};
    s.radius = {1, 1};
    s.bonds = {{0, 1, p.L0, 1}};
    ParticleState st = make_particle_state(s, 1);
    BeamSet beams(s, st, BeamParams{});
    st.x = {p.x_i, p.x_j};
    st.q = {p.q_i, p.q_j};
    ForceBuffers buffers(1, 2);
    std::vector<BeamLaneOutput> out(1);
    BeamStageSettings settings;
    settings.rule = rule;
    buffers.clear(st, 0);
    beam_forces(beams, st, buffers, settings, out);
    if (!out[0].breaks.empty()) {
        CHECK(norm(st.f[1]) == 0);  // a breaking beam exerts no force in that step
        return true;
    }
    return false;
}
}  // namespace

TEST_CASE("a beam breaks exactly at f = 1 under pure stretch", "[beam][breaking]") {
    const BreakRule rule;  // ε_th = 0.003, Θ_th = 2°
    const Vec3 n = Vec3{1, 1, 1} / std::sqrt(3.0);
    const double L0 = 2;
    for (const double sign : {1.0, -1.0}) {  // compression counts by default (§3.7)
        for (const double rel : {1 - 1e-6, 1 + 1e-6}) {
            Pair p = bonded_pair({0, 0, 0}, n * L0);
            p.x_j = n * (L0 * (1 + sign * rule.eps_th * rel));
            const BreakTerms t = break_terms(rule, beam_deformation(p.x_i, p.x_j, p.r_i, p.r_j, p.frame, L0));
            INFO("sign " << sign << " rel " << rel);
            CHECK(t.value() == Approx(rel * rel).epsilon(1e-9));
            CHECK(t.bend < 1e-12);
            CHECK(stage_breaks(p, rule) == (rel > 1));
        }
    }
    BreakRule tension = rule;
    tension.tension_only = true;
    Pair p = bonded_pair({0, 0, 0}, n * L0);
    p.x_j = n * (L0 * (1 - 2 * rule.eps_th));
    CHECK_FALSE(stage_breaks(p, tension));
}

TEST_CASE("a beam breaks exactly at f = 1 under pure bending", "[beam][breaking]") {
    const BreakRule rule;
    const Vec3 n = Vec3{0, 0, 1};
    for (const double rel : {1 - 1e-6, 1 + 1e-6}) {
        Pair p = bonded_pair({0, 0, 0}, n * 2.0);
        p.q_i = exp_map(Vec3{1, 0, 0} * (rule.theta_th * rel));  // Θ_i imposed, j fixed
        p.r_i = rotation_matrix(p.q_i);
        const BeamDeformation d = beam_deformation(p.x_i, p.x_j, p.r_i, p.r_j, p.frame, p.L0);
        CHECK(d.theta_i == Approx(rule.theta_th * rel).epsilon(1e-12));
        CHECK(break_terms(rule, d).value() == Approx(rel).epsilon(1e-9));
        CHECK(stage_breaks(p, rule) == (rel > 1));
    }
}

TEST_CASE("beam energy matches the work of the forces (U = 1/2 k delta^2 per mode)", "[beam]") {
    const BeamStiffness k = beam_stiffness(1, 2, 1.0, 0.3, false);
    Pair p = bonded_pair({0, 0, 0}, {2, 0, 0});
    p.x_j = {2.002, 0, 0};
    p.r_j = rotation({0.003, 0, 0});
    const BeamDeformation d = beam_deformation(p.x_i, p.x_j, p.r_i, p.r_j, p.frame, p.L0);
    const BeamEnergy e = beam_energy(k, d, p.L0);
    CHECK(e.axial == Approx(0.5 * kPi / 2 * 0.002 * 0.002).epsilon(1e-6));
    CHECK(e.torsion == Approx(0.5 * (1 / 2.6) * (kPi / 2) / 2 * 0.003 * 0.003).epsilon(1e-6));
    CHECK(std::fabs(e.bend) < 1e-20);
}
