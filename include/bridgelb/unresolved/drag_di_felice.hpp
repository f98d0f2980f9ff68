#pragma once
// Di Felice (1994), "The voidage function for fluid-particle interaction systems",
// Int. J. Multiphase Flow 20:153 — the drag law of the reference study, its Eqs. (8)–(10):
//   Re   = ρ d ε |u_f − v| / μ                       (superficial slip, Eq. 10)
//   C_d0 = (0.63 + 4.8/√Re)²                         (Dallavalle, Eq. 9)
//   χ    = 3.7 − 0.65 exp(−(1.5 − log10 Re)²/2)      (Eq. 9, "β" in the paper)
//   f_d  = (π/8) C_d0 ρ d² ε² |u_f − v| (u_f − v) ε^(−χ)   (Eq. 8)
// u_f is the interstitial fluid velocity, ε the local void fraction, μ the local apparent
// viscosity. Written as f_d = β (u_f − v), with C_d0 Re = (0.63 √Re + 4.8)² so that β stays
// finite as the slip vanishes: β = (π/8) μ d ε^(1−χ) (0.63 √Re + 4.8)².
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bridgelb::unresolved::di_felice {

inline double chi(double re) {
    const double r = std::max(re, 1e-300);  // log10(0) → −∞, exp → 0, χ → 3.7
    const double s = 1.5 - std::log10(r);
    return 3.7 - 0.65 * std::exp(-0.5 * s * s);
}

/// Dallavalle's single-sphere drag coefficient.
inline double cd0(double re) {
    const double a = 0.63 + 4.8 / std::sqrt(re);
    return a * a;
}

/// Voidage factor ε^(−χ(Re)).
inline double voidage_factor(double eps, double re) { return std::pow(eps, -chi(re)); }

/// β such that f_d = β (u_f − v). slip = |u_f − v| (interstitial), mu dynamic viscosity.
inline double coefficient(double d, double eps, double slip, double rho, double mu) {
    const double re = rho * d * eps * slip / mu;
    const double a = 0.63 * std::sqrt(re) + 4.8;
    return std::numbers::pi / 8.0 * mu * d * std::pow(eps, 1.0 - chi(re)) * a * a;
}

}  // namespace bridgelb::unresolved::di_felice

namespace bridgelb::unresolved {

/// The law's registry entry (unresolved/drag_law.hpp): its case-file name (unresolved.drag)
/// and β = coefficient(d, eps, slip, rho, mu) with the signature every drag law has.
struct DiFeliceDrag {
    static constexpr const char* name = "di-felice";
    static constexpr const char* summary =
        "Di Felice (1994): Dallavalle C_d0 with voidage function eps^-chi(Re)";
    static double coefficient(double d, double eps, double slip, double rho, double mu) {
        return di_felice::coefficient(d, eps, slip, rho, mu);
    }
};

}  // namespace bridgelb::unresolved
