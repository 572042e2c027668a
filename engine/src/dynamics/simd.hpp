#pragma once
// The engine's vector batches (xsimd, Debian libxsimd-dev): batches of doubles whose width is
// fixed at compile time by the target (8 with AVX-512, 4 with AVX/AVX2, 2 with SSE2), and the
// gathers of particle data at W particle ids. Used by the batched beam kernel and the batched
// integrator; both keep a scalar path for what they do not batch.
#include <cstddef>
#include <cstdint>

// GCC 12 reports undefined pass-through operands inside the AVX-512 intrinsics (gathers, the
// lane extracts of xsimd's reductions) as "(may be) used uninitialized" wherever they are
// inlined; the operands are never read. Set before the intrinsics headers are read, for the
// files that include this one (the batched kernels).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <xsimd/xsimd.hpp>


namespace rockdem::simd {

using Batch = xsimd::batch<double>;
using Mask = Batch::batch_bool_type;
inline constexpr std::size_t kWidth = Batch::size;

/// Name of the instruction set the batches were compiled for ("avx512bw", "avx2", "sse2", …).
inline const char* arch_name() { return xsimd::default_arch::name(); }

// Gathers: W doubles at base[offset_l], offsets in doubles, 32-bit. xsimd 8.1's batch::gather
// falls back to element-wise loads for doubles on AVX-512 (its double overload is never
// selected), so the hardware gathers are called directly where the target has them.
#if XSIMD_WITH_AVX512F
static_assert(kWidth == 8);
using Offsets = __m256i;
inline Offsets load_offsets(const int32_t* o) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(o)); }
inline Offsets times3(Offsets id) { return _mm256_add_epi32(_mm256_add_epi32(id, id), id); }
inline Offsets times9(Offsets id) { return _mm256_add_epi32(_mm256_slli_epi32(id, 3), id); }
inline Offsets times4(Offsets id) { return _mm256_slli_epi32(id, 2); }
inline Batch gather(const double* base, Offsets o) { return _mm512_i32gather_pd(o, base, 8); }
#elif XSIMD_WITH_AVX2
static_assert(kWidth == 4);
using Offsets = __m128i;
inline Offsets load_offsets(const int32_t* o) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(o)); }
inline Offsets times3(Offsets id) { return _mm_add_epi32(_mm_add_epi32(id, id), id); }
inline Offsets times9(Offsets id) { return _mm_add_epi32(_mm_slli_epi32(id, 3), id); }
inline Offsets times4(Offsets id) { return _mm_slli_epi32(id, 2); }
inline Batch gather(const double* base, Offsets o) { return _mm256_i32gather_pd(base, o, 8); }
#else
struct Offsets {
    std::size_t o[kWidth];
};
inline Offsets load_offsets(const int32_t* o) {
    Offsets r;
    for (std::size_t l = 0; l < kWidth; ++l) r.o[l] = static_cast<std::size_t>(o[l]);
    return r;
}
inline Offsets times3(Offsets id) {
    for (auto& v : id.o) v *= 3;
    return id;
}
inline Offsets times9(Offsets id) {
    for (auto& v : id.o) v *= 9;
    return id;
}
inline Offsets times4(Offsets id) {
    for (auto& v : id.o) v *= 4;
    return id;
}
inline Batch gather(const double* base, const Offsets& o) {
    alignas(64) double v[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) v[l] = base[o.o[l]];
    return Batch::load_aligned(v);
}
#endif

/// W particle ids as offsets into arrays of Vec3 (3 p), of Quat (4 p) and of Mat3 (9 p).
struct GatherIndex {
    Offsets v3, q4, m9;
};
inline GatherIndex gather_index(const int32_t* ids) {
    const Offsets id = load_offsets(ids);
    return {times3(id), times4(id), times9(id)};
}

}  // namespace rockdem::simd
