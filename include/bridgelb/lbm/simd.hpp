#pragma once
// Eight-lane FP64 vectors for the stream–collide kernel and for viscosity policies that give
// a vector nu(): GCC vector types, so that the arithmetic of the kernel is written once for a
// scalar `double` and for `vec8` (8 cells at a time).
//
// Maths on vec8 (exp, log, expm1) calls glibc's vector maths library libmvec
// (`_ZGVeN8v_exp` etc., the AVX-512 variants; glibc documents their error as at most 4 ulp)
// when the build targets AVX-512; libmvec is part of glibc and libm's link script pulls it in
// as needed. Without AVX-512 the functions fall back to the scalar <cmath> call per lane.
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace bridgelb::lbm::simd {

using vec8 = double __attribute__((vector_size(64)));
using mask8 = decltype(vec8{} < vec8{});  // result of a vec8 comparison (0 or −1 per lane)
/// The bits of a vec8 (std::bit_cast), for exponent and mantissa arithmetic.
using u64x8 = unsigned long long __attribute__((vector_size(64)));
using i64x8 = long long __attribute__((vector_size(64)));

/// Whether the kernel takes the 8-cell path (needs at least AVX for the streaming stores).
#if defined(__AVX512F__) || defined(__AVX__)
inline constexpr bool kHaveVec8 = true;
#else
inline constexpr bool kHaveVec8 = false;
#endif

inline vec8 broadcast(double x) { return x + vec8{}; }
inline vec8 load(const double* p) {
    vec8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store(double* p, vec8 v) { std::memcpy(p, &v, sizeof v); }
/// FP32 storage: 8 floats widened to the kernel's doubles, and rounded back (one vcvtps2pd /
/// vcvtpd2ps each with AVX-512).
using vec8f = float __attribute__((vector_size(32)));
inline vec8 load(const float* p) {
#if defined(__AVX512F__)
    // One conversion (GCC splits the generic one in two); the zero-masked forms, since GCC 12
    // warns on the plain ones' undefined pass-through operand.
    return (vec8)_mm512_maskz_cvtps_pd(0xff, _mm256_loadu_ps(p));
#else
    vec8f v;
    std::memcpy(&v, p, sizeof v);
    return __builtin_convertvector(v, vec8);
#endif
}
inline void store(float* p, vec8 v) {
#if defined(__AVX512F__)
    _mm256_storeu_ps(p, _mm512_maskz_cvtpd_ps(0xff, (__m512d)v));
#else
    const vec8f f = __builtin_convertvector(v, vec8f);
    std::memcpy(p, &f, sizeof f);
#endif
}

/// Non-temporal store of 8 doubles to a 64-byte aligned address: the line goes to memory
/// without being read first (no read-for-ownership). BRIDGELB_LBM_PLAIN_STORES turns it into
/// an ordinary store, for comparisons.
inline void stream(double* p, vec8 v) {
#if defined(BRIDGELB_LBM_PLAIN_STORES)
    store(p, v);
#elif defined(__AVX512F__)
    _mm512_stream_pd(p, (__m512d)v);
#elif defined(__AVX__)
    using v4 = double __attribute__((vector_size(32)));
    v4 lo, hi;
    std::memcpy(&lo, &v, 32);
    std::memcpy(&hi, reinterpret_cast<const char*>(&v) + 32, 32);
    _mm256_stream_pd(p, (__m256d)lo);
    _mm256_stream_pd(p + 4, (__m256d)hi);
#else
    store(p, v);
#endif
}

/// Makes the streaming stores of this thread visible to the others (before a barrier).
inline void stream_fence() {
#if defined(__AVX__) && !defined(BRIDGELB_LBM_PLAIN_STORES)
    _mm_sfence();
#endif
}

/// Eight (x, y, z) triples at p (24 contiguous doubles, any alignment) as three vectors:
/// three loads and six two-source permutes instead of 24 element inserts.
inline void load_xyz(const double* p, vec8& x, vec8& y, vec8& z) {
    const vec8 a = load(p), b = load(p + 8), c = load(p + 16);
#if defined(__clang__)
    const vec8 tx = __builtin_shufflevector(a, b, 0, 3, 6, 9, 12, 15, 0, 0);
    const vec8 ty = __builtin_shufflevector(a, b, 1, 4, 7, 10, 13, 0, 0, 0);
    const vec8 tz = __builtin_shufflevector(a, b, 2, 5, 8, 11, 14, 0, 0, 0);
    x = __builtin_shufflevector(tx, c, 0, 1, 2, 3, 4, 5, 10, 13);
    y = __builtin_shufflevector(ty, c, 0, 1, 2, 3, 4, 8, 11, 14);
    z = __builtin_shufflevector(tz, c, 0, 1, 2, 3, 4, 9, 12, 15);
#else
    // Element k of the result is element m[k] of the 16 of (first, second) argument.
    using idx = long long __attribute__((vector_size(64)));
    const vec8 tx = __builtin_shuffle(a, b, idx{0, 3, 6, 9, 12, 15, 0, 0});
    const vec8 ty = __builtin_shuffle(a, b, idx{1, 4, 7, 10, 13, 0, 0, 0});
    const vec8 tz = __builtin_shuffle(a, b, idx{2, 5, 8, 11, 14, 0, 0, 0});
    x = __builtin_shuffle(tx, c, idx{0, 1, 2, 3, 4, 5, 10, 13});
    y = __builtin_shuffle(ty, c, idx{0, 1, 2, 3, 4, 8, 11, 14});
    z = __builtin_shuffle(tz, c, idx{0, 1, 2, 3, 4, 9, 12, 15});
#endif
}

/// The inverse of load_xyz's permutes: three vectors as eight (x, y, z) triples in the three
/// vectors a, b, c (elements 0–7, 8–15, 16–23 of the triples), with six two-source permutes.
inline void interleave_xyz(vec8 x, vec8 y, vec8 z, vec8& a, vec8& b, vec8& c) {
#if defined(__clang__)
    const vec8 t1 = __builtin_shufflevector(x, y, 0, 8, 0, 1, 9, 0, 2, 10);
    const vec8 t2 = __builtin_shufflevector(x, y, 0, 3, 11, 0, 4, 12, 0, 5);
    const vec8 t3 = __builtin_shufflevector(x, y, 13, 0, 6, 14, 0, 7, 15, 0);
    a = __builtin_shufflevector(t1, z, 0, 1, 8, 3, 4, 9, 6, 7);
    b = __builtin_shufflevector(t2, z, 10, 1, 2, 11, 4, 5, 12, 7);
    c = __builtin_shufflevector(t3, z, 0, 13, 2, 3, 14, 5, 6, 15);
#else
    using idx = long long __attribute__((vector_size(64)));
    const vec8 t1 = __builtin_shuffle(x, y, idx{0, 8, 0, 1, 9, 0, 2, 10});
    const vec8 t2 = __builtin_shuffle(x, y, idx{0, 3, 11, 0, 4, 12, 0, 5});
    const vec8 t3 = __builtin_shuffle(x, y, idx{13, 0, 6, 14, 0, 7, 15, 0});
    a = __builtin_shuffle(t1, z, idx{0, 1, 8, 3, 4, 9, 6, 7});
    b = __builtin_shuffle(t2, z, idx{10, 1, 2, 11, 4, 5, 12, 7});
    c = __builtin_shuffle(t3, z, idx{0, 13, 2, 3, 14, 5, 6, 15});
#endif
}

/// The inverse of load_xyz: three vectors stored as eight (x, y, z) triples at p (24
/// contiguous doubles, any alignment).
inline void store_xyz(double* p, vec8 x, vec8 y, vec8 z) {
    vec8 a, b, c;
    interleave_xyz(x, y, z, a, b, c);
    store(p, a), store(p + 8, b), store(p + 16, c);
}

/// Number of true lanes of a comparison.
inline int count(mask8 m) {
    int n = 0;
#pragma GCC unroll 8
    for (int j = 0; j < 8; ++j) n += m[j] != 0;
    return n;
}

inline vec8 sqrt(vec8 v) {
#if defined(__AVX512F__)
    // The masked form with all lanes set: the same instruction as _mm512_sqrt_pd, without
    // GCC 12's false "uninitialised" warning about that intrinsic's undefined pass-through.
    return (vec8)_mm512_mask_sqrt_pd((__m512d)v, __mmask8(0xFF), (__m512d)v);
#else
    vec8 r;
    for (int j = 0; j < 8; ++j) r[j] = std::sqrt(v[j]);
    return r;
#endif
}
inline double sqrt(double v) { return std::sqrt(v); }

/// Whether any lane of a comparison is true.
inline bool any(mask8 m) {
#if defined(__AVX512F__)
    return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0;
#else
    long long r = 0;
    for (int j = 0; j < 8; ++j) r |= m[j];
    return r != 0;
#endif
}
inline bool any(bool b) { return b; }

/// a·b + c, rounded once where the machine has FMA, else rounded twice — the same for `double`
/// and for each lane of a vec8 in one build, so code written once for both gives the same bits.
inline double fma(double a, double b, double c) {
#if defined(__FMA__)
    return std::fma(a, b, c);
#else
    return a * b + c;
#endif
}
inline vec8 fma(vec8 a, vec8 b, vec8 c) {
#if defined(__AVX512F__)
    return (vec8)_mm512_fmadd_pd((__m512d)a, (__m512d)b, (__m512d)c);
#else
    vec8 r;
    for (int j = 0; j < 8; ++j) r[j] = fma(a[j], b[j], c[j]);
    return r;
#endif
}

/// int64 lanes to double (exact below 2⁵³).
inline double to_double(long long i) { return double(i); }
inline vec8 to_double(i64x8 i) { return __builtin_convertvector(i, vec8); }

/// std::max's convention (a NaN in a stays NaN).
inline vec8 max(vec8 a, vec8 b) { return a < b ? b : a; }
inline double max(double a, double b) { return a < b ? b : a; }

}  // namespace bridgelb::lbm::simd

#if defined(__AVX512F__)
// glibc libmvec, AVX-512 ("e") variants, 8 lanes, vector arguments.
extern "C" {
__m512d _ZGVeN8v_exp(__m512d);
__m512d _ZGVeN8v_log(__m512d);
__m512d _ZGVeN8v_expm1(__m512d);
}
#endif

namespace bridgelb::lbm::simd {

#if defined(__AVX512F__)
inline vec8 exp(vec8 x) { return (vec8)_ZGVeN8v_exp((__m512d)x); }
inline vec8 log(vec8 x) { return (vec8)_ZGVeN8v_log((__m512d)x); }
inline vec8 expm1(vec8 x) { return (vec8)_ZGVeN8v_expm1((__m512d)x); }
#else
#define BRIDGELB_SIMD_LANES1(NAME)                                  \
    inline vec8 NAME(vec8 x) {                                      \
        vec8 r;                                                     \
        for (int j = 0; j < 8; ++j) r[j] = std::NAME(x[j]);         \
        return r;                                                   \
    }
BRIDGELB_SIMD_LANES1(exp)
BRIDGELB_SIMD_LANES1(log)
BRIDGELB_SIMD_LANES1(expm1)
#undef BRIDGELB_SIMD_LANES1
#endif

}  // namespace bridgelb::lbm::simd
