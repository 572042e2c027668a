// The dense beam array: swap-remove keeps every surviving beam reachable through its bond id,
// and bond status answers intact / broken / none for the contact stage.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <vector>

#include "beam/beam_set.hpp"

using namespace rockdem;

TEST_CASE("swap-remove of broken beams fixes up the back-references", "[beam]") {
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
