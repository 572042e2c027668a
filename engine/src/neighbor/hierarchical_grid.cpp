#include "neighbor/hierarchical_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rockdem {

namespace {

int cell_coord(double p, double origin, double cell, int n) {
    const int c = static_cast<int>(std::floor((p - origin) / cell));
    return std::clamp(c, 0, n - 1);
}

}  // namespace

void HierarchicalGrid::find(std::span<const Vec3> x, std::span<const double> radius, double skin,
                            const ExcludedPairs& excluded, std::vector<CandidatePair>& out) {
    search(x, radius, skin, excluded, {}, out);
}

void HierarchicalGrid::find_moving(std::span<const Vec3> x, std::span<const double> radius, double skin,
                                   std::span<const uint8_t> moving, std::vector<CandidatePair>& out) {
    if (moving.size() != x.size())
        throw std::invalid_argument("HierarchicalGrid: " + std::to_string(x.size()) + " positions but " +
                                    std::to_string(moving.size()) + " moving flags");
    search(x, radius, skin, {}, moving, out);
}

void HierarchicalGrid::search(std::span<const Vec3> x, std::span<const double> radius, double skin,
                              const ExcludedPairs& excluded, std::span<const uint8_t> moving,
                              std::vector<CandidatePair>& out) {
    const bool filter = !moving.empty();
    out.clear();
    const auto n = static_cast<int32_t>(x.size());
    if (n < 2) return;

    // Bounding box and radius range.
    Vec3 lo = x[0], hi = x[0];
    double r_min = radius[0], r_max = radius[0];
    for (int32_t i = 0; i < n; ++i) {
        if (!is_finite(x[i]) || !(radius[i] > 0))
            throw std::invalid_argument("HierarchicalGrid: particle " + std::to_string(i) +
                                        " has a non-finite position or a non-positive radius");
        lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
        hi = {std::max(hi.x, x[i].x), std::max(hi.y, x[i].y), std::max(hi.z, x[i].z)};
        r_min = std::min(r_min, radius[i]);
        r_max = std::max(r_max, radius[i]);
    }
    origin_ = lo;
    const Vec3 extent = hi - lo;

    // Levels by powers of two of R/R_min.
    int n_levels = 1;
    while (n_levels < 30 && r_max >= std::ldexp(r_min, n_levels)) ++n_levels;
    levels_.assign(n_levels, Level{});
    level_of_.resize(n);
    for (int32_t i = 0; i < n; ++i) {
        int k = 0;
        while (k + 1 < n_levels && radius[i] >= std::ldexp(r_min, k + 1)) ++k;
        level_of_[i] = static_cast<int8_t>(k);
        levels_[k].r_max = std::max(levels_[k].r_max, radius[i]);
    }

    // Each level: cell edge 2 R_max(k) + skin, enlarged if the box is so sparse that the cell
    // array would dwarf the particle count; then a counting sort of the members by cell.
    const double cell_cap = 8.0 * n + 64.0;
    for (int k = 0; k < n_levels; ++k) {
        Level& L = levels_[k];
        if (L.r_max == 0) continue;
        L.cell = 2.0 * L.r_max + skin;
        for (;;) {
            L.nx = static_cast<int>(extent.x / L.cell) + 1;
            L.ny = static_cast<int>(extent.y / L.cell) + 1;
            L.nz = static_cast<int>(extent.z / L.cell) + 1;
            const double cells = double(L.nx) * L.ny * L.nz;
            if (cells <= cell_cap) break;
            L.cell *= std::max(1.01, std::cbrt(cells / cell_cap));
        }
        L.cell_start.assign(std::size_t(L.nx) * L.ny * L.nz + 1, 0);
    }
    auto cell_of = [&](const Level& L, const Vec3& p) {
        const int cx = cell_coord(p.x, origin_.x, L.cell, L.nx);
        const int cy = cell_coord(p.y, origin_.y, L.cell, L.ny);
        const int cz = cell_coord(p.z, origin_.z, L.cell, L.nz);
        return (std::size_t(cz) * L.ny + cy) * L.nx + cx;
    };
    for (int32_t i = 0; i < n; ++i) ++levels_[level_of_[i]].cell_start[cell_of(levels_[level_of_[i]], x[i]) + 1];
    for (auto& L : levels_) {
        if (L.r_max == 0) continue;
        for (std::size_t c = 1; c < L.cell_start.size(); ++c) L.cell_start[c] += L.cell_start[c - 1];
        L.members.assign(L.cell_start.back(), 0);
    }
    {
        std::vector<std::vector<int32_t>> fill(n_levels);
        for (int k = 0; k < n_levels; ++k)
            fill[k].assign(levels_[k].cell_start.begin(),
                           levels_[k].cell_start.empty() ? levels_[k].cell_start.begin()
                                                         : levels_[k].cell_start.end() - 1);
        // With moving flags, two passes: the moving members of each cell first.
        for (int pass = filter ? 0 : 1; pass < 2; ++pass) {
            for (int32_t i = 0; i < n; ++i) {
                if (filter && (moving[i] != 0) != (pass == 0)) continue;
                Level& L = levels_[level_of_[i]];
                L.members[fill[level_of_[i]][cell_of(L, x[i])]++] = i;
            }
            if (pass == 0)
                for (int k = 0; k < n_levels; ++k) levels_[k].moving_end = fill[k];
        }
    }

    // Search from the smaller member of each pair.
    // A second thread pays off only for large sets (fork/join and, on a shared machine, a
    // descheduled partner stalling the barrier).
    int threads = 1;
#ifdef _OPENMP
    if (n >= 8192) threads = omp_get_max_threads();
#endif
    per_thread_.resize(threads);
    for (auto& v : per_thread_) v.clear();
#pragma omp parallel num_threads(threads)
    {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        auto& mine = per_thread_[t];
#pragma omp for schedule(static)
        for (int32_t i = 0; i < n; ++i) {
            const Vec3 p = x[i];
            const double r_i = radius[i];
            const int a = level_of_[i];
            for (int b = a; b < n_levels; ++b) {
                const Level& L = levels_[b];
                if (L.r_max == 0) continue;
                const double range = r_i + L.r_max + skin;
                const int x0 = cell_coord(p.x - range, origin_.x, L.cell, L.nx);
                const int x1 = cell_coord(p.x + range, origin_.x, L.cell, L.nx);
                const int y0 = cell_coord(p.y - range, origin_.y, L.cell, L.ny);
                const int y1 = cell_coord(p.y + range, origin_.y, L.cell, L.ny);
                const int z0 = cell_coord(p.z - range, origin_.z, L.cell, L.nz);
                const int z1 = cell_coord(p.z + range, origin_.z, L.cell, L.nz);
                auto visit = [&](int32_t begin, int32_t end) {
                    for (int32_t m = begin; m < end; ++m) {
                        const int32_t j = L.members[m];
                        if (b == a && j <= i) continue;
                        if (!within_reach(p, x[j], r_i, radius[j], skin)) continue;
                        if (excluded.contains(i, j)) continue;
                        mine.push_back({std::min(i, j), std::max(i, j)});
                    }
                };
                const bool frozen = filter && !moving[i];
                for (int cz = z0; cz <= z1; ++cz)
                    for (int cy = y0; cy <= y1; ++cy) {
                        const std::size_t row = (std::size_t(cz) * L.ny + cy) * L.nx;
                        if (!frozen) {
                            visit(L.cell_start[row + x0], L.cell_start[row + x1 + 1]);
                        } else {
                            // A frozen particle pairs with the moving members only.
                            for (int cx = x0; cx <= x1; ++cx) visit(L.cell_start[row + cx], L.moving_end[row + cx]);
                        }
                    }
            }
        }
    }

    // Deterministic output: counting sort by i, then sort each row by j.
    std::vector<int32_t> row_start(std::size_t(n) + 1, 0);
    std::size_t total = 0;
    for (const auto& v : per_thread_) {
        total += v.size();
        for (const auto& pr : v) ++row_start[pr.i + 1];
    }
    for (int32_t i = 0; i < n; ++i) row_start[i + 1] += row_start[i];
    out.resize(total);
    {
        std::vector<int32_t> fill(row_start.begin(), row_start.end() - 1);
        for (const auto& v : per_thread_)
            for (const auto& pr : v) out[fill[pr.i]++] = pr;
    }
    for (int32_t i = 0; i < n; ++i)
        if (row_start[i + 1] - row_start[i] > 1)
            std::sort(out.begin() + row_start[i], out.begin() + row_start[i + 1]);
}

}  // namespace rockdem
