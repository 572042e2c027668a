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
inline Batch gather(const double* base, Offsets o) { return _mm512_i32gather_pd(o, base, 8); }
#elif XSIMD_WITH_AVX2
static_assert(kWidth == 4);
using Offsets = __m128i;
inline Offsets load_offsets(const int32_t* o) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(o)); }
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
inline Batch gather(const double* base, const Offsets& o) {
    alignas(64) double v[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) v[l] = base[o.o[l]];
    return Batch::load_aligned(v);
}
#endif

/// The first `C` (3, 4 or 8) doubles of W rows, row l at base + stride · ids[l], as C batches
/// (one per column): the gather of W particles' Vec3 (stride 3) or Quat (stride 4), or of the
/// first 8 doubles of W contact pairs' data (stride 10).
template <int C>
inline void load_columns(const double* base, int stride, const int32_t* ids, Batch (&col)[C]);

#if XSIMD_WITH_AVX512F && defined(__AVX512VL__)
// With AVX-512 the rows are loaded whole (one 4-double load each, masked to C doubles so a
// last Vec3 does not read past its array) and transposed in registers: 8 loads and 11–12
// shuffles (4 inserts, 4 unpacks, 3–4 two-source permutes) instead of C gathers, which are
// microcoded and measured several times slower (docs/performance.md).
template <int C>
inline void load_columns(const double* base, int stride, const int32_t* ids, Batch (&col)[C]) {
    static_assert(C == 3 || C == 4 || C == 8);
    if constexpr (C == 8) {
        // An 8 × 8 transpose: unpacks pair the rows, two rounds of 128-bit lane shuffles put the
        // pairs in order.
        __m512d r[8], t[8], u[8];
        for (int l = 0; l < 8; ++l) r[l] = _mm512_loadu_pd(base + static_cast<std::ptrdiff_t>(stride) * ids[l]);
        for (int l = 0; l < 8; l += 2) {
            t[l] = _mm512_unpacklo_pd(r[l], r[l + 1]);
            t[l + 1] = _mm512_unpackhi_pd(r[l], r[l + 1]);
        }
        for (int h = 0; h < 8; h += 4) {
            u[h] = _mm512_shuffle_f64x2(t[h], t[h + 2], 0x88);
            u[h + 1] = _mm512_shuffle_f64x2(t[h], t[h + 2], 0xdd);
            u[h + 2] = _mm512_shuffle_f64x2(t[h + 1], t[h + 3], 0x88);
            u[h + 3] = _mm512_shuffle_f64x2(t[h + 1], t[h + 3], 0xdd);
        }
        // u[0..3] hold columns {0,4}, {2,6}, {1,5}, {3,7} of rows 0–3, u[4..7] those of rows 4–7.
        constexpr int column[4][2] = {{0, 4}, {2, 6}, {1, 5}, {3, 7}};
        for (int q = 0; q < 4; ++q) {
            col[column[q][0]] = _mm512_shuffle_f64x2(u[q], u[q + 4], 0x88);
            col[column[q][1]] = _mm512_shuffle_f64x2(u[q], u[q + 4], 0xdd);
        }
    } else {
        constexpr __mmask8 m = C == 4 ? 0xF : 0x7;
        auto row = [&](int l) { return _mm256_maskz_loadu_pd(m, base + static_cast<std::ptrdiff_t>(stride) * ids[l]); };
        // z_k = [row k | row k+4]
        const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(0)), row(4), 1);
        const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(1)), row(5), 1);
        const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(2)), row(6), 1);
        const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(3)), row(7), 1);
        // t0 = [r0.0 r1.0 r0.2 r1.2 | r4.0 r5.0 r4.2 r5.2], t1 the odd elements; t2, t3 of rows 2, 3, 6, 7.
        const __m512d t0 = _mm512_unpacklo_pd(z0, z1), t1 = _mm512_unpackhi_pd(z0, z1);
        const __m512d t2 = _mm512_unpacklo_pd(z2, z3), t3 = _mm512_unpackhi_pd(z2, z3);
        const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
        col[0] = _mm512_permutex2var_pd(t0, even, t2);
        col[1] = _mm512_permutex2var_pd(t1, even, t3);
        col[2] = _mm512_permutex2var_pd(t0, odd, t2);
        if constexpr (C == 4) col[3] = _mm512_permutex2var_pd(t1, odd, t3);
    }
}
#else
template <int C>
inline void load_columns(const double* base, int stride, const int32_t* ids, Batch (&col)[C]) {
    alignas(64) int32_t o[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) o[l] = stride * ids[l];
    const Offsets off = load_offsets(o);
    for (int c = 0; c < C; ++c) col[c] = gather(base + c, off);
}
#endif

}  // namespace rockdem::simd
