#pragma once
// Herschel–Bulkley fluid (Herschel & Bulkley 1926, Kolloid-Z. 39:291), regularised after
// Papanastasiou (1987, J. Rheol. 31:385):
//   tau = tau0 (1 - exp(-m gamma_dot)) + K gamma_dot^n,
//   eta = tau0 (1 - exp(-m gamma_dot)) / gamma_dot + K gamma_dot^(n-1).
// Yield stress plus power-law flow: the usual fit of a bentonite mud (API RP 13D, 2010
// edition, §6 uses the same three-parameter form). n = 1 gives the Bingham law, tau0 = 0 the
// power law.
#include <array>

#include "bridgelb/rheology/bingham.hpp"  // papanastasiou_factor, papanastasiou_param
#include "bridgelb/rheology/math.hpp"
#include "bridgelb/rheology/param.hpp"

namespace bridgelb::rheology {

struct HerschelBulkley {
    static constexpr const char* name = "herschel-bulkley";
    double tau0 = 0;  ///< yield stress [Pa]
    double K = 0;     ///< consistency index [Pa·s^n]
    double n = 1;     ///< flow behaviour index [1]
    double m = 100;   ///< Papanastasiou regularisation parameter [s]

    template <math::Real V>
    V eta(V gamma_dot) const {
        return tau0 * papanastasiou_factor(m, gamma_dot) + K * math::pow(gamma_dot, n - 1.0);
    }

    static constexpr auto params() {
        using P = Param<HerschelBulkley>;
        return std::array{P{.key = "tau0",
                            .member = &HerschelBulkley::tau0,
                            .unit = "Pa",
                            .dim = Dim::stress,
                            .bound = Bound::non_negative,
                            .help = "yield stress tau0",
                            .what = "a yield stress",
                            .note = "; a negative yield stress is not physical"},
                          P{.key = "K",
                            .member = &HerschelBulkley::K,
                            .unit = "Pa·s^n",
                            .dim = Dim::consistency,
                            .bound = Bound::positive,
                            .help = "consistency index K",
                            .what = "a consistency",
                            .exponent = &HerschelBulkley::n},
                          P{.key = "n",
                            .member = &HerschelBulkley::n,
                            .unit = "1",
                            .dim = Dim::none,
                            .bound = Bound::positive,
                            .help = "flow index n (< 1 shear-thinning)",
                            .what = "a flow index",
                            .note = "; n < 1 is shear-thinning, typical muds have n = 0.3–0.9"},
                          papanastasiou_param(&HerschelBulkley::m)};
    }
    /// A bentonite mud, for the registry-wide tests.
    static constexpr HerschelBulkley example() { return {4.0, 0.3, 0.7, 80}; }
};

}  // namespace bridgelb::rheology
