#pragma once
// Power-law (Ostwald–de Waele) fluid: tau = K |gamma_dot|^(n-1) gamma_dot, so the apparent
// viscosity is eta = K gamma_dot^(n-1); n < 1 shear-thinning (drilling mud), n > 1
// shear-thickening. Source: Ostwald (1925), de Waele (1923); as used in Bird, Stewart &
// Lightfoot (2002) Eq. 8.3-3 and Chhabra & Richardson, "Non-Newtonian Flow and Applied
// Rheology" (2008) Eq. 1.16. The reference study's mud (its §3.1) follows this law.
//
// The shape of every law (registered in rheology/law.hpp): its name; its parameters as
// members; eta() written once for double and vec8 (rheology/math.hpp); params(), what the
// case keys, checks, JSON, description and lattice scaling need to know of each member
// (rheology/param.hpp); example(), a typical set for the registry-wide unit tests.
#include <array>

#include "bridgelb/rheology/math.hpp"
#include "bridgelb/rheology/param.hpp"

namespace bridgelb::rheology {

struct PowerLaw {
    static constexpr const char* name = "power-law";
    double K = 0;  ///< consistency index [Pa·s^n]
    double n = 1;  ///< flow behaviour index [1]

    template <math::Real V>
    V eta(V gamma_dot) const {
        return K * math::pow(gamma_dot, n - 1.0);
    }

    static constexpr auto params() {
        using P = Param<PowerLaw>;
        return std::array{P{.key = "K",
                            .member = &PowerLaw::K,
                            .unit = "Pa·s^n",
                            .dim = Dim::consistency,
                            .bound = Bound::positive,
                            .help = "consistency index K",
                            .what = "a consistency",
                            .exponent = &PowerLaw::n},
                          P{.key = "n",
                            .member = &PowerLaw::n,
                            .unit = "1",
                            .dim = Dim::none,
                            .bound = Bound::positive,
                            .help = "flow index n (< 1 shear-thinning)",
                            .what = "a flow index",
                            .note = "; n < 1 is shear-thinning, typical muds have n = 0.3–0.9"}};
    }
    /// The reference study's order of magnitude, for the registry-wide tests.
    static constexpr PowerLaw example() { return {0.4, 0.5}; }
};

}  // namespace bridgelb::rheology
