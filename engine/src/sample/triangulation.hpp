#pragma once
// Edges of the 3D Delaunay tetrahedrization of the particle centres, or of the regular
// (weighted, power) triangulation with weights R_i² (docs/model.md §2.3). The only engine file
// that includes CGAL is triangulation.cpp.
#include <span>
#include <vector>

#include "neighbor/pair_search.hpp"
#include "rockdem/vec3.hpp"

namespace rockdem {

enum class TriangulationKind { delaunay, regular };

/// Unique edges (i < j, sorted) of the finite tetrahedra. When `hull_circumradius_limit` > 0,
/// tetrahedra with a convex-hull facet whose circumradius exceeds the limit are ignored, so an
/// edge that belongs only to such surface slivers is dropped (§2.3 item 4).
/// Regular: points hidden by heavier neighbours get no edges (only happens for deep overlaps).
std::vector<CandidatePair> triangulation_edges(std::span<const Vec3> x, std::span<const double> radius,
                                               TriangulationKind kind, double hull_circumradius_limit = 0);

}  // namespace rockdem
