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
#include <omp.h>

#include <algorithm>
#include <cmath>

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
    StepStats st = field_.empty() ? kernel<Visc, false>(visc) : kernel<Visc, true>(visc);
    std::swap(src_, dst_);
    ++steps_;
    return st;
}

template <class Real>
template <class Visc, bool kField>
StepStats Fluid<Real>::kernel(const Visc& visc) {
    using namespace d3q19;
    constexpr bool kLocal = Visc::kLocal;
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
#pragma omp simd reduction(+ : lo, hi)
            for (int k = 0; k < len; ++k) {
                const std::int64_t i = base + k;
                double f[Q];
#pragma GCC unroll 19
                for (int q = 0; q < Q; ++q) f[q] = double(s[i + off[q]]);  // pull from x − c_q
                const double rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8] +
                                   f[9] + f[10] + f[11] + f[12] + f[13] + f[14] + f[15] + f[16] +
                                   f[17] + f[18];
                const double jx = (f[1] - f[2]) + (f[7] - f[8]) + (f[9] - f[10]) + (f[11] - f[12]) +
                                  (f[13] - f[14]);
                const double jy = (f[3] - f[4]) + (f[7] - f[8]) - (f[9] - f[10]) + (f[15] - f[16]) +
                                  (f[17] - f[18]);
                const double jz = (f[5] - f[6]) + (f[11] - f[12]) - (f[13] - f[14]) +
                                  (f[15] - f[16]) - (f[17] - f[18]);
                double Fx = bfx, Fy = bfy, Fz = bfz;
                if constexpr (kField) {
                    const std::int64_t l = lbase + k;
                    Fx += ff[3 * l + 0];
                    Fy += ff[3 * l + 1];
                    Fz += ff[3 * l + 2];
                }
                const double ir = 1.0 / rho;
                const double ux = (jx + 0.5 * Fx) * ir, uy = (jy + 0.5 * Fy) * ir,
                             uz = (jz + 0.5 * Fz) * ir;
                const double usq = ux * ux + uy * uy + uz * uz;
                const double uF = ux * Fx + uy * Fy + uz * Fz;
                const double A = rho * (1.0 - 1.5 * usq);
                // The 9 (i, opp i) pairs: c·u and c·F of the odd direction of each pair.
                const double cu[9] = {ux, uy, uz, ux + uy, ux - uy, ux + uz, ux - uz, uy + uz, uy - uz};
                const double cF[9] = {Fx, Fy, Fz, Fx + Fy, Fx - Fy, Fx + Fz, Fx - Fz, Fy + Fz, Fy - Fz};
                double np[9], nm[9], Sp[9], Sm[9];
#pragma GCC unroll 9
                for (int p = 0; p < 9; ++p) {
                    const double wp = p < 3 ? w1 : w2;
                    const double fa = f[2 * p + 1], fb = f[2 * p + 2];
                    np[p] = 0.5 * (fa + fb) - wp * (A + 4.5 * rho * cu[p] * cu[p]);
                    nm[p] = 0.5 * (fa - fb) - wp * 3.0 * rho * cu[p];
                    Sp[p] = wp * (9.0 * cu[p] * cF[p] - 3.0 * uF);
                    Sm[p] = wp * 3.0 * cF[p];
                }
                double op = rx.omega_plus, om = rx.omega_minus;
                if constexpr (kLocal) {
                    const std::int64_t l = lbase + k;
                    const double Pxx = 2.0 * (np[0] + np[3] + np[4] + np[5] + np[6]) + Fx * ux;
                    const double Pyy = 2.0 * (np[1] + np[3] + np[4] + np[7] + np[8]) + Fy * uy;
                    const double Pzz = 2.0 * (np[2] + np[5] + np[6] + np[7] + np[8]) + Fz * uz;
                    const double Pxy = 2.0 * (np[3] - np[4]) + 0.5 * (Fx * uy + Fy * ux);
                    const double Pxz = 2.0 * (np[5] - np[6]) + 0.5 * (Fx * uz + Fz * ux);
                    const double Pyz = 2.0 * (np[7] - np[8]) + 0.5 * (Fy * uz + Fz * uy);
                    const double PP = Pxx * Pxx + Pyy * Pyy + Pzz * Pzz +
                                      2.0 * (Pxy * Pxy + Pxz * Pxz + Pyz * Pyz);
                    // S = −(3 ω_prev / 2ρ) P, so sqrt(2 S:S) = (3 ω_prev / 2ρ) sqrt(2 P:P).
                    const double gam = 1.5 * omc[l] * ir * std::sqrt(2.0 * PP);
                    double nu = visc.nu(std::max(gam, double(visc.shear_rate_floor)));
                    const bool low = nu < visc.nu_min, high = nu > visc.nu_max;
                    lo += low;
                    hi += high;
                    nu = low ? double(visc.nu_min) : (high ? double(visc.nu_max) : nu);
                    op = 1.0 / (3.0 * nu + 0.5);
                    om = bgk ? op : 1.0 / (magic / (3.0 * nu) + 0.5);
                    omc[l] = op;
                    nuc[l] = nu;
                    shc[l] = gam;
                }
                const double gp = 1.0 - 0.5 * op, gm = 1.0 - 0.5 * om;
                d[i] = Real(f[0] - op * (f[0] - w0 * A) - gp * w0 * 3.0 * uF);
#pragma GCC unroll 9
                for (int p = 0; p < 9; ++p) {
                    const double even = -op * np[p] + gp * Sp[p];
                    const double odd = -om * nm[p] + gm * Sm[p];
                    d[(2 * p + 1) * C + i] = Real(f[2 * p + 1] + even + odd);
                    d[(2 * p + 2) * C + i] = Real(f[2 * p + 2] + even - odd);
                }
            }
        }
    }
    return StepStats{lo, hi};
}

}  // namespace bridgelb::lbm
