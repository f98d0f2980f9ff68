#pragma once
// Newton–Euler equations of a rigid sphere in lattice units (Δt = 1), for runs whose particles
// are advanced by the coupling itself (validation cases; the resolved driver uses dem::System):
//   m_p dU/dt = F_h + F_ext,   I_p dω/dt = T_h + T_ext,   dX/dt = U,
// m_p = ρ_p (4/3)π R³, I_p = (2/5) m_p R². Velocity by forward Euler with the loads of the step,
// position by the trapezoidal rule of the old and new velocity (second order for a constant
// load). ρ_p is in units of the lattice fluid density (ρ_f = 1).
//
// Virtual-mass stabilisation (Schwarz, Kempe & Fröhlich 2015, J. Comput. Phys. 281:591): the
// explicit coupling feeds the marker force, which reacts within one step to a change of the
// particle velocity through the whole stencil shell of fluid, back into the particle and
// oscillates step to step when that fluid mass exceeds the particle's (observed here at
// ρ_p/ρ_f = 2, d = 8 dx). Both sides get C_V ρ_f V_p dU/dt, the left implicit, the right lagged:
//   (m_p + C_V ρ_f V_p)(U^{n+1} − U^n) = F dt + C_V ρ_f V_p (U^n − U^{n−1}),
// first-order consistent, and exact in the momentum bookkeeping (the extra term telescopes:
// Σ_n [C(ΔU^{n+1}) − C(ΔU^n)]); same for rotation with C_V ρ_f I_p/ρ_p. C_V = 0 is the plain
// scheme.
#include <numbers>

#include "bridgelb/ibm/vec.hpp"

namespace bridgelb::ibm {

struct Sphere {
    V3 x{0, 0, 0}, v{0, 0, 0}, w{0, 0, 0};
    double radius = 0;
    double density = 1;  ///< ρ_p/ρ_f
    bool fixed = false;
    double virtual_mass = 1.0;  ///< C_V (0: none)
    V3 dv_prev{0, 0, 0}, dw_prev{0, 0, 0};  ///< U^n − U^{n−1}, ω^n − ω^{n−1}

    double mass() const { return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
    double inertia() const { return 0.4 * mass() * radius * radius; }
    /// Momentum including the virtual-mass term, the quantity conserved with the fluid's.
    V3 momentum() const { return mass() * v + (virtual_mass * mass() / density) * dv_prev; }
};

inline void advance(Sphere& s, const V3& force, const V3& torque, double dt = 1.0) {
    if (s.fixed) return;
    const V3 v0 = s.v;
    const double cm = s.virtual_mass * s.mass() / s.density, ci = s.virtual_mass * s.inertia() / s.density;
    const V3 dv = (1.0 / (s.mass() + cm)) * (dt * force + cm * s.dv_prev);
    const V3 dw = (1.0 / (s.inertia() + ci)) * (dt * torque + ci * s.dw_prev);
    s.v += dv, s.w += dw;
    s.dv_prev = dv, s.dw_prev = dw;
    s.x += (0.5 * dt) * (v0 + s.v);
}

}  // namespace bridgelb::ibm
