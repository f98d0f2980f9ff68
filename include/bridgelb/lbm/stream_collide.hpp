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
// correction), ω_prev = ω⁺ of the cell's stored ν. The step relaxes with that stored ν and
// stores the ν of its γ̇ for the next step (one-step lag, viscosity.hpp).
//
// Scheme per fluid cell x: fᵢ = f*ᵢ(x − cᵢ), the post-collision values of the last step
// (boundary sweeps have already written the slots of ghost and solid neighbours), then
// ρ = Σfᵢ, u = (Σcᵢfᵢ + F/2)/ρ, and TRT with the Guo source split into even/odd parts:
//   f*ᵢ = fᵢ − ω⁺(f⁺ᵢ − f^eq⁺ᵢ) − ω⁻(f⁻ᵢ − f^eq⁻ᵢ) + (1 − ω⁺/2) S⁺ᵢ + (1 − ω⁻/2) S⁻ᵢ,
//   S⁺ᵢ = wᵢ [9 (cᵢ·u)(cᵢ·F) − 3 u·F],  S⁻ᵢ = 3 wᵢ cᵢ·F.
// The loop runs over precomputed x-runs of fluid cells: no branch on the cell type inside it.
//
// Storage: one lattice updated in place with the AA pattern (Bailey, Myre, Walsh, Lilja &
// Saar 2009, "Accelerating lattice Boltzmann fluid flow simulations using graphics
// processors", Proc. ICPP 2009, 550–557). A step from an even step count reads slot i of x
// (where the last odd step put f*ᵢ(x − cᵢ)) and writes f*ᵢ(x) to slot ī of x; a step from an
// odd count reads slot ī of x − cᵢ and writes f*ᵢ(x) to slot i of x + cᵢ. Each slot is read
// and written by one cell only, so cells (and threads) never race. Fluid::slot() says where
// f*_q(x) is at any time; everything outside the kernel goes through it.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstring>
#include <type_traits>

#include "bridgelb/lbm/simd.hpp"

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
        if (!nu_local_) reset_local_viscosity(nu_);
    }
    if (porous() && field_.empty()) enable_force_field();
    StepStats st;
    if (halo_begin_) {
        // Overlapped halo (set_halo_overlap): the cells that read no halo slot while it travels.
        sweep_faces();
        halo_begin_();
        const std::int64_t nl = std::int64_t(links_[steps_ & 1].size());
        apply_links(0, mass_fix_after_halo_, 0, links_after_halo_);
        st = collide(visc, runs_before_halo_);
        halo_finish_();
        apply_links(mass_fix_after_halo_, std::int64_t(mass_fix_.size()), links_after_halo_, nl);
        const StepStats late = collide(visc, runs_after_halo_);
        st.clamped_low += late.clamped_low, st.clamped_high += late.clamped_high;
    } else {
        apply_boundaries();
        st = collide(visc, runs_);
    }
    shear_rate_valid_ = Visc::kLocal;
    ++steps_;
    return st;
}

template <class Real>
template <class Visc>
StepStats Fluid<Real>::collide(const Visc& visc, const RunSet& set) {
    // The porous formulation always reads the (dense) force field: it carries the coupling's
    // explicit forces and the drag's known part.
    if (porous())
        return (steps_ & 1) ? kernel<Visc, true, true, true>(visc, set)
                            : kernel<Visc, true, false, true>(visc, set);
    if (steps_ & 1)
        return field_.empty() ? kernel<Visc, false, true, false>(visc, set)
                              : kernel<Visc, true, true, false>(visc, set);
    return field_.empty() ? kernel<Visc, false, false, false>(visc, set)
                          : kernel<Visc, true, false, false>(visc, set);
}

namespace detail {

/// Pre-collision moments and non-equilibrium parts of one cell (V = double) or of 8 cells
/// (V = vec8). np/nm: even/odd non-equilibrium of the 9 (i, opp i) pairs, Sp/Sm: Guo source.
/// Porous cells (kPorous): ie = 1/ε, and u is the superficial velocity U.
template <class V>
struct CellState {
    V rho, ir, ux, uy, uz, Fx, Fy, Fz, A, uF, ie;
    V np[9], nm[9], Sp[9], Sm[9];
};

/// kPorous: the Guo & Zhao (2002) equilibrium and source (1/ε on their quadratic terms) and
/// the implicit drag −K U/ε folded into the velocity, U = (j + F/2)/(ρ + K/(2ε)), after which F
/// is the total force the cell receives.
/// kDeviation: f holds dᵢ = fᵢ − wᵢ (FP32 storage, Fluid::value_of): ρ = 1 + Σdᵢ, the momentum is
/// Σcᵢdᵢ (Σcᵢwᵢ = 0), and A carries the offset, A − 1, so that np, relax and their output are
/// the same expressions in dᵢ (out = d + even ± odd is then the deviation to store).
template <bool kPorous = false, bool kDeviation = false, class V>
[[gnu::always_inline]] inline void prepare(const V (&f)[d3q19::Q], V Fx, V Fy, V Fz, CellState<V>& c, V eps = V{}, V K = V{}) {
    using namespace d3q19;
    c.rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8] + f[9] + f[10] + f[11] +
            f[12] + f[13] + f[14] + f[15] + f[16] + f[17] + f[18];
    if constexpr (kDeviation) c.rho += 1.0;
    const V jx = (f[1] - f[2]) + (f[7] - f[8]) + (f[9] - f[10]) + (f[11] - f[12]) + (f[13] - f[14]);
    const V jy = (f[3] - f[4]) + (f[7] - f[8]) - (f[9] - f[10]) + (f[15] - f[16]) + (f[17] - f[18]);
    const V jz = (f[5] - f[6]) + (f[11] - f[12]) - (f[13] - f[14]) + (f[15] - f[16]) - (f[17] - f[18]);
    c.ir = 1.0 / c.rho;
    V usq, vx, vy, vz;
    if constexpr (kPorous) {
        c.ie = 1.0 / eps;
        const V kie = K * c.ie;
        const V iden = 1.0 / (c.rho + 0.5 * kie);
        c.ux = (jx + 0.5 * Fx) * iden;
        c.uy = (jy + 0.5 * Fy) * iden;
        c.uz = (jz + 0.5 * Fz) * iden;
        Fx -= kie * c.ux, Fy -= kie * c.uy, Fz -= kie * c.uz;
        // The 1/ε of the quadratic terms taken once, on the interstitial velocity U/ε.
        vx = c.ux * c.ie, vy = c.uy * c.ie, vz = c.uz * c.ie;
        usq = c.ux * vx + c.uy * vy + c.uz * vz;
        c.uF = vx * Fx + vy * Fy + vz * Fz;
    } else {
        c.ux = (jx + 0.5 * Fx) * c.ir;
        c.uy = (jy + 0.5 * Fy) * c.ir;
        c.uz = (jz + 0.5 * Fz) * c.ir;
        usq = c.ux * c.ux + c.uy * c.uy + c.uz * c.uz;
        c.uF = c.ux * Fx + c.uy * Fy + c.uz * Fz;
    }
    c.Fx = Fx, c.Fy = Fy, c.Fz = Fz;
    c.A = c.rho * (1.0 - 1.5 * usq);
    if constexpr (kDeviation) c.A -= 1.0;  // wᵢ·A − wᵢ: the equilibrium's part beyond the rest wᵢ
    // c·u and c·F of the odd direction of each pair (1,2), (3,4), …, (17,18).
    const V cu[9] = {c.ux, c.uy, c.uz, c.ux + c.uy, c.ux - c.uy, c.ux + c.uz, c.ux - c.uz, c.uy + c.uz, c.uy - c.uz};
    const V cF[9] = {Fx, Fy, Fz, Fx + Fy, Fx - Fy, Fx + Fz, Fx - Fz, Fy + Fz, Fy - Fz};
    // Porous cells: c·(U/ε), so that each quadratic term takes its 1/ε without a multiply.
    V cv[9];
    if constexpr (kPorous) {
        const V t[9] = {vx, vy, vz, vx + vy, vx - vy, vx + vz, vx - vz, vy + vz, vy - vz};
#pragma GCC unroll 9
        for (int p = 0; p < 9; ++p) cv[p] = t[p];
    }
#pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
        const double wp = p < 3 ? w1 : w2;
        const V fa = f[2 * p + 1], fb = f[2 * p + 2];
        if constexpr (kPorous) {
            c.np[p] = 0.5 * (fa + fb) - wp * (c.A + 4.5 * c.rho * cu[p] * cv[p]);
            c.Sp[p] = wp * (9.0 * cv[p] * cF[p] - 3.0 * c.uF);
        } else {
            c.np[p] = 0.5 * (fa + fb) - wp * (c.A + 4.5 * c.rho * cu[p] * cu[p]);
            c.Sp[p] = wp * (9.0 * cu[p] * cF[p] - 3.0 * c.uF);
        }
        c.nm[p] = 0.5 * (fa - fb) - (wp * 3.0) * c.rho * cu[p];
        c.Sm[p] = (wp * 3.0) * cF[p];
    }
}

/// Shear rate sqrt(2 S:S) from the non-equilibrium second moment with the Guo correction,
/// S = −(3 ω_prev / 2ρ) [Π^neq + ½(F u + u F)].
/// Porous cells: the source's second moment is (F U + U F)/ε, and the result is the strain
/// rate of the interstitial velocity, γ̇(U)/ε (exact for a uniform ε; at ε = 1 the same γ̇).
template <bool kPorous = false, class V>
[[gnu::always_inline]] inline V shear_rate(const CellState<V>& c, V omega_prev) {
    V s = 1.0 + V{};
    if constexpr (kPorous) s = c.ie;
    const V Pxx = 2.0 * (c.np[0] + c.np[3] + c.np[4] + c.np[5] + c.np[6]) + s * (c.Fx * c.ux);
    const V Pyy = 2.0 * (c.np[1] + c.np[3] + c.np[4] + c.np[7] + c.np[8]) + s * (c.Fy * c.uy);
    const V Pzz = 2.0 * (c.np[2] + c.np[5] + c.np[6] + c.np[7] + c.np[8]) + s * (c.Fz * c.uz);
    const V Pxy = 2.0 * (c.np[3] - c.np[4]) + s * (0.5 * (c.Fx * c.uy + c.Fy * c.ux));
    const V Pxz = 2.0 * (c.np[5] - c.np[6]) + s * (0.5 * (c.Fx * c.uz + c.Fz * c.ux));
    const V Pyz = 2.0 * (c.np[7] - c.np[8]) + s * (0.5 * (c.Fy * c.uz + c.Fz * c.uy));
    const V PP = Pxx * Pxx + Pyy * Pyy + Pzz * Pzz + 2.0 * (Pxy * Pxy + Pxz * Pxz + Pyz * Pyz);
    const V g = 1.5 * omega_prev * c.ir * simd::sqrt(2.0 * PP);
    if constexpr (kPorous) return g * c.ie;
    return g;
}

/// Post-collision populations.
template <class V, class W>
[[gnu::always_inline]] inline void relax(const V (&f)[d3q19::Q], const CellState<V>& c, W op, W om, V (&out)[d3q19::Q]) {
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


/// ν(γ̇) of a policy for one cell or for 8: the policy's own vec8 overload where it has one
/// (e.g. a vector pow), else its scalar nu() lane by lane.
template <class Visc>
inline double policy_nu(const Visc& visc, double g) {
    return visc.nu(g);
}
template <class Visc>
inline simd::vec8 policy_nu(const Visc& visc, simd::vec8 g) {
    if constexpr (requires { { visc.nu(g) } -> std::same_as<simd::vec8>; }) {
        return visc.nu(g);
    } else {
        simd::vec8 r;
        for (int j = 0; j < 8; ++j) r[j] = visc.nu(g[j]);
        return r;
    }
}

/// U (porous) or u (the velocity field) of one cell or of 8, as (x, y, z) triples, with
/// ordinary stores. Their rows start at 24·l bytes, which is 64-byte aligned only where the
/// interior row length is a multiple of 8: streaming stores then fell back to 8- or 32-byte
/// pieces that leave the write-combining buffers part-filled, and measured slower than reading
/// the lines for ownership (docs/performance-unresolved.md, "Prefetched side arrays"). Values,
/// not the cell state, are passed: a reference to it would keep it in memory.
template <class V>
[[gnu::always_inline]] inline void store_velocity(double* p, V x, V y, V z) {
    if constexpr (std::is_same_v<V, simd::vec8>) {
        simd::store_xyz(p, x, y, z);
    } else {
        p[0] = x, p[1] = y, p[2] = z;
    }
}

inline int count_true(bool b) { return b; }
inline int count_true(simd::mask8 m) { return simd::count(m); }

}  // namespace detail

template <class Real>
template <class Visc, bool kField, bool kOdd, bool kPorous>
StepStats Fluid<Real>::kernel(const Visc& visc, const RunSet& set) {
    using namespace d3q19;
    using simd::vec8;
    constexpr bool kLocal = Visc::kLocal;
    // The hand-vectorised path: 8 cells per iteration, written once with V = vec8 (8-cell
    // blocks on 64-byte aligned x) and once with V = double (the scalar head and tail of each
    // run). The stores are ordinary ones: each goes to a line the same cell has just read (AA),
    // so there is no read-for-ownership: 304 B of population traffic per update in FP64, 152 B
    // in FP32 (floats widened to double on load, rounded on store). Builds without AVX use the
    // same cell update in an `omp simd` loop.
    constexpr bool kVec = simd::kHaveVec8;
    // Prefetch distance of the porous side arrays, in cells (8 blocks: ε and K 8 lines ahead,
    // F 24 lines); 32, 48, 96 and 128 measured no better.
    constexpr std::int64_t kPorousPrefetchCells = 64;
    const std::int64_t C = g_.cells;
    std::int64_t rd[Q], wr[Q];  // f_q(x) = pop[rd[q] + x]; f*_q(x) → pop[wr[q] + x]
    for (int q = 0; q < Q; ++q) {
        const std::int64_t o = g_.offset(cx[q], cy[q], cz[q]);
        rd[q] = kOdd ? opp[q] * C - o : q * C;
        wr[q] = kOdd ? q * C + o : opp[q] * C;
    }
    Real* p = pop_;  // read and written: no __restrict
    const Relaxation rx = relaxation(kind_, nu_, magic_);
    const bool bgk = kind_ == CollisionKind::bgk;
    const double magic = magic_;
    const double bfx = body_[0], bfy = body_[1], bfz = body_[2];
    const double* __restrict ff = field_.data();
    const double* __restrict peps = eps_.data();
    const double* __restrict pK = drag_K_.data();
    // The slit closure (set_slit_shear_factor): a per interior cell, read in the blocks flagged.
    const double* __restrict pslit = slit_factor_.empty() ? nullptr : slit_factor_.data();
    const std::uint8_t* __restrict sblk = slit_block_.data();
    // U of the porous formulation, or u of the plain one when the velocity field is enabled
    // (null otherwise: nothing stored).
    double* __restrict pU = kPorous ? porous_u_.data() : (velocity_.empty() ? nullptr : velocity_.data());
    // j + F/2 when the momentum field is enabled (plain formulation only).
    double* __restrict pM = kPorous || momentum_.empty() ? nullptr : momentum_.data();
    // Per 8-cell block: read the field (1) or not (0); all ones unless a support is declared.
    const std::uint8_t* __restrict fblk = force_sparse_ ? force_block_.data() : force_all_.data();
    // ν per cell in the padded Grid layout, read and rewritten in place; γ̇ streamed out.
    double* nu_cell = nu_local_.get();
    double* __restrict gam_out = gamma_.get();
    const Run* runs = set.runs.data();
    const std::int64_t nruns = std::int64_t(set.runs.size());
    const std::int64_t* prefix = set.prefix.data();
    const std::int64_t total = prefix[nruns];
    long long lo = 0, hi = 0;

    // The update of one cell (V = double) or of 8 consecutive cells (V = vec8) at padded index
    // i, interior linear index l. Captures by value. All loads of a cell come before its stores.
    auto update = [=](auto lanes, std::int64_t i, std::int64_t l, long long& nlo, long long& nhi) {
        using V = decltype(lanes);
        constexpr bool kBlock = std::is_same_v<V, vec8>;
        auto load = [](const auto* a) -> V {
            if constexpr (kBlock) return simd::load(a);
            else return double(*a);
        };
        auto put = [](auto* a, V v) {
            if constexpr (kBlock) simd::store(a, v);
            else *a = std::remove_reference_t<decltype(*a)>(v);
        };
        V f[Q];
#pragma GCC unroll 19
        for (int q = 0; q < Q; ++q) f[q] = load(p + rd[q] + i);  // FP32: dᵢ = fᵢ − wᵢ (value_of)
        V Fx = bfx + V{}, Fy = bfy + V{}, Fz = bfz + V{};
        // Outside a declared support the field is zero and is not read: Fx = bfx + 0.0 is what
        // adding the zero would give, bit for bit (+0.0 and −0.0 alike). The same arithmetic
        // follows either way (a separate no-field path would let the compiler hoist and fuse
        // differently, so not bitwise). The branch is mispredicted only at the support's edges.
        if constexpr (kField) {
            if (fblk[i >> 3]) {
                if constexpr (kBlock) {
                    vec8 gx, gy, gz;
                    simd::load_xyz(ff + 3 * l, gx, gy, gz);
                    Fx += gx, Fy += gy, Fz += gz;
                } else {
                    Fx += ff[3 * l], Fy += ff[3 * l + 1], Fz += ff[3 * l + 2];
                }
            }
        }
        detail::CellState<V> c;
        if constexpr (kPorous) {
            if constexpr (kBlock) {
                // ε, K and F are three read streams beside the 19 populations, at the interior
                // index (not aligned with them): prefetched kPorousPrefetchCells ahead, they
                // leave the hardware prefetcher to the populations.
                const std::int64_t a = l + kPorousPrefetchCells;
                __builtin_prefetch(peps + a), __builtin_prefetch(pK + a);
                __builtin_prefetch(ff + 3 * a), __builtin_prefetch(ff + 3 * a + 8),
                    __builtin_prefetch(ff + 3 * a + 16);
            }
            detail::prepare<true, kStoresDeviation>(f, Fx, Fy, Fz, c, load(peps + l), load(pK + l));
            detail::store_velocity(pU + 3 * l, c.ux, c.uy, c.uz);
        } else {
            detail::prepare<false, kStoresDeviation>(f, Fx, Fy, Fz, c);
            if (pU) detail::store_velocity(pU + 3 * l, c.ux, c.uy, c.uz);  // of an advected scalar
            // Of sums over cells: ρu. Only the kernels with a force field test for it (the
            // immersed boundary's): the test in the others cost bench lbm 2–5 %.
            if constexpr (kField)
                if (pM)
                    detail::store_velocity(pM + 3 * l, c.rho * c.ux, c.rho * c.uy, c.rho * c.uz);
        }
        V op = rx.omega_plus + V{}, om = rx.omega_minus + V{};
        V gam{};  // γ̇ of this step (local policies)
        if constexpr (kLocal) {
            // This step relaxes with the ν the last step derived from its γ̇ (a one-step lag,
            // docs/theory/rheology.md §2), so the law's evaluation does not hold up the relaxation.
            const V t = 3.0 * load(nu_cell + i);  // τ⁺ − ½
            // ω⁺ = 1/(t + ½) and, from Λ = t (τ⁻ − ½), ω⁻ = t/(Λ + ½t): one division for both.
            const V a = t + 0.5, b = magic + 0.5 * t;
            const V r = 1.0 / (a * b);
            op = b * r;
            om = bgk ? op : t * a * r;
            gam = detail::shear_rate<kPorous>(c, op);
            if (pslit && sblk[i >> 3]) {
                // In a slit a few cells across, the law at the mean-flow shear rate a·|u| of
                // the cell's gap (the closure's fixed point passes the analytic slit flux).
                const V a = load(pslit + l);
                V speed = simd::sqrt(c.ux * c.ux + c.uy * c.uy + c.uz * c.uz);
                if constexpr (kPorous) speed = speed * c.ie;
                gam = a > (0.0 + V{}) ? a * speed : gam;
            }
        }
        V out[Q];
        detail::relax(f, c, op, om, out);
#pragma GCC unroll 19
        for (int q = 0; q < Q; ++q) put(p + wr[q] + i, out[q]);
        if constexpr (kLocal) {
            // The law after the populations are stored: only γ̇ is live across it (no spill of
            // the cell state), and its latency overlaps the next block's loads.
            V nu = detail::policy_nu(visc, simd::max(gam, double(visc.shear_rate_floor) + V{}));
            const V nu_min = double(visc.nu_min) + V{}, nu_max = double(visc.nu_max) + V{};
            const auto low = nu < nu_min, high = nu > nu_max;
            nlo += detail::count_true(low);
            nhi += detail::count_true(high);
            put(nu_cell + i, low ? nu_min : (high ? nu_max : nu));  // the next step's ν
            // γ̇ is written only: a streaming store skips reading the line first.
            if constexpr (kBlock) simd::stream(gam_out + i, gam);
            else gam_out[i] = gam;
        }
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
            if constexpr (kVec) {
                // Scalar head up to a 64-byte boundary, 8-cell blocks, scalar tail.
                const int k0 = std::min<int>(len, int((8 - (base & 7)) & 7));
                const int k1 = k0 + ((len - k0) / 8) * 8;
                for (int k = 0; k < k0; ++k) update(0.0, base + k, lbase + k, lo, hi);
                for (int k = k0; k < k1; k += 8) update(vec8{}, base + k, lbase + k, lo, hi);
                for (int k = k1; k < len; ++k) update(0.0, base + k, lbase + k, lo, hi);
            } else {
#pragma omp simd reduction(+ : lo, hi)
                for (int k = 0; k < len; ++k) update(0.0, base + k, lbase + k, lo, hi);
            }
        }
        if constexpr (kVec) {
            if (kLocal) simd::stream_fence();  // γ̇ visible before the barrier
        }
    }
    return StepStats{lo, hi};
}

}  // namespace bridgelb::lbm
