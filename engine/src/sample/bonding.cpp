#include "sample/bonding.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "neighbor/hierarchical_grid.hpp"
#include "sample/triangulation.hpp"

namespace rockdem {

namespace {
double surface_gap(const Vec3& a, const Vec3& b, double r_a, double r_b) { return norm(b - a) - (r_a + r_b); }
}  // namespace

Bond make_bond(int32_t i, int32_t j, std::span<const Vec3> x, std::span<const double> radius, double radius_factor) {
    Bond b;
    b.i = std::min(i, j);
    b.j = std::max(i, j);
    b.rest_length = norm(x[b.j] - x[b.i]);
    b.radius = radius_factor * std::min(radius[b.i], radius[b.j]);
    return b;
}

BondingResult bond_particles(std::span<const Vec3> x, std::span<const double> radius, const BeamParams& beams,
                             double radius_mode) {
    // prepare_sample checked the configuration (config_rules.hpp).
    assert(beams.gap_tolerance >= 0 && beams.radius_factor > 0);
    BondingResult out;
    std::vector<CandidatePair> chosen;
    if (beams.network == BeamNetwork::contact) {
        const auto edges = triangulation_edges(x, radius, TriangulationKind::delaunay);
        out.triangulation_edges = static_cast<int64_t>(edges.size());
        for (const auto& e : edges)
            if (surface_gap(x[e.i], x[e.j], radius[e.i], radius[e.j]) <=
                beams.gap_tolerance * std::min(radius[e.i], radius[e.j]))
                chosen.push_back(e);
        // Overlapping pairs the centre triangulation missed (§2.3 item 3).
        std::vector<CandidatePair> overlapping;
        HierarchicalGrid grid;
        grid.find(x, radius, 0.0, {}, overlapping);
        std::vector<CandidatePair> missing;
        std::set_difference(overlapping.begin(), overlapping.end(), edges.begin(), edges.end(),
                            std::back_inserter(missing));
        out.added_contacts = static_cast<int64_t>(missing.size());
        std::vector<CandidatePair> merged;
        std::merge(chosen.begin(), chosen.end(), missing.begin(), missing.end(), std::back_inserter(merged));
        chosen.swap(merged);
    } else {
        const auto kind = beams.network == BeamNetwork::regular ? TriangulationKind::regular : TriangulationKind::delaunay;
        const auto edges = triangulation_edges(x, radius, kind, 2.0 * radius_mode);
        out.triangulation_edges = static_cast<int64_t>(edges.size());
        for (const auto& e : edges)
            if (surface_gap(x[e.i], x[e.j], radius[e.i], radius[e.j]) <= 0.5 * std::min(radius[e.i], radius[e.j]))
                chosen.push_back(e);
    }
    out.bonds.reserve(chosen.size());
    for (const auto& p : chosen) out.bonds.push_back(make_bond(p.i, p.j, x, radius, beams.radius_factor));
    return out;
}

}  // namespace rockdem
