#pragma once
// Newton–Euler equations of a rigid sphere in lattice units (Δt = 1), for runs whose particles
// are advanced by the coupling itself (validation cases; the resolved driver uses dem::System):
//   m_p dU/dt = F_h + F_ext,   I_p dω/dt = T_h + T_ext,   dX/dt = U,
// m_p = ρ_p (4/3)π R³, I_p = (2/5) m_p R². Velocity by forward Euler with the loads of the step,
// position by the trapezoidal rule of the old and new velocity (second order for a constant
// load). ρ_p is in units of the lattice fluid density (ρ_f = 1).
#include <numbers>

#include "bridgelb/ibm/vec.hpp"

namespace bridgelb::ibm {

struct Sphere {
    V3 x{0, 0, 0}, v{0, 0, 0}, w{0, 0, 0};
    double radius = 0;
    double density = 1;  ///< ρ_p/ρ_f
    bool fixed = false;

    double mass() const { return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
    double inertia() const { return 0.4 * mass() * radius * radius; }
};

inline void advance(Sphere& s, const V3& force, const V3& torque, double dt = 1.0) {
    if (s.fixed) return;
    const V3 v0 = s.v;
    s.v += (dt / s.mass()) * force;
    s.w += (dt / s.inertia()) * torque;
    s.x += (0.5 * dt) * (v0 + s.v);
}

}  // namespace bridgelb::ibm
