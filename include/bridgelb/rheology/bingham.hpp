#pragma once
// Bingham plastic, regularised after Papanastasiou (1987, J. Rheol. 31:385):
//   tau = PV gamma_dot + YP (1 - exp(-m gamma_dot)),
//   eta = PV + YP (1 - exp(-m gamma_dot)) / gamma_dot.
// The ideal Bingham law (Bingham 1922) is the limit m -> infinity: no flow below the yield
// point YP. The regularised viscosity is finite at rest (eta -> PV + YP m), so the lattice
// viscosity clamp, not a singularity, bounds the unyielded plug. Drilling engineers give
// PV (plastic viscosity) and YP (yield point) from Fann readings, API RP 13D.
#include <array>

#include "bridgelb/rheology/math.hpp"
#include "bridgelb/rheology/param.hpp"

namespace bridgelb::rheology {

/// (1 - exp(-m g)) / g without cancellation for small m g; -> m as g -> 0.
template <math::Real V>
inline V papanastasiou_factor(double m, V gamma_dot) {
    const V x = m * gamma_dot;
    return x < 1e-12 ? math::splat<V>(m) : -math::expm1(-x) / gamma_dot;
}

/// The Papanastasiou parameter, a parameter of every law regularised that way (bingham,
/// herschel-bulkley): one case key with a default.
template <class L>
constexpr Param<L> papanastasiou_param(double L::*member) {
    return {
        .key = "papanastasiou_m",
        .member = member,
        .unit = "s",
        .dim = Dim::time,
        .bound = Bound::positive,
        .help =
            "Papanastasiou regularisation parameter m; the stress is tau0 (1 - exp(-m gamma_dot)) "
            "+ ..., larger m is closer to a true yield stress",
        .what = "a Papanastasiou parameter",
        .def = 100.0,
        .label = "Papanastasiou m"};
}

struct Bingham {
    static constexpr const char* name = "bingham";
    double pv = 0;   ///< plastic viscosity [Pa·s]
    double yp = 0;   ///< yield point (yield stress) [Pa]
    double m = 100;  ///< Papanastasiou regularisation parameter [s]

    template <math::Real V>
    V eta(V gamma_dot) const {
        return pv + yp * papanastasiou_factor(m, gamma_dot);
    }

    static constexpr auto params() {
        using P = Param<Bingham>;
        return std::array{P{.key = "pv",
                            .member = &Bingham::pv,
                            .unit = "Pa·s",
                            .dim = Dim::viscosity,
                            .bound = Bound::positive,
                            .help = "plastic viscosity PV (1 cP = 1e-3 Pa·s)",
                            .what = "a plastic viscosity",
                            .label = "PV",
                            .field = [](double v) { return v * 1e3; },
                            .field_unit = "cP"},
                          P{.key = "yp",
                            .member = &Bingham::yp,
                            .unit = "Pa",
                            .dim = Dim::stress,
                            .bound = Bound::non_negative,
                            .help = "yield point YP (1 lb/100ft² = 0.4788 Pa)",
                            .what = "a yield point",
                            .note = "; a negative yield stress is not physical",
                            .label = "YP",
                            .field = [](double v) { return v / 0.47880259; },
                            .field_unit = "lb/100ft²"},
                          papanastasiou_param(&Bingham::m)};
    }
    /// PV 14.5 cP, YP 22.6 lb/100ft², for the registry-wide tests.
    static constexpr Bingham example() { return {0.0145, 10.8, 50}; }
};

}  // namespace bridgelb::rheology
