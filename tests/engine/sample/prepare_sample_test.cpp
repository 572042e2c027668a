// Prepared samples (docs/model.md §2): sedimented by real dynamics, inside the container, barely
// overlapping, deterministic, with contact figures in stated bounds. Each preparation runs once
// per test case (ctest runs each case in its own process).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "rockdem/prepare.hpp"
#include "sample/radius_distribution.hpp"

using namespace rockdem;

namespace {

SampleParams params_for(int n) {
    SampleParams p;
    p.particles = n;
    return p;
}

const Sample& sample_500() {
    static const Sample s = prepare_sample(params_for(500), BeamParams{}, 11);
    return s;
}

const Sample& sample_2000() {
    static const Sample s = prepare_sample(params_for(2000), BeamParams{}, 3);
    return s;
}

/// Every particle inside the container; wall and floor contacts are Hertzian, so a particle
/// may press into them by a small overlap, bounded here by 5 % of its radius.
void check_inside_container(const Sample& s) {
    REQUIRE(s.size() > 0);
    INFO("N = " << s.size() << ", D = " << s.diameter << ", H = " << s.height);
    int outside = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const Vec3& x = s.position[i];
        const double r = s.radius[i];
        const bool inside = x.z - r >= -0.05 * r && x.z + r <= s.height &&
                            std::hypot(x.x, x.y) + r <= 0.5 * s.diameter + 0.05 * r;
        outside += inside ? 0 : 1;
    }
    CHECK(outside == 0);
    CHECK(s.figures.final_height <= s.height);
    // Trimming at H happened on a pile that had reached H (within one largest diameter).
    CHECK(s.figures.final_height > s.height - 2 * 20.0);
}

/// g_dep = 1e-6 gives ≈ 0.6 % lithostatic overlap strain at the bottom of the full sample
/// (§2.2); a small sphere wedged between big ones carries more, which the 12 % bound allows for.
void check_overlaps(const Sample& s) {
    CHECK(s.figures.max_overlap < 0.12);
    CHECK(s.figures.max_overlap > 0);  // gravity really loaded the contacts
}

}  // namespace

// ctest runs every TEST_CASE in its own process, so each prepared sample has one TEST_CASE.
TEST_CASE("N = 500 sample: inside the container, small overlaps, identical for the same seed",
          "[engine][sample][prepare]") {
    const Sample& s = sample_500();
    check_inside_container(s);
    check_overlaps(s);
    const Sample again = prepare_sample(params_for(500), BeamParams{}, 11);
    REQUIRE(again.size() == s.size());
    CHECK(again.radius == s.radius);
    bool same_positions = true;
    for (std::size_t i = 0; i < s.size(); ++i)
        same_positions = same_positions && again.position[i].x == s.position[i].x &&
                         again.position[i].y == s.position[i].y && again.position[i].z == s.position[i].z;
    CHECK(same_positions);
    REQUIRE(again.bonds.size() == s.bonds.size());
    bool same_bonds = true;
    for (std::size_t k = 0; k < s.bonds.size(); ++k)
        same_bonds = same_bonds && again.bonds[k].i == s.bonds[k].i && again.bonds[k].j == s.bonds[k].j &&
                     again.bonds[k].rest_length == s.bonds[k].rest_length;
    CHECK(same_bonds);
}

TEST_CASE("N = 2000 sample: inside the container, small overlaps, counts and contact number in bounds",
          "[engine][sample][prepare]") {
    const Sample& s = sample_2000();
    check_inside_container(s);
    check_overlaps(s);
    const SampleFigures& f = s.figures;
    INFO("N " << f.particles << " beams " << f.beams << " <n_c> " << f.mean_contacts << " Phi " << f.porosity);
    // N between the paper's Φ = 0.56 and a dense frictional packing Φ = 0.35 at the default
    // σ_R = 0.68 (⟨R³⟩ = 1091, §1.2: N = 2000·(1−Φ)/0.44·800/1091 = 1470 … 2170), with 10 %
    // slack for the wall layer of a small container.
    CHECK(f.particles >= 1320);
    CHECK(f.particles <= 2390);
    CHECK(f.porosity > 0.35);
    CHECK(f.porosity < 0.56);
    // Frictional sedimented packings: ⟨n_c⟩ between 3 (isostatic with friction, minus rattlers)
    // and 6.5; beams never more than the Delaunay edges plus added contacts.
    CHECK(f.mean_contacts >= 3.0);
    CHECK(f.mean_contacts <= 6.5);
    CHECK(f.beams == static_cast<int64_t>(s.bonds.size()));
    CHECK(f.beams <= f.triangulation_edges + f.added_contacts);
    // Every beam joins a pair within the gap tolerance (contact network, default g_tol min R).
    const double g_tol = BeamParams{}.gap_tolerance;
    int loose = 0;
    for (const auto& b : s.bonds)
        loose += b.rest_length - (s.radius[b.i] + s.radius[b.j]) <= g_tol * std::min(s.radius[b.i], s.radius[b.j]) + 1e-12 ? 0 : 1;
    CHECK(loose == 0);
    // The sample's radii still follow the target (Kolmogorov–Smirnov, α = 0.001): trimming and
    // insertion order do not select sizes.
    std::vector<double> r = s.radius;
    std::sort(r.begin(), r.end());
    const RadiusDistribution target(SampleParams{});
    double d = 0;
    const double n = double(r.size());
    for (std::size_t k = 0; k < r.size(); ++k) {
        const double cdf = target.cdf(r[k]);
        d = std::max({d, cdf - double(k) / n, double(k + 1) / n - cdf});
    }
    CHECK(d < 1.949 / std::sqrt(n));
    CHECK(f.method == "dynamic");
    CHECK(f.deposition_steps > 10000);  // the particles really fell and collided
}

TEST_CASE("unknown deposition methods are rejected with the field name", "[engine][sample]") {
    SampleParams p = params_for(500);
    p.deposition.method = "geometric";
    CHECK_THROWS_WITH(prepare_sample(p, BeamParams{}, 1), Catch::Contains("sample.deposition.method"));
    p.deposition.method = "dynamic";
    p.deposition.gravity = -1;
    CHECK_THROWS_WITH(prepare_sample(p, BeamParams{}, 1), Catch::Contains("sample.deposition.gravity"));
}

TEST_CASE("preparation can be cancelled", "[engine][sample]") {
    CancelFlag cancel{false};
    int calls = 0;
    CHECK_THROWS_AS(prepare_sample(params_for(500), BeamParams{}, 1,
                                   [&](const Progress& p) {
                                       CHECK(p.phase == Phase::preparing);
                                       if (++calls == 2) cancel = true;
                                   },
                                   &cancel),
                    Cancelled);
}
