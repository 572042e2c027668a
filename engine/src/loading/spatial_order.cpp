#include "loading/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rockdem {

namespace {
/// Spreads the low 21 bits of v so that two zero bits follow each bit.
uint64_t spread_bits(uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}
}  // namespace

std::vector<int32_t> morton_order(const Sample& s, double cell) {
    const std::size_t n = s.size();
    Vec3 lo{1e300, 1e300, 1e300};
    for (const Vec3& x : s.position) lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
    std::vector<uint64_t> key(n);
    for (std::size_t p = 0; p < n; ++p) {
        const Vec3 r = (s.position[p] - lo) / cell;
        key[p] = spread_bits(static_cast<uint64_t>(r.x)) | spread_bits(static_cast<uint64_t>(r.y)) << 1 |
                 spread_bits(static_cast<uint64_t>(r.z)) << 2;
    }
    std::vector<int32_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) { return key[a] < key[b]; });
    return order;
}

Sample reordered(const Sample& s, const std::vector<int32_t>& order) {
    Sample out = s;
    std::vector<int32_t> new_id(s.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        out.position[k] = s.position[order[k]];
        out.radius[k] = s.radius[order[k]];
        new_id[order[k]] = static_cast<int32_t>(k);
    }
    for (Bond& b : out.bonds) {
        const int32_t i = new_id[b.i], j = new_id[b.j];
        b.i = std::min(i, j);
        b.j = std::max(i, j);
    }
    return out;
}

}  // namespace rockdem
