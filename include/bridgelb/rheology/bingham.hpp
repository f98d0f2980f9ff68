#pragma once
// Bingham plastic, regularised after Papanastasiou (1987, J. Rheol. 31:385):
//   tau = PV gamma_dot + YP (1 - exp(-m gamma_dot)),
//   eta = PV + YP (1 - exp(-m gamma_dot)) / gamma_dot.
// The ideal Bingham law (Bingham 1922) is the limit m -> infinity: no flow below the yield
// point YP. The regularised viscosity is finite at rest (eta -> PV + YP m), so the lattice
// viscosity clamp, not a singularity, bounds the unyielded plug. Drilling engineers give
// PV (plastic viscosity) and YP (yield point) from Fann readings, API RP 13D.
#include <cmath>

namespace bridgelb::rheology {

/// (1 - exp(-m g)) / g without cancellation for small m g; -> m as g -> 0.
inline double papanastasiou_factor(double m, double gamma_dot) {
    const double x = m * gamma_dot;
    return x < 1e-12 ? m : -std::expm1(-x) / gamma_dot;
}

struct Bingham {
    static constexpr const char* name = "bingham";
    double pv = 0;    ///< plastic viscosity [Pa·s]
    double yp = 0;    ///< yield point (yield stress) [Pa]
    double m = 100;   ///< Papanastasiou regularisation parameter [s]

    double eta(double gamma_dot) const { return pv + yp * papanastasiou_factor(m, gamma_dot); }
};

}  // namespace bridgelb::rheology
