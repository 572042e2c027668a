// CGAL lives here and nowhere else in the engine (style.md, tests/engine/engine_boundaries.cpp).
#include "sample/triangulation.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace rockdem {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

using DelaunayVb = CGAL::Triangulation_vertex_base_with_info_3<int32_t, K>;
using DelaunayTds = CGAL::Triangulation_data_structure_3<DelaunayVb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, DelaunayTds>;

using RegularVb = CGAL::Triangulation_vertex_base_with_info_3<int32_t, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using RegularCb = CGAL::Regular_triangulation_cell_base_3<K>;
using RegularTds = CGAL::Triangulation_data_structure_3<RegularVb, RegularCb>;
using Regular = CGAL::Regular_triangulation_3<K, RegularTds>;

/// Collects the six edges of every finite cell that passes the hull filter.
template <class Triangulation>
std::vector<CandidatePair> collect_edges(const Triangulation& tri, double limit) {
    std::vector<CandidatePair> edges;
    edges.reserve(tri.number_of_finite_cells() * 6);
    for (auto c = tri.finite_cells_begin(); c != tri.finite_cells_end(); ++c) {
        if (limit > 0) {
            bool on_hull = false;
            for (int f = 0; f < 4; ++f) on_hull = on_hull || tri.is_infinite(c->neighbor(f));
            if (on_hull) {
                // Circumradius of the centres (not the power sphere): the §2.3 sliver test.
                const K::Construct_point_3 bare;
                const K::Point_3 p0 = bare(c->vertex(0)->point()), p1 = bare(c->vertex(1)->point());
                const K::Point_3 p2 = bare(c->vertex(2)->point()), p3 = bare(c->vertex(3)->point());
                const double r2 = CGAL::squared_distance(CGAL::circumcenter(p0, p1, p2, p3), p0);
                if (r2 > limit * limit) continue;
            }
        }
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
                const int32_t i = c->vertex(a)->info(), j = c->vertex(b)->info();
                edges.push_back({std::min(i, j), std::max(i, j)});
            }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

}  // namespace

std::vector<CandidatePair> triangulation_edges(std::span<const Vec3> x, std::span<const double> radius,
                                               TriangulationKind kind, double hull_circumradius_limit) {
    if (x.size() != radius.size()) throw std::invalid_argument("triangulation_edges: positions and radii differ in size");
    if (x.size() < 4) return {};
    if (kind == TriangulationKind::delaunay) {
        std::vector<std::pair<K::Point_3, int32_t>> points;
        points.reserve(x.size());
        for (std::size_t i = 0; i < x.size(); ++i)
            points.emplace_back(K::Point_3(x[i].x, x[i].y, x[i].z), static_cast<int32_t>(i));
        const Delaunay tri(points.begin(), points.end());
        return collect_edges(tri, hull_circumradius_limit);
    }
    std::vector<std::pair<K::Weighted_point_3, int32_t>> points;
    points.reserve(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
        points.emplace_back(K::Weighted_point_3(K::Point_3(x[i].x, x[i].y, x[i].z), radius[i] * radius[i]),
                            static_cast<int32_t>(i));
    const Regular tri(points.begin(), points.end());
    return collect_edges(tri, hull_circumradius_limit);
}

}  // namespace rockdem
