#pragma once
// Newtonian fluid: constant dynamic viscosity, tau = mu * gamma_dot.
// Source: Newton's law of viscosity; e.g. Bird, Stewart & Lightfoot, "Transport Phenomena",
// 2nd ed. (2002), Eq. 1.1-2.
//
// Units: the parameters are SI (mu in Pa·s) when the law describes the mud; after
// `to_lattice` the same struct holds lattice units and eta() returns the kinematic lattice
// viscosity nu (see rheology/lattice.hpp).

namespace bridgelb::rheology {

struct Newtonian {
    static constexpr const char* name = "newtonian";
    double mu = 0;  ///< dynamic viscosity [Pa·s]

    double eta(double /*gamma_dot*/) const { return mu; }
};

}  // namespace bridgelb::rheology
