// The loads of the batched kernels: load_columns turns W rows of Vec3, Quat or contact pair data at
// arbitrary row ids into one batch per component, whatever the target's width and path
// (register transpose with AVX-512, gathers elsewhere).
#include <catch2/catch.hpp>

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

#include "dynamics/quaternion.hpp"
#include "dynamics/simd.hpp"
#include "rockdem/vec3.hpp"

using namespace rockdem;

TEST_CASE("load_columns gives each component of W rows at arbitrary ids", "[simd]") {
    using simd::Batch;
    using simd::kWidth;
    const int n = 37;
    std::vector<Vec3> x(n);
    std::vector<Quat> q(n);
    for (int p = 0; p < n; ++p) {
        x[p] = {100.0 + p, 200.0 + p, 300.0 + p};
        q[p] = {1000.0 + p, 2000.0 + p, 3000.0 + p, 4000.0 + p};
    }
    // Repeated ids, descending runs, the first and the last particle.
    const int32_t pattern[] = {36, 0, 5, 5, 36, 17, 2, 35, 9, 36, 1, 30, 4, 4, 22, 11};
    for (std::size_t from = 0; from + kWidth <= std::size(pattern); from += kWidth) {
        const int32_t* ids = pattern + from;
        Batch c3[3], c4[4];
        simd::load_columns<3>(&x.data()->x, 3, ids, c3);
        simd::load_columns<4>(&q.data()->w, 4, ids, c4);
        alignas(64) double got[kWidth];
        for (int c = 0; c < 3; ++c) {
            c3[c].store_aligned(got);
            for (std::size_t l = 0; l < kWidth; ++l) CHECK(got[l] == x[ids[l]][c]);
        }
        for (int c = 0; c < 4; ++c) {
            c4[c].store_aligned(got);
            for (std::size_t l = 0; l < kWidth; ++l) CHECK(got[l] == (&q[ids[l]].w)[c]);
        }
    }
}

TEST_CASE("load_columns reads no byte past a Vec3 array that ends at an unreadable page", "[simd]") {
    using simd::Batch;
    using simd::kWidth;
    // Two pages, the second unreadable, and the array's last Vec3 right before it: a read of a
    // fourth double there would fault (the AVX-512 path loads rows of 4 doubles under a mask).
    const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    void* mem = mmap(nullptr, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    REQUIRE(mem != MAP_FAILED);
    REQUIRE(mprotect(static_cast<char*>(mem) + page, page, PROT_NONE) == 0);
    const int n = 10;
    Vec3* x = reinterpret_cast<Vec3*>(static_cast<char*>(mem) + page) - n;
    for (int p = 0; p < n; ++p) x[p] = {1.0 + p, 2.0 + p, 3.0 + p};
    alignas(64) int32_t ids[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) ids[l] = n - 1 - static_cast<int32_t>(l % 2);
    Batch c[3];
    simd::load_columns<3>(&x->x, 3, ids, c);
    alignas(64) double got[kWidth];
    for (int k = 0; k < 3; ++k) {
        c[k].store_aligned(got);
        for (std::size_t l = 0; l < kWidth; ++l) CHECK(got[l] == x[ids[l]][k]);
    }
    munmap(mem, 2 * page);
}

TEST_CASE("load_columns gives the first 8 doubles of W rows of 10 (contact pair data) at arbitrary ids",
          "[simd]") {
    using simd::Batch;
    using simd::kWidth;
    const int n = 25;
    std::vector<double> data(10 * n);
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = 0.5 + static_cast<double>(k);
    const int32_t pattern[] = {24, 3, 3, 11, 0, 19, 7, 24, 1, 2, 23, 22, 5, 5, 5, 9};
    for (std::size_t from = 0; from + kWidth <= std::size(pattern); from += kWidth) {
        const int32_t* ids = pattern + from;
        Batch c[8];
        simd::load_columns<8>(data.data(), 10, ids, c);
        alignas(64) double got[kWidth];
        for (int k = 0; k < 8; ++k) {
            c[k].store_aligned(got);
            for (std::size_t l = 0; l < kWidth; ++l) CHECK(got[l] == data[10 * ids[l] + k]);
        }
    }
}
