#pragma once
// The fused pull stream–collide kernel of lbm::Fluid (included by fluid.hpp; not for direct
// use). One template over the viscosity policy, so Newtonian and non-Newtonian runs share it.
//
// Viscosity policy concept (full text in viscosity.hpp):
//   struct MyLaw {
//       static constexpr bool kLocal = true;      // false → constant ω, no strain-rate work
//       double nu(double shear_rate) const;       // lattice ν(γ̇)
//       double nu_min, nu_max;                    // clamp range of ν (lattice units)
//       double shear_rate_floor;                  // γ̇ is floored to this before nu()
//   };
//   fluid.step(MyLaw{...});                       // returns StepStats (clamped cell counts)
// γ̇ = sqrt(2 S:S) from S = −(ω_prev/(2ρc_s²)) [Π^neq + ½(F u + u F)] (Guo forcing
// correction), ω_prev the cell's stored rate of the previous step.
//
// Scheme per fluid cell x (pull): fᵢ = f*ᵢ(x − cᵢ) from the source buffer (post-collision
// values of the last step; boundary sweeps have already written the ghost/solid slots), then
// ρ = Σfᵢ, u = (Σcᵢfᵢ + F/2)/ρ, and TRT with the Guo source split into even/odd parts:
//   f*ᵢ = fᵢ − ω⁺(f⁺ᵢ − f^eq⁺ᵢ) − ω⁻(f⁻ᵢ − f^eq⁻ᵢ) + (1 − ω⁺/2) S⁺ᵢ + (1 − ω⁻/2) S⁻ᵢ,
//   S⁺ᵢ = wᵢ [9 (cᵢ·u)(cᵢ·F) − 3 u·F],  S⁻ᵢ = 3 wᵢ cᵢ·F.
// The loop runs over precomputed x-runs of fluid cells: no branch on the cell type inside it.
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace bridgelb::lbm {

template <class Real>
template <class Visc>
StepStats Fluid<Real>::step(const Visc& visc) {
    static_assert(ViscosityPolicy<Visc>, "viscosity policy needs static constexpr bool kLocal");
    if constexpr (Visc::kLocal) {
        static_assert(LocalViscosityPolicy<Visc>,
                      "local viscosity policy needs nu(double), nu_min, nu_max, shear_rate_floor");
    }
    if (dirty_) finalise();
    if constexpr (Visc::kLocal) {
        if (omega_cell_.empty()) reset_local_viscosity(nu_);
    }
    apply_boundaries();
    StepStats st;
    if (streaming_stores_)
        st = field_.empty() ? kernel<Visc, false, true>(visc) : kernel<Visc, true, true>(visc);
    else
        st = field_.empty() ? kernel<Visc, false, false>(visc) : kernel<Visc, true, false>(visc);
    std::swap(src_, dst_);
    ++steps_;
    return st;
}

namespace detail {

#if defined(BRIDGELB_LBM_PLAIN_STORES)
using vec8 = double __attribute__((vector_size(64)));
inline constexpr bool kHaveVec8 = true;
inline void stream_store(double* p, vec8 v) { std::memcpy(p, &v, 64); }
#elif defined(__AVX512F__)
using vec8 = double __attribute__((vector_size(64)));
inline constexpr bool kHaveVec8 = true;
inline void stream_store(double* p, vec8 v) { _mm512_stream_pd(p, (__m512d)v); }
#elif defined(__AVX__)
using vec8 = double __attribute__((vector_size(64)));
inline constexpr bool kHaveVec8 = true;
inline void stream_store(double* p, vec8 v) {
    using v4 = double __attribute__((vector_size(32)));
    v4 lo, hi;
    std::memcpy(&lo, &v, 32);
    std::memcpy(&hi, reinterpret_cast<const char*>(&v) + 32, 32);
    _mm256_stream_pd(p, (__m256d)lo);
    _mm256_stream_pd(p + 4, (__m256d)hi);
}
#else
using vec8 = double __attribute__((vector_size(64)));
inline constexpr bool kHaveVec8 = false;
inline void stream_store(double* p, vec8 v) { std::memcpy(p, &v, 64); }
#endif

/// Pre-collision moments and non-equilibrium parts of one cell (V = double) or of 8 cells
/// (V = vec8). np/nm: even/odd non-equilibrium of the 9 (i, opp i) pairs, Sp/Sm: Guo source.
template <class V>
struct CellState {
    V rho, ir, ux, uy, uz, Fx, Fy, Fz, A, uF;
    V np[9], nm[9], Sp[9], Sm[9];
};

template <class V>
inline void prepare(const V (&f)[d3q19::Q], V Fx, V Fy, V Fz, CellState<V>& c) {
    using namespace d3q19;
    c.rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8] + f[9] + f[10] + f[11] +
            f[12] + f[13] + f[14] + f[15] + f[16] + f[17] + f[18];
    const V jx = (f[1] - f[2]) + (f[7] - f[8]) + (f[9] - f[10]) + (f[11] - f[12]) + (f[13] - f[14]);
    const V jy = (f[3] - f[4]) + (f[7] - f[8]) - (f[9] - f[10]) + (f[15] - f[16]) + (f[17] - f[18]);
    const V jz = (f[5] - f[6]) + (f[11] - f[12]) - (f[13] - f[14]) + (f[15] - f[16]) - (f[17] - f[18]);
    c.Fx = Fx, c.Fy = Fy, c.Fz = Fz;
    c.ir = 1.0 / c.rho;
    c.ux = (jx + 0.5 * Fx) * c.ir;
    c.uy = (jy + 0.5 * Fy) * c.ir;
    c.uz = (jz + 0.5 * Fz) * c.ir;
    const V usq = c.ux * c.ux + c.uy * c.uy + c.uz * c.uz;
    c.uF = c.ux * Fx + c.uy * Fy + c.uz * Fz;
    c.A = c.rho * (1.0 - 1.5 * usq);
    // c·u and c·F of the odd direction of each pair (1,2), (3,4), …, (17,18).
    const V cu[9] = {c.ux, c.uy, c.uz, c.ux + c.uy, c.ux - c.uy, c.ux + c.uz, c.ux - c.uz, c.uy + c.uz, c.uy - c.uz};
    const V cF[9] = {Fx, Fy, Fz, Fx + Fy, Fx - Fy, Fx + Fz, Fx - Fz, Fy + Fz, Fy - Fz};
#pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
        const double wp = p < 3 ? w1 : w2;
        const V fa = f[2 * p + 1], fb = f[2 * p + 2];
        c.np[p] = 0.5 * (fa + fb) - wp * (c.A + 4.5 * c.rho * cu[p] * cu[p]);
        c.nm[p] = 0.5 * (fa - fb) - (wp * 3.0) * c.rho * cu[p];
        c.Sp[p] = wp * (9.0 * cu[p] * cF[p] - 3.0 * c.uF);
        c.Sm[p] = (wp * 3.0) * cF[p];
    }
}

/// Shear rate sqrt(2 S:S) from the non-equilibrium second moment with the Guo correction,
/// S = −(3 ω_prev / 2ρ) [Π^neq + ½(F u + u F)].
template <class V>
inline V shear_rate(const CellState<V>& c, V omega_prev) {
    const V Pxx = 2.0 * (c.np[0] + c.np[3] + c.np[4] + c.np[5] + c.np[6]) + c.Fx * c.ux;
    const V Pyy = 2.0 * (c.np[1] + c.np[3] + c.np[4] + c.np[7] + c.np[8]) + c.Fy * c.uy;
    const V Pzz = 2.0 * (c.np[2] + c.np[5] + c.np[6] + c.np[7] + c.np[8]) + c.Fz * c.uz;
    const V Pxy = 2.0 * (c.np[3] - c.np[4]) + 0.5 * (c.Fx * c.uy + c.Fy * c.ux);
    const V Pxz = 2.0 * (c.np[5] - c.np[6]) + 0.5 * (c.Fx * c.uz + c.Fz * c.ux);
    const V Pyz = 2.0 * (c.np[7] - c.np[8]) + 0.5 * (c.Fy * c.uz + c.Fz * c.uy);
    const V PP = Pxx * Pxx + Pyy * Pyy + Pzz * Pzz + 2.0 * (Pxy * Pxy + Pxz * Pxz + Pyz * Pyz);
    return 1.5 * omega_prev * c.ir * std::sqrt(2.0 * PP);
}

/// Post-collision populations.
template <class V, class W>
inline void relax(const V (&f)[d3q19::Q], const CellState<V>& c, W op, W om, V (&out)[d3q19::Q]) {
    using namespace d3q19;
    const W gp = 1.0 - 0.5 * op, gm = 1.0 - 0.5 * om;
    out[0] = f[0] - op * (f[0] - w0 * c.A) - gp * (w0 * 3.0) * c.uF;
#pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
        const V even = gp * c.Sp[p] - op * c.np[p];
        const V odd = gm * c.Sm[p] - om * c.nm[p];
        out[2 * p + 1] = f[2 * p + 1] + even + odd;
        out[2 * p + 2] = f[2 * p + 2] + even - odd;
    }
}

}  // namespace detail

template <class Real>
template <class Visc, bool kField, bool kNT>
StepStats Fluid<Real>::kernel(const Visc& visc) {
    using namespace d3q19;
    constexpr bool kLocal = Visc::kLocal;
    // The hand-vectorised path (8 cells at a time, non-temporal stores so that the written
    // buffer is not first read into cache: 304 B per update instead of 456 B) serves the
    // Newtonian FP64 case; the others use the compiler-vectorised `omp simd` loop.
    constexpr bool kVec = detail::kHaveVec8 && !kLocal && std::is_same_v<Real, double>;
    const std::int64_t C = g_.cells;
    std::int64_t off[Q];
    for (int q = 0; q < Q; ++q) off[q] = q * C - g_.offset(cx[q], cy[q], cz[q]);
    const Real* __restrict s = src_;
    Real* __restrict d = dst_;
    const Relaxation rx = relaxation(kind_, nu_, magic_);
    const bool bgk = kind_ == CollisionKind::bgk;
    const double magic = magic_;
    const double bfx = body_[0], bfy = body_[1], bfz = body_[2];
    const double* __restrict ff = field_.data();
    double* __restrict omc = omega_cell_.data();
    double* __restrict nuc = nu_cell_.data();
    double* __restrict shc = shear_cell_.data();
    const Run* runs = runs_.data();
    const std::int64_t nruns = std::int64_t(runs_.size());
    const std::int64_t* prefix = run_cells_prefix_.data();
    const std::int64_t total = prefix[nruns];
    long long lo = 0, hi = 0;

    // One cell, scalar lanes (inside `omp simd` the compiler vectorises across cells).
    auto cell = [&](std::int64_t i, std::int64_t l, long long& nlo, long long& nhi) {
        double f[Q];
#pragma GCC unroll 19
        for (int q = 0; q < Q; ++q) f[q] = double(s[i + off[q]]);  // pull from x − c_q
        double Fx = bfx, Fy = bfy, Fz = bfz;
        if constexpr (kField) {
            Fx += ff[3 * l + 0];
            Fy += ff[3 * l + 1];
            Fz += ff[3 * l + 2];
        }
        detail::CellState<double> c;
        detail::prepare(f, Fx, Fy, Fz, c);
        double op = rx.omega_plus, om = rx.omega_minus;
        if constexpr (kLocal) {
            const double gam = detail::shear_rate(c, omc[l]);
            double nu = visc.nu(std::max(gam, double(visc.shear_rate_floor)));
            const bool low = nu < visc.nu_min, high = nu > visc.nu_max;
            nlo += low;
            nhi += high;
            nu = low ? double(visc.nu_min) : (high ? double(visc.nu_max) : nu);
            op = 1.0 / (3.0 * nu + 0.5);
            om = bgk ? op : 1.0 / (magic / (3.0 * nu) + 0.5);
            omc[l] = op;
            nuc[l] = nu;
            shc[l] = gam;
        }
        double out[Q];
        detail::relax(f, c, op, om, out);
#pragma GCC unroll 19
        for (int q = 0; q < Q; ++q) d[q * C + i] = Real(out[q]);
    };

#pragma omp parallel reduction(+ : lo, hi) if (total > 8192)
    {
        // Each thread takes whole runs holding about total/T cells: balanced for any geometry.
        const int T = omp_get_num_threads(), t = omp_get_thread_num();
        const std::int64_t c0 = total * t / T, c1 = total * (t + 1) / T;
        const std::int64_t r0 = std::lower_bound(prefix, prefix + nruns, c0) - prefix;
        const std::int64_t r1 = std::lower_bound(prefix, prefix + nruns, c1) - prefix;
        for (std::int64_t r = r0; r < r1; ++r) {
            const std::int64_t base = runs[r].idx;
            const std::int64_t lbase = runs[r].lin;
            const int len = runs[r].len;
            int k0 = 0, k1 = len;
            if constexpr (kVec) {
                // Scalar head up to a 64-byte boundary, 8-cell blocks, scalar tail.
                k0 = std::min<int>(len, int((8 - (base & 7)) & 7));
                k1 = k0 + ((len - k0) / 8) * 8;
                for (int k = 0; k < k0; ++k) cell(base + k, lbase + k, lo, hi);
                for (int k = k0; k < k1; k += 8) {
                    using detail::vec8;
                    const std::int64_t i = base + k;
                    vec8 f[Q];
#pragma GCC unroll 19
                    for (int q = 0; q < Q; ++q) std::memcpy(&f[q], s + i + off[q], sizeof(vec8));
                    vec8 Fx = bfx + vec8{}, Fy = bfy + vec8{}, Fz = bfz + vec8{};
                    if constexpr (kField) {
                        for (int j = 0; j < 8; ++j) {
                            const std::int64_t l = lbase + k + j;
                            Fx[j] += ff[3 * l], Fy[j] += ff[3 * l + 1], Fz[j] += ff[3 * l + 2];
                        }
                    }
                    detail::CellState<vec8> c;
                    detail::prepare(f, Fx, Fy, Fz, c);
                    vec8 out[Q];
                    detail::relax(f, c, rx.omega_plus, rx.omega_minus, out);
#pragma GCC unroll 19
                    for (int q = 0; q < Q; ++q) {
                        if constexpr (kNT) detail::stream_store(d + q * C + i, out[q]);
                        else std::memcpy(d + q * C + i, &out[q], sizeof(vec8));
                    }
                }
                for (int k = k1; k < len; ++k) cell(base + k, lbase + k, lo, hi);
            } else {
#pragma omp simd reduction(+ : lo, hi)
                for (int k = 0; k < len; ++k) cell(base + k, lbase + k, lo, hi);
            }
        }
        if constexpr (kVec && kNT) _mm_sfence();  // non-temporal stores visible before the barrier
    }
    return StepStats{lo, hi};
}

}  // namespace bridgelb::lbm
