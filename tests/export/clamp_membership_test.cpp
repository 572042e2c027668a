// The export's clamped-layer flags agree with the engine's own selection (§6.1).
#include <catch2/catch.hpp>

#include <algorithm>

#include "dynamics/particle_state.hpp"
#include "export/clamp_membership.hpp"
#include "export/export_fixture.hpp"
#include "loading/clamp_layers.hpp"

using namespace rockdem;
using namespace rockdem::exporter;

TEST_CASE("clamp_membership marks exactly the particles select_clamp_layers clamps", "[export][clamp]") {
    const Sample s = test::lattice_sample();
    for (double h : {test::kClampThickness, 2.5, 4.5}) {
        auto p = make_particle_state(s, 1.0);
        const ClampLayers layers = select_clamp_layers(p, h);
        const auto mine = clamp_membership(s, h);
        REQUIRE(mine.has_value());
        for (std::size_t q = 0; q < s.size(); ++q) CHECK(static_cast<bool>((*mine)[q]) == p.clamped(q));
        CHECK(layers.bottom.size() + layers.top.size() ==
              static_cast<std::size_t>(std::count(mine->begin(), mine->end(), 1)));
    }
    // Planted: the lowest and the highest row of 9 particles each.
    const auto m = clamp_membership(s, test::kClampThickness);
    CHECK(std::count(m->begin(), m->end(), 1) == 18);
    CHECK((*m)[0] == 1);
    CHECK((*m)[9] == 0);
    CHECK((*m)[53] == 1);
}

TEST_CASE("clamp_membership is not derivable where the engine refuses the layers", "[export][clamp]") {
    const Sample s = test::lattice_sample();
    CHECK_FALSE(clamp_membership(s, 0).has_value());
    CHECK_FALSE(clamp_membership(s, 7).has_value());   // the middle rows would be in both clamps
    CHECK(clamp_thickness_of(R"({"loading":{"clamp_thickness":1.5}})") == 1.5);
    CHECK(clamp_thickness_of("{}") == 15);             // docs/model.md's default
    CHECK_FALSE(clamp_thickness_of(R"({"loading":{"clamp_thickness":"thick"}})").has_value());
}
