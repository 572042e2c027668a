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

TEST_CASE("surface insertion: spheres start apart, at least drop_min above the floor",
          "[engine][sample][deposition]") {
    // Batches inserted one above the other without stepping: the later ones land on the
    // earlier ones' column heights (a pile in the air), never inside them.
    DepositionControls ctl;
    ctl.drop_min = 0.5;
    ctl.drop_max = 2.0;
    const SampleParams sp = small_sample();
    Deposition d(sp, deposition_contacts(), 5, ctl);
    for (int b = 0; b < 4; ++b) d.insert_batch();
    const auto& x = d.positions();
    const auto& r = d.radii();
    REQUIRE(r.size() > 100);
    double min_gap = 1e300, min_floor_gap = 1e300, max_wall = -1e300;
    for (std::size_t i = 0; i < r.size(); ++i) {
        min_floor_gap = std::min(min_floor_gap, x[i].z - r[i]);
        max_wall = std::max(max_wall, std::hypot(x[i].x, x[i].y) + r[i] - 0.5 * sp.diameter());
        for (std::size_t j = i + 1; j < r.size(); ++j) min_gap = std::min(min_gap, norm(x[j] - x[i]) - r[i] - r[j]);
    }
    CHECK(min_gap > 0.0);
    CHECK(min_floor_gap >= ctl.drop_min);
    CHECK(max_wall <= 0.0);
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
    // Both fill the container to H: the kept count is near the target N (which of the two
    // holds more depends on the last bits of a 500-sphere pile: 349 and 429 to 533 were seen).
    for (const Packing* pk : {&ps, &pl}) {
        CHECK(pk->radius.size() > 0.6 * sp.particles);
        CHECK(pk->radius.size() < 1.25 * sp.particles);
    }
}

TEST_CASE("surface insertion fills a small container to H: a full layer defers its remaining spheres",
          "[engine][sample][deposition]") {
    // N = 300: D = 108 R_min holds only tens of spheres per layer. Stacking a whole batch there
    // built towers still falling when the pile top was measured; deposition stopped after one
    // batch with the pile at half height.
    SampleParams sp;
    sp.particles = 300;
    DepositionControls ctl;
    ctl.max_relax_steps = 2000;
    Deposition d(sp, deposition_contacts(), 1, ctl);
    const Packing p = d.run({}, nullptr);
    double top = 0, volume = 0;
    for (std::size_t i = 0; i < p.radius.size(); ++i) {
        top = std::max(top, p.position[i].z + p.radius[i]);
        volume += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    }
    INFO("N " << p.radius.size() << " top " << top << " H " << sp.height() << " batches " << p.stats.batches);
    CHECK(top > sp.height() - 2.0 * sp.radius_ratio);
    CHECK(top <= sp.height());
    // Solid fraction of a sedimented frictional packing, not of a half-filled container.
    const double solid = volume / (M_PI * 0.25 * sp.diameter() * sp.diameter() * sp.height());
    CHECK(solid > 0.4);
    CHECK(solid < 0.65);
}

TEST_CASE("relax_wakes_sleepers integrates every sphere in the final relaxation, the default keeps sleepers frozen",
          "[engine][sample][deposition]") {
    const SampleParams sp = small_sample();
    DepositionControls frozen;
    frozen.max_relax_steps = 1000;
    DepositionControls woken = frozen;
    woken.relax_wakes_sleepers = true;
    Deposition df(sp, deposition_contacts(), 9, frozen), dw(sp, deposition_contacts(), 9, woken);
    const Packing pf = df.run({}, nullptr), pw = dw.run({}, nullptr);
    // Identical sedimentation (same seed and controls up to the relaxation) ...
    REQUIRE(pf.stats.batch_steps == pw.stats.batch_steps);
    REQUIRE(pf.inserted == pw.inserted);
    REQUIRE(pf.stats.relax_steps == 1000);
    REQUIRE(pw.stats.relax_steps == 1000);
    // ... then every inserted sphere is awake in each of the 1000 woken relaxation steps,
    // while the default leaves the buried sleepers (§2.2 item 6) out.
    const double relax_active_woken = pw.stats.active_steps - pw.stats.active_steps_before_relax();
    CHECK(relax_active_woken == Approx(double(pw.inserted) * 1000.0));
    CHECK(pf.stats.active_steps - pf.stats.active_steps_before_relax() < 0.9 * double(pf.inserted) * 1000.0);
}
