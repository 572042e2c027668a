#pragma once
// Bonding (docs/model.md §2.3): which pairs of a packing at rest become beams.
//   contact  (default): Delaunay edges with surface gap g_ij ≤ g_tol·min(R_i,R_j), plus every
//            overlapping pair that is no Delaunay edge (with 1:20 radii a big–big contact can be
//            "shadowed" by a small sphere's centre and miss the centre triangulation).
//   delaunay: all Delaunay edges with g_ij ≤ 0.5 min(R_i,R_j), surface slivers removed
//            (edges only in hull tetrahedra of circumradius > 2R̄).
//   regular:  as delaunay, on the regular (power) triangulation with weights R_i². For strongly
//            polydisperse spheres its edges are the radical-Voronoi neighbours: every touching
//            pair is an edge (no shadowing), and a big sphere is not linked across a pore to a
//            small sphere that only its centre "sees".
#include <span>
#include <vector>

#include "rockdem/params.hpp"
#include "rockdem/sample.hpp"

namespace rockdem {

struct BondingResult {
    std::vector<Bond> bonds;          ///< sorted by (i, j)
    int64_t triangulation_edges = 0;
    int64_t added_contacts = 0;
};

/// Throws std::invalid_argument naming beams.gap_tolerance / beams.radius_factor when invalid.
BondingResult bond_particles(std::span<const Vec3> x, std::span<const double> radius, const BeamParams& beams,
                             double radius_mode);

/// Beam of rest length |x_j − x_i| and radius λ·min(R_i,R_j) (§2.3 item 5, §3.1).
Bond make_bond(int32_t i, int32_t j, std::span<const Vec3> x, std::span<const double> radius, double radius_factor);

}  // namespace rockdem
