#pragma once
// Steady settling predicted by a drag law (docs/references.md §4.2 and §4.4): a grain of diameter d,
// density ρ_p in a homogeneous suspension of void fraction ε settles when the drag balances
// its weight less the mixture-hydrostatic pressure-gradient force,
//   β(w) w = ε (ρ_p − ρ_f) g V_p,   V_p = π d³/6,
// with w the interstitial slip |u_f − v|; the superficial slip U_s = ε w is the settling
// velocity in the zero-volume-flux frame (Richardson & Zaki 1954). ε = 1 gives the
// single-grain terminal velocity u_t = w.
#include <cmath>
#include <numbers>

#include "bridgelb/unresolved/drag_law.hpp"

namespace bridgelb::unresolved {

/// Interstitial slip w solving the balance above (bisection on the monotone β(w) w).
inline double settling_slip(DragLaw law, double d, double rho_p, double rho_f, double mu, double g,
                            double eps = 1.0) {
    const double vp = std::numbers::pi / 6.0 * d * d * d;
    const double target = eps * (rho_p - rho_f) * g * vp;
    double lo = 0, hi = 1.0;
    while (drag_coefficient(law, d, eps, hi, rho_f, mu) * hi < target) hi *= 2;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (drag_coefficient(law, d, eps, mid, rho_f, mu) * mid < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace bridgelb::unresolved
