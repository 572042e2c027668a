// The transposing loads of simd.hpp against the gathers they replace: every lane of every
// component bit for bit, with repeated, unordered offsets and records at the very end of the
// array (the 3-record load must not read past it).
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "dynamics/simd.hpp"

using namespace rockdem;

namespace {
std::vector<double> random_values(std::size_t n) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g;
    std::vector<double> v(n);
    for (double& x : v) x = g(rng);
    return v;
}

template <int Columns>
void check_against_gathers(const std::vector<double>& data, const int32_t* offsets,
                           void (*load)(const double*, const int32_t*, simd::Batch*)) {
    simd::Batch loaded[Columns];
    load(data.data(), offsets, loaded);
    const simd::Offsets o = simd::load_offsets(offsets);
    for (int c = 0; c < Columns; ++c) {
        alignas(64) double a[simd::kWidth], b[simd::kWidth];
        loaded[c].store_aligned(a);
        simd::gather(data.data() + c, o).store_aligned(b);
        for (std::size_t l = 0; l < simd::kWidth; ++l) {
            INFO("column " << c << " lane " << l);
            CHECK(std::memcmp(&a[l], &b[l], sizeof(double)) == 0);
            CHECK(a[l] == data[offsets[l] + c]);
        }
    }
}
}  // namespace

TEST_CASE("records of 3 doubles load transposed as the gathers do", "[dynamics][simd]") {
    const std::size_t records = 40;
    // An exact-size heap block: the last record ends the allocation.
    const std::vector<double> data = random_values(3 * records);
    alignas(64) int32_t offsets[simd::kWidth];
    const int32_t ids[8] = {39, 0, 17, 17, 5, 38, 2, 39};
    for (std::size_t l = 0; l < simd::kWidth; ++l) offsets[l] = 3 * ids[l];
    check_against_gathers<3>(data, offsets, simd::load_records3);
}

TEST_CASE("records of 10 doubles load their first 8 transposed as the gathers do", "[dynamics][simd]") {
    const std::size_t records = 25;
    const std::vector<double> data = random_values(10 * records);
    alignas(64) int32_t offsets[simd::kWidth];
    const int32_t ids[8] = {24, 3, 3, 11, 0, 19, 7, 24};
    for (std::size_t l = 0; l < simd::kWidth; ++l) offsets[l] = 10 * ids[l];
    check_against_gathers<8>(data, offsets, simd::load_records8);
}
