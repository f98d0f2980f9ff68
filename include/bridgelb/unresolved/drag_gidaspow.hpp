#pragma once
// Gidaspow (1994), "Multiphase Flow and Fluidization", Academic Press: the Ergun (1952)
// equation for dense beds (ε < 0.8) and Wen & Yu (1966, Chem. Eng. Prog. Symp. Ser. 62:100)
// above. Momentum-exchange coefficient per unit volume (w = |u_f − v| interstitial slip):
//   ε < 0.8 : β_V = 150 (1−ε)² μ / (ε d²) + 1.75 (1−ε) ρ w / d
//   ε ≥ 0.8 : β_V = ¾ C_d ε (1−ε) ρ w ε^(−2.65) / d,  C_d = 24/Re (1 + 0.15 Re^0.687)
//             (0.44 for Re ≥ 1000), Re = ε ρ d w / μ
// and per particle β = β_V V_p / (1 − ε), so that f = β (u_f − v). In a fixed bed this gives
// back exactly the Ergun pressure drop (see docs/theory/unresolved.md).
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bridgelb::unresolved::gidaspow {

inline double coefficient(double d, double eps, double slip, double rho, double mu) {
    const double vp = std::numbers::pi / 6.0 * d * d * d;
    const double s = std::max(1.0 - eps, 1e-12);
    if (eps < 0.8) {
        const double bv = 150.0 * s * s * mu / (eps * d * d) + 1.75 * s * rho * slip / d;
        return bv * vp / s;
    }
    const double re = eps * rho * d * slip / mu;
    // ¾ C_d ρ w = ¾ (C_d Re) μ/(ε d): finite as w → 0.
    const double cdre = re < 1000 ? 24.0 * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * re;
    const double bv = 0.75 * cdre * mu / (eps * d) * eps * s * std::pow(eps, -2.65) / d;
    return bv * vp / s;
}

}  // namespace bridgelb::unresolved::gidaspow

namespace bridgelb::unresolved {

/// The law's registry entry (unresolved/drag_law.hpp): its case-file name (unresolved.drag)
/// and β = coefficient(d, eps, slip, rho, mu) with the signature every drag law has.
struct GidaspowDrag {
    static constexpr const char* name = "gidaspow";
    static constexpr const char* summary = "Gidaspow (1994): Ergun below eps = 0.8, Wen & Yu above";
    static double coefficient(double d, double eps, double slip, double rho, double mu) {
        return gidaspow::coefficient(d, eps, slip, rho, mu);
    }
};

}  // namespace bridgelb::unresolved
