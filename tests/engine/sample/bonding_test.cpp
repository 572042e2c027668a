// Bonding networks (docs/model.md §2.3) on configurations with a known answer, and the figures.
#include <catch2/catch.hpp>

#include <cmath>

#include "rockdem/prepare.hpp"
#include "sample/bonding.hpp"

using namespace rockdem;

namespace {
/// n×n×n simple cubic lattice of touching unit spheres, slightly jittered so that the Delaunay
/// tetrahedrization is unique; each pair of lattice neighbours overlaps by 1e-4.
void lattice(int n, std::vector<Vec3>& x, std::vector<double>& r) {
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double e = 1e-6 * ((i * 7 + j * 13 + k * 29) % 11);
                x.push_back({2.0 * i + e, 2.0 * j - e, 2.0 * k + 0.5 * e});
                r.push_back(1.0 + 1e-4);
            }
}
}  // namespace

TEST_CASE("contact network of a cubic lattice bonds exactly the lattice neighbours", "[engine][sample]") {
    std::vector<Vec3> x;
    std::vector<double> r;
    lattice(5, x, r);
    BeamParams b;  // contact network, g_tol = 1e-3
    const BondingResult res = bond_particles(x, r, b, 5.0);
    CHECK(res.bonds.size() == std::size_t(3 * 5 * 5 * 4));  // 3 axes × 25 lines × 4 links
    for (const auto& bond : res.bonds) {
        CHECK(bond.rest_length == Approx(2.0).margin(1e-4));
        CHECK(bond.radius == Approx(1.0 + 1e-4));
        CHECK(bond.i < bond.j);
    }
    // Face diagonals (gap 0.83) are Delaunay edges but no contacts.
    CHECK(res.triangulation_edges > std::int64_t(res.bonds.size()));
}

TEST_CASE("delaunay and regular networks keep all non-sliver edges up to g_max", "[engine][sample]") {
    std::vector<Vec3> x;
    std::vector<double> r;
    lattice(4, x, r);
    BeamParams b;
    b.network = BeamNetwork::delaunay;
    const BondingResult del = bond_particles(x, r, b, 5.0);
    b.network = BeamNetwork::regular;
    const BondingResult reg = bond_particles(x, r, b, 5.0);
    // Lattice neighbours (gap 0) and face diagonals (gap 2√2 − 2 = 0.83 > 0.5) : only neighbours
    // pass g_max = 0.5 min(R); body diagonals (gap 1.46) never.
    CHECK(del.bonds.size() == std::size_t(3 * 4 * 4 * 3));
    CHECK(reg.bonds.size() == del.bonds.size());
}

TEST_CASE("figures: porosity and contact numbers in closed form", "[engine][sample]") {
    Sample s;
    s.position = {{0, 0, 1}, {0, 0, 3}, {0, 0, 5.5}};
    s.radius = {1, 1, 1.5};
    s.bonds = {Bond{0, 1, 2, 1}, Bond{1, 2, 2.5, 1}};
    s.diameter = 4;
    s.height = 8;
    SampleParams p;
    measure_sample(s, p);
    const double solid = 4.0 / 3.0 * M_PI * (1 + 1 + 3.375);
    CHECK(s.figures.porosity == Approx(1 - solid / (M_PI * 4 * 8)));
    CHECK(s.figures.mean_contacts == Approx(4.0 / 3.0));
    REQUIRE(s.figures.contact_histogram.size() == 3);
    CHECK(s.figures.contact_histogram[1] == 2);
    CHECK(s.figures.contact_histogram[2] == 1);
    CHECK(s.figures.final_height == Approx(7.0));
    CHECK(s.figures.max_overlap == 0);  // touching, not overlapping
    CHECK(s.figures.radius_density.size() == s.figures.radius_target.size());
}
