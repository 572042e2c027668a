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

/// Transposing loads: lane l of out[c] = base[offset_l + c] for the W `offsets` (in doubles),
/// the same values as the gathers at base + c. For records of 3 (Vec3) or 8 doubles stored one
/// after another: W loads of a record and a transpose in registers, which on AVX-512 is cheaper
/// than one gather per component. The 3-record load reads nothing past the record.
#if XSIMD_WITH_AVX512F
inline void load_records3(const double* base, const int32_t* offsets, Batch out[3]) {
    __m512d z[4];
    for (int l = 0; l < 4; ++l)
        z[l] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_maskz_loadu_pd(0x7, base + offsets[l])),
                                  _mm256_maskz_loadu_pd(0x7, base + offsets[l + 4]), 1);
    // z[l] = r_l | r_{l+4}; unpacks pair the lanes, the permutes put the four pairs in order.
    const __m512d t0 = _mm512_unpacklo_pd(z[0], z[1]), t1 = _mm512_unpackhi_pd(z[0], z[1]);
    const __m512d t2 = _mm512_unpacklo_pd(z[2], z[3]), t3 = _mm512_unpackhi_pd(z[2], z[3]);
    const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    out[0] = _mm512_permutex2var_pd(t0, even, t2);
    out[1] = _mm512_permutex2var_pd(t1, even, t3);
    out[2] = _mm512_permutex2var_pd(t0, odd, t2);
}
inline void load_records8(const double* base, const int32_t* offsets, Batch out[8]) {
    __m512d r[8], t[8], u[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm512_loadu_pd(base + offsets[l]);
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
    // u[0..3] hold columns {0,4}, {2,6}, {1,5}, {3,7} of records 0–3, u[4..7] those of 4–7.
    constexpr int column[4][2] = {{0, 4}, {2, 6}, {1, 5}, {3, 7}};
    for (int q = 0; q < 4; ++q) {
        out[column[q][0]] = _mm512_shuffle_f64x2(u[q], u[q + 4], 0x88);
        out[column[q][1]] = _mm512_shuffle_f64x2(u[q], u[q + 4], 0xdd);
    }
}
#else
inline void load_records3(const double* base, const int32_t* offsets, Batch out[3]) {
    const Offsets o = load_offsets(offsets);
    for (int c = 0; c < 3; ++c) out[c] = gather(base + c, o);
}
inline void load_records8(const double* base, const int32_t* offsets, Batch out[8]) {
    const Offsets o = load_offsets(offsets);
    for (int c = 0; c < 8; ++c) out[c] = gather(base + c, o);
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
