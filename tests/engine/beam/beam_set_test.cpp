// The dense beam array: removal keeps every surviving beam reachable through its bond id and
// the survivors in their order (sorted by particle, as the beam loop streams them),
// and bond status answers intact / broken / none for the contact stage.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <set>
#include <vector>

#include "beam/beam_set.hpp"

using namespace rockdem;

TEST_CASE("removing broken beams keeps the others in order and fixes up the back-references", "[beam]") {
    Sample s;
    const int n = 8;
    for (int k = 0; k < n; ++k) {
        s.position.push_back({2.0 * k, 0, 0});
        s.radius.push_back(1);
    }
    for (int k = 0; k + 1 < n; ++k) s.bonds.push_back({k, k + 1, 2, 1});
    s.bonds.push_back({0, 2, 4, 1});
    ParticleState p = make_particle_state(s, 1);
    BeamSet beams(s, p, BeamParams{});
    REQUIRE(beams.active().size() == s.bonds.size());

    std::vector<int32_t> slots;  // remove bonds 1, 5 and 7 by their current slots
    for (std::size_t k = 0; k < beams.active().size(); ++k) {
        const int32_t b = beams.active()[k].bond;
        if (b == 1 || b == 5 || b == 7) slots.push_back(static_cast<int32_t>(k));
    }
    beams.remove(slots);
    CHECK(beams.broken_count() == 3);
    std::set<int32_t> left;
    for (const BeamRecord& r : beams.active()) left.insert(r.bond);
    CHECK(left == std::set<int32_t>{0, 2, 3, 4, 6});
    std::vector<std::pair<int32_t, int32_t>> order;
    for (const BeamRecord& r : beams.active()) order.emplace_back(r.i, r.j);
    CHECK(std::is_sorted(order.begin(), order.end()));
    CHECK(beams.status(1, 2) == BondStatus::broken);
    CHECK(beams.status(2, 1) == BondStatus::broken);
    CHECK(beams.status(0, 1) == BondStatus::intact);
    CHECK(beams.status(2, 0) == BondStatus::broken);  // bond 7 = (0, 2)
    CHECK(beams.status(2, 3) == BondStatus::intact);
    CHECK(beams.status(0, 5) == BondStatus::none);
    CHECK_FALSE(beams.intact(5));
    CHECK(beams.intact(6));
    // Removing again through the fixed-up slots still finds the right beams.
    slots.clear();
    for (std::size_t k = 0; k < beams.active().size(); ++k)
        if (beams.active()[k].bond == 6) slots.push_back(static_cast<int32_t>(k));
    beams.remove(slots);
    CHECK(beams.status(6, 7) == BondStatus::broken);
    CHECK(beams.intact_pairs().size() == 4);
    for (const BeamRecord& r : beams.active()) CHECK(r.bond != 6);
}

TEST_CASE("beams with both ends clamped are kept intact but not evaluated", "[beam]") {
    Sample s;
    s.position = {{0, 0, 0}, {2, 0, 0}, {4, 0, 0}};
    s.radius = {1, 1, 1};
    s.bonds = {{0, 1, 2, 1}, {1, 2, 2, 1}};
    ParticleState p = make_particle_state(s, 1);
    p.kind[0] = p.kind[1] = ParticleKind::bottom_clamp;
    BeamSet beams(s, p, BeamParams{});
    REQUIRE(beams.active().size() == 1);
    CHECK(beams.active()[0].bond == 1);
    CHECK(beams.active()[0].clamped_end);
    CHECK(beams.status(0, 1) == BondStatus::intact);
}

namespace {
/// Three bonds of different lengths, radii and directions (one along x, where the frame's
/// normal is built from another helper axis).
Sample three_bonds() {
    Sample s;
    s.position = {{0, 0, 0}, {2.1, 0, 0}, {0.3, 1.7, 0.9}, {-0.4, 0.2, 2.6}};
    s.radius = {1, 1.2, 0.8, 1.5};
    s.bonds = {{0, 1, 0, 0}, {0, 2, 0, 0.7}, {1, 3, 3.1, 0}};
    return s;
}
}  // namespace

TEST_CASE("a beam set holds the closed-form bending stiffnesses 4EI/L0, 2EI/L0, 6EI/L0 of both beam theories",
          "[beam]") {
    constexpr double pi = 3.14159265358979323846;
    const Sample s = three_bonds();
    const ParticleState p = make_particle_state(s, 1);
    for (const bool timoshenko : {false, true}) {
        INFO((timoshenko ? "Timoshenko" : "Euler-Bernoulli"));
        BeamParams params;
        params.youngs_modulus = 2.5;
        params.poisson = 0.25;
        params.theory = timoshenko ? BeamTheory::timoshenko : BeamTheory::euler_bernoulli;
        const BeamSet beams(s, p, params);
        REQUIRE(beams.size() == 3);
        for (std::size_t k = 0; k < beams.size(); ++k) {
            const Bond& bond = s.bonds[beams.bond(k)];
            const double L0 = bond.rest_length > 0 ? bond.rest_length : norm(p.x[bond.j] - p.x[bond.i]);
            const double r_b = bond.radius > 0 ? bond.radius : std::min(s.radius[bond.i], s.radius[bond.j]);
            const double E = params.youngs_modulus, G = E / (2 * (1 + params.poisson));
            const double A = pi * r_b * r_b, I = pi * std::pow(r_b, 4) / 4;
            // §3.2: Φ_s = 12 EI / (κ G A L0²), κ = 6(1+ν)/(7+6ν); Φ_s = 0 is Euler–Bernoulli.
            const double kappa = 6 * (1 + params.poisson) / (7 + 6 * params.poisson);
            const double phi = timoshenko ? 12 * E * I / (kappa * G * A * L0 * L0) : 0;
            const BeamStiffness got = beams.stiffness(k);
            const double EI_L = E * I / L0;
            CHECK(got.kb4 == Approx(EI_L * (4 + phi) / (1 + phi)).epsilon(1e-14));
            CHECK(got.kb2 == Approx(EI_L * (2 - phi) / (1 + phi)).epsilon(1e-14));
            CHECK(got.ks6 == Approx(6 * EI_L / (1 + phi)).epsilon(1e-14));
            CHECK(got.k_a == Approx(E * A / L0).epsilon(1e-14));
            CHECK(got.k_t == Approx(G * 2 * I / L0).epsilon(1e-14));
            if (timoshenko) CHECK(phi > 0.05);  // the two theories are told apart
            // The frame: axis along the bonding chord, a unit normal across it.
            const BeamFrame f = beams.frame(k);
            const Vec3 n0 = (p.x[beams.j(k)] - p.x[beams.i(k)]) / norm(p.x[beams.j(k)] - p.x[beams.i(k)]);
            CHECK(norm(f.a_i - n0) < 1e-15);
            CHECK(std::fabs(dot(f.b_i, n0)) < 1e-15);
            CHECK(norm(f.b_i) == Approx(1).epsilon(1e-15));
        }
    }
}

TEST_CASE("a beam set refuses to bond a particle that is already turned, naming the bond", "[beam]") {
    const Sample s = three_bonds();
    ParticleState p = make_particle_state(s, 1);
    p.q[3] = normalized(Quat{1, 0.01, 0, 0});
    try {
        const BeamSet beams(s, p, BeamParams{});
        FAIL("a turned particle was bonded");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("sample.bonds[2] (1, 3)") != std::string::npos);
        CHECK(std::string(e.what()).find("particle 3 is turned") != std::string::npos);
    }
}
