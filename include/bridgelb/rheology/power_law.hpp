#pragma once
// Power-law (Ostwald–de Waele) fluid: tau = K |gamma_dot|^(n-1) gamma_dot, so the apparent
// viscosity is eta = K gamma_dot^(n-1); n < 1 shear-thinning (drilling mud), n > 1
// shear-thickening. Source: Ostwald (1925), de Waele (1923); as used in Bird, Stewart &
// Lightfoot (2002) Eq. 8.3-3 and Chhabra & Richardson, "Non-Newtonian Flow and Applied
// Rheology" (2008) Eq. 1.16. The reference study's mud (its §3.1) follows this law.
#include <cmath>

namespace bridgelb::rheology {

struct PowerLaw {
    static constexpr const char* name = "power-law";
    double K = 0;  ///< consistency index [Pa·s^n]
    double n = 1;  ///< flow behaviour index [1]

    double eta(double gamma_dot) const { return K * std::pow(gamma_dot, n - 1.0); }
};

}  // namespace bridgelb::rheology
