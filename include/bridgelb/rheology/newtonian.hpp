#pragma once
// Newtonian fluid: constant dynamic viscosity, tau = mu * gamma_dot.
// Source: Newton's law of viscosity; e.g. Bird, Stewart & Lightfoot, "Transport Phenomena",
// 2nd ed. (2002), Eq. 1.1-2.
//
// Units: the parameters are SI (mu in Pa·s) when the law describes the mud; after
// `to_lattice` the same struct holds lattice units and eta() returns the kinematic lattice
// viscosity nu (see rheology/lattice.hpp).
#include <array>

#include "bridgelb/rheology/math.hpp"
#include "bridgelb/rheology/param.hpp"

namespace bridgelb::rheology {

struct Newtonian {
    static constexpr const char* name = "newtonian";
    double mu = 0;  ///< dynamic viscosity [Pa·s]

    template <math::Real V>
    V eta(V /*gamma_dot*/) const {
        return math::splat<V>(mu);
    }

    static constexpr auto params() {
        using P = Param<Newtonian>;
        return std::array{P{.key = "mu",
                            .member = &Newtonian::mu,
                            .unit = "Pa·s",
                            .dim = Dim::viscosity,
                            .bound = Bound::positive,
                            .help = "dynamic viscosity (when absent, fitted from rheology.fann)",
                            .what = "a viscosity"}};
    }
    /// Water-like, for the registry-wide tests.
    static constexpr Newtonian example() { return {0.01}; }
};

}  // namespace bridgelb::rheology
