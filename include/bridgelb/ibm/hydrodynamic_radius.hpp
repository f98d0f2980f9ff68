#pragma once
// Hydrodynamic radius of an immersed-boundary sphere against the relaxation time τ.
// The marker retraction r_d (forcing.hpp) is calibrated at τ = 1 (validation
// sphere-array-retraction, the procedure of Breugem 2012, J. Comput. Phys. 231:4469), where an
// IB sphere of nominal radius a acts as a sphere of radius a. At smaller τ it acts as a slightly
// larger one: the drag of the simple-cubic array rises (validation sphere-array-tau, c = 0.125,
// d = 11.79 dx). Reading that rise as a radius offset δ: an array of spheres of radius a + δ in
// the same cell has K = F/(6π μ a U) = K_ZH(c_h)(a + δ)/a, c_h = c (1 + δ/a)³, so to first order
//   K/K_ZH − 1 = E₁ + (1 + 3s) δ/a,   s = d ln K_ZH / d ln c = 0.838 at c = 0.125
// (Zick & Homsy 1982, J. Fluid Mech. 115:13, Table 2: quadratic in ln c through c = 0.064, 0.125,
// 0.216), E₁ the excess at τ = 1. Hence δ(τ) = a [E(τ) − E(1)]/(1 + 3s) with a = 5.893 dx and
// E(τ) = +3.117 %, +2.817 %, +2.709 %, +1.367 % at τ = 0.56, 0.624, 0.65, 1 (sphere-array-tau):
//   δ = 0.0293, 0.0243, 0.0225, 0 dx.
// δ is a lattice-scale shift of the diffuse interface, taken as independent of a (in dx), and
// interpolated linearly in τ; outside the measured range it is held at the end values (τ < 0.56:
// 0.0293; τ > 1: 0, not measured). It is the gap offset that the lubrication correction
// (lubrication.hpp) and the lubrication validation measure the gap with: h = |x₁ − x₂| − (a₁ + δ)
// − (a₂ + δ).
#include <array>
#include <cstddef>
#include <utility>

namespace bridgelb::ibm {

/// δ(τ) in dx (see above); add to the nominal radius for the hydrodynamic surface.
inline double hydrodynamic_offset(double tau) {
    static constexpr std::array<std::pair<double, double>, 4> kTable{
        {{0.56, 0.0293}, {0.624, 0.0243}, {0.65, 0.0225}, {1.0, 0.0}}};
    if (tau <= kTable.front().first) return kTable.front().second;
    if (tau >= kTable.back().first) return kTable.back().second;
    for (std::size_t i = 1; i < kTable.size(); ++i)
        if (tau <= kTable[i].first) {
            const auto [t0, d0] = kTable[i - 1];
            const auto [t1, d1] = kTable[i];
            return d0 + (d1 - d0) * (tau - t0) / (t1 - t0);
        }
    return 0.0;
}

}  // namespace bridgelb::ibm
