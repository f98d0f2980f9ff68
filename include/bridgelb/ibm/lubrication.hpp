#pragma once
// Normal lubrication correction for resolved spheres closer than the lattice can resolve.
// The leading-order Stokes squeeze-film force between two spheres approaching along their line
// of centres is F = −6π μ a*² v_n / h (a* = a₁a₂/(a₁+a₂), h the surface gap, v_n the approach
// speed; Brenner 1961, Chem. Eng. Sci. 16:242; Kim & Karrila 1991, "Microhydrodynamics", §9);
// a sphere and a plane wall is the limit a₂ → ∞ (a* = a₁). The resolved flow already carries
// the part of this force that the grid sees, so only the unresolved remainder is added below a
// cut-off gap h_c (0.75 dx, calibrated), as Nguyen & Ladd (2002, Phys. Rev. E 66:046708) and
// Costa et al. (2015, Phys. Rev. E 92:053012) do:
//   F = −6π μ a*² v_n (1/h − 1/h_c)   for h_min ≤ h < h_c,  with h clamped at h_min below,
// zero for h ≥ h_c (continuous there). h_min (a fraction of a*, roughness) keeps it finite at
// contact, where the DEM contact takes over. Lattice units; v_n > 0 when approaching. h is the
// gap between the hydrodynamic surfaces, radius a + δ(τ) (ibm/hydrodynamic_radius.hpp; δ = 0
// at the calibration τ = 1).
#include <algorithm>
#include <numbers>

namespace bridgelb::ibm {

struct LubricationParams {
    /// h_c (dx), calibrated on two a = 6 dx spheres at τ = 1 (validation `lubrication`: the
    /// resolved IB force follows the Stokes law down to h ≈ 1 dx there, so the former 2 dx
    /// counted the film twice, +33 % at h = 0.6 dx). The resolved near-contact force depends on
    /// τ (+16 % at τ = 0.65 with no correction at all), so no single h_c holds for every τ.
    double cutoff = 0.75;
    double min_gap_frac = 0.01; ///< h_min = min_gap_frac · a*
};

/// Reduced radius a₁a₂/(a₁+a₂); a2 ≤ 0 means a plane wall (a* = a1).
inline double reduced_radius(double a1, double a2) { return a2 > 0 ? a1 * a2 / (a1 + a2) : a1; }

/// Magnitude of the correction force along the line of centres (positive = repulsive when
/// approaching, attractive when separating), for dynamic viscosity mu, gap h, approach speed vn.
inline double lubrication_force(double mu, double a1, double a2, double h, double vn,
                                const LubricationParams& p = {}) {
    if (h >= p.cutoff) return 0.0;
    const double as = reduced_radius(a1, a2);
    const double hh = std::max(h, p.min_gap_frac * as);
    return 6.0 * std::numbers::pi * mu * as * as * vn * (1.0 / hh - 1.0 / p.cutoff);
}

}  // namespace bridgelb::ibm
