#pragma once
// Herschel–Bulkley fluid (Herschel & Bulkley 1926, Kolloid-Z. 39:291), regularised after
// Papanastasiou (1987, J. Rheol. 31:385):
//   tau = tau0 (1 - exp(-m gamma_dot)) + K gamma_dot^n,
//   eta = tau0 (1 - exp(-m gamma_dot)) / gamma_dot + K gamma_dot^(n-1).
// Yield stress plus power-law flow: the usual fit of a bentonite mud (API RP 13D, 2010
// edition, §6 uses the same three-parameter form). n = 1 gives the Bingham law, tau0 = 0 the
// power law.
#include <cmath>

#include "bridgelb/rheology/bingham.hpp"  // papanastasiou_factor

namespace bridgelb::rheology {

struct HerschelBulkley {
    static constexpr const char* name = "herschel-bulkley";
    double tau0 = 0;  ///< yield stress [Pa]
    double K = 0;     ///< consistency index [Pa·s^n]
    double n = 1;     ///< flow behaviour index [1]
    double m = 100;   ///< Papanastasiou regularisation parameter [s]

    double eta(double gamma_dot) const {
        return tau0 * papanastasiou_factor(m, gamma_dot) + K * std::pow(gamma_dot, n - 1.0);
    }
};

}  // namespace bridgelb::rheology
