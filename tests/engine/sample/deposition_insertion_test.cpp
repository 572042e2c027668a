// Surface insertion (sample/deposition.hpp, DepositionControls::Insertion::surface): every sphere
// starts a drop height δ ∈ [δ_min, δ_max] above whatever it would meet falling straight down,
// so no sphere overlaps anything at insertion, and a batch needs only the time of its short drop
// instead of the 1–3 R_max fall of the §2.2 slab.
#include <catch2/catch.hpp>

#include <cmath>

#include "sample/deposition.hpp"

using namespace rockdem;

namespace {

SampleParams small_sample() {
    SampleParams p;
    p.particles = 500;
    return p;
}

ContactParams deposition_contacts() {
    ContactParams c;
    c.friction = 0.5;
    c.damping = 25.0;
    return c;
}

}  // namespace

TEST_CASE("surface insertion: spheres start apart, at least drop_min above what is below them",
          "[engine][sample][deposition]") {
    // One step per batch: batches pile up in the air, each inserted above the previous ones.
    // After 100 relaxation steps from rest a sphere has fallen g t²/2 = 5e-3 R_min ≪ δ_min.
    DepositionControls ctl;
    ctl.max_batch_steps = 1;
    ctl.max_relax_steps = 100;
    ctl.drop_min = 0.5;
    ctl.drop_max = 2.0;
    ctl.dt = 1.0;
    const SampleParams sp = small_sample();
    Deposition d(sp, deposition_contacts(), 5, ctl);
    const Packing p = d.run({}, nullptr);
    REQUIRE(p.radius.size() > 50);
    const double fallen = 0.5 * sp.deposition.gravity * double(p.steps * p.steps);
    REQUIRE(fallen < 0.1);
    double min_gap = 1e300;
    for (std::size_t i = 0; i < p.radius.size(); ++i) {
        min_gap = std::min(min_gap, p.position[i].z - p.radius[i]);  // the floor
        for (std::size_t j = i + 1; j < p.radius.size(); ++j)
            min_gap = std::min(min_gap, norm(p.position[j] - p.position[i]) - p.radius[i] - p.radius[j]);
    }
    // The closest approach of two spheres is along the vertical only if one sits straight above
    // the other; a slanted pair is closer than δ in distance but never overlapping.
    CHECK(min_gap > 0.0);
    double min_floor_gap = 1e300;
    for (std::size_t i = 0; i < p.radius.size(); ++i) min_floor_gap = std::min(min_floor_gap, p.position[i].z - p.radius[i]);
    CHECK(min_floor_gap >= ctl.drop_min - fallen - 1e-9);
}

TEST_CASE("surface insertion takes fewer steps per batch than the slab fall", "[engine][sample][deposition]") {
    // A slab batch cannot rest before it has fallen through the slab: t ≥ sqrt(2·3R_max/g).
    // A surface batch is capped at twice its longest drop: t ≤ 2 sqrt(2 δ_max/g), 3.5× shorter.
    const SampleParams sp = small_sample();
    const double g = sp.deposition.gravity, r_max = sp.radius_ratio;
    DepositionControls surface;
    surface.max_relax_steps = 100;
    DepositionControls slab = surface;
    slab.insertion = DepositionControls::Insertion::slab;
    Deposition ds(sp, deposition_contacts(), 7, surface), dl(sp, deposition_contacts(), 7, slab);
    const Packing ps = ds.run({}, nullptr), pl = dl.run({}, nullptr);
    const double per_batch_surface = double(ps.stats.batch_steps) / double(ps.stats.batches);
    const double per_batch_slab = double(pl.stats.batch_steps) / double(pl.stats.batches);
    CHECK(per_batch_slab * dl.dt() >= std::sqrt(2.0 * 3.0 * r_max / g));
    CHECK(per_batch_surface * ds.dt() <= 2.0 * std::sqrt(2.0 * surface.drop_max / g) + 256 * ds.dt());
    CHECK(per_batch_surface < 0.5 * per_batch_slab);
    // Both fill the container to H with a comparable number of spheres.
    CHECK(ps.radius.size() > 0.7 * pl.radius.size());
    CHECK(ps.radius.size() < 1.3 * pl.radius.size());
}
