#pragma once
// Carreau fluid (Carreau 1972, Trans. Soc. Rheol. 16:99; form of Bird, Armstrong & Hassager,
// "Dynamics of Polymeric Liquids" Vol. 1, 2nd ed. (1987), Eq. 4.1-9):
//   eta = eta_inf + (eta0 - eta_inf) (1 + (lambda gamma_dot)^2)^((n-1)/2).
// Newtonian plateaus eta0 at rest and eta_inf at high shear, power-law in between: for
// users with a laboratory fit. Bounded at rest, so it needs no regularisation.
#include <cmath>

namespace bridgelb::rheology {

struct Carreau {
    static constexpr const char* name = "carreau";
    double eta0 = 0;     ///< zero-shear viscosity [Pa·s]
    double eta_inf = 0;  ///< infinite-shear viscosity [Pa·s]
    double lambda = 0;   ///< relaxation (time) constant [s]
    double n = 1;        ///< power-law index of the shear-thinning region [1]

    double eta(double gamma_dot) const {
        const double x = lambda * gamma_dot;
        return eta_inf + (eta0 - eta_inf) * std::pow(1.0 + x * x, 0.5 * (n - 1.0));
    }
};

}  // namespace bridgelb::rheology
