// The particle loads of the batched kernels: load_columns turns W rows of Vec3 or Quat at
// arbitrary particle ids into one batch per component, whatever the target's width and path
// (register transpose with AVX-512, gathers elsewhere).
#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "dynamics/quaternion.hpp"
#include "dynamics/simd.hpp"
#include "rockdem/vec3.hpp"

using namespace rockdem;

TEST_CASE("load_columns gives each component of W rows at arbitrary ids, the array's last row included",
          "[simd]") {
    using simd::Batch;
    using simd::kWidth;
    const int n = 37;
    std::vector<Vec3> x(n);
    std::vector<Quat> q(n);
    for (int p = 0; p < n; ++p) {
        x[p] = {100.0 + p, 200.0 + p, 300.0 + p};
        q[p] = {1000.0 + p, 2000.0 + p, 3000.0 + p, 4000.0 + p};
    }
    // Repeated ids, descending runs and the last particle (whose Vec3 ends the allocation).
    const int32_t pattern[] = {36, 0, 5, 5, 36, 17, 2, 35, 9, 36, 1, 30, 4, 4, 22, 11};
    for (std::size_t from = 0; from + kWidth <= std::size(pattern); from += kWidth) {
        const int32_t* ids = pattern + from;
        Batch c3[3], c4[4];
        simd::load_columns<3>(&x.data()->x, 3, ids, c3);
        simd::load_columns<4>(&q.data()->w, 4, ids, c4);
        alignas(64) double got[4][kWidth];
        for (int c = 0; c < 3; ++c) {
            c3[c].store_aligned(got[c]);
            for (std::size_t l = 0; l < kWidth; ++l) CHECK(got[c][l] == x[ids[l]][c]);
        }
        for (int c = 0; c < 4; ++c) {
            c4[c].store_aligned(got[c]);
            const double* row = nullptr;
            for (std::size_t l = 0; l < kWidth; ++l) {
                row = &q[ids[l]].w;
                CHECK(got[c][l] == row[c]);
            }
        }
    }
}
