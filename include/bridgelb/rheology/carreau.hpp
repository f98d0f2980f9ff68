#pragma once
// Carreau fluid (Carreau 1972, Trans. Soc. Rheol. 16:99; form of Bird, Armstrong & Hassager,
// "Dynamics of Polymeric Liquids" Vol. 1, 2nd ed. (1987), Eq. 4.1-9):
//   eta = eta_inf + (eta0 - eta_inf) (1 + (lambda gamma_dot)^2)^((n-1)/2).
// Newtonian plateaus eta0 at rest and eta_inf at high shear, power-law in between: for
// users with a laboratory fit. Bounded at rest, so it needs no regularisation.
#include <fmt/format.h>

#include <array>
#include <string>

#include "bridgelb/rheology/math.hpp"
#include "bridgelb/rheology/param.hpp"

namespace bridgelb::rheology {

struct Carreau {
    static constexpr const char* name = "carreau";
    double eta0 = 0;     ///< zero-shear viscosity [Pa·s]
    double eta_inf = 0;  ///< infinite-shear viscosity [Pa·s]
    double lambda = 0;   ///< relaxation (time) constant [s]
    double n = 1;        ///< power-law index of the shear-thinning region [1]

    template <math::Real V>
    V eta(V gamma_dot) const {
        const V x = lambda * gamma_dot;
        return eta_inf + (eta0 - eta_inf) * math::pow(1.0 + x * x, 0.5 * (n - 1.0));
    }

    static constexpr auto params() {
        using P = Param<Carreau>;
        return std::array{P{.key = "eta0",
                            .member = &Carreau::eta0,
                            .unit = "Pa·s",
                            .dim = Dim::viscosity,
                            .bound = Bound::positive,
                            .help = "zero-shear viscosity"},
                          P{.key = "eta_inf",
                            .member = &Carreau::eta_inf,
                            .unit = "Pa·s",
                            .dim = Dim::viscosity,
                            .bound = Bound::non_negative,
                            .help = "infinite-shear viscosity"},
                          P{.key = "lambda",
                            .member = &Carreau::lambda,
                            .unit = "s",
                            .dim = Dim::time,
                            .bound = Bound::non_negative,
                            .help = "time constant lambda"},
                          P{.key = "n",
                            .member = &Carreau::n,
                            .unit = "1",
                            .dim = Dim::none,
                            .bound = Bound::positive,
                            .help = "flow index n (< 1 shear-thinning)",
                            .what = "a flow index",
                            .note = "; n < 1 is shear-thinning, typical muds have n = 0.3–0.9"}};
    }
    /// What the parameters get wrong together ("" when nothing): the plateaus must be in the
    /// order n gives (thinning n < 1 falls from eta0 to eta_inf).
    std::string invalid() const {
        if (n > 1 ? eta_inf >= eta0 : eta_inf <= eta0) return "";
        return fmt::format(
            "carreau with n = {} needs eta_inf {} eta0 (got eta0 = {}, eta_inf = {})", n,
            n > 1 ? ">=" : "<=", eta0, eta_inf);
    }
    /// Why rheology.fann cannot give this law (rheology/fann.cpp).
    static constexpr const char* no_fann_fit =
        "four parameters, and a viscometer does not reach its plateaus";
    /// A polymer mud with both plateaus, for the registry-wide tests.
    static constexpr Carreau example() { return {1.0, 0.005, 0.8, 0.4}; }
};

}  // namespace bridgelb::rheology
