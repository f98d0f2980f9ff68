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
//
// Why it is stable, and the default C_V: if the hydrodynamic load answers a velocity change
// within the step as F^n ≈ −β ρ_f V_p (U^n − U^{n−1}) (β: the fluid mass, in units of ρ_f V_p,
// that the forcing drags along in one step), the increments obey ΔU^{n+1} = λ ΔU^n with
// λ = (C_V − β)/(ρ_p/ρ_f + C_V), so |λ| < 1 iff ρ_p/ρ_f + 2 C_V > β. Probes of a free sphere
// (validation density-ratio-stability, 600 steps, stability edge found by bisection on C_V) fit
// that one condition for ρ_p/ρ_f = 0.1 … 2 with β ≈ 3.5 at d = 8 dx, τ = 0.56; β falls with d and
// τ (≈ 2.5–3.3 at d = 12, τ = 0.56; 2.8–3.3 at d = 8, τ = 1) and rises towards τ = 1/2 (4.3–5.3
// at d = 8, τ = 0.515; < 5.3 at d = 6). The default therefore makes ρ_p/ρ_f + 2 C_V = 6 (margin
// over the largest β measured), never below the former C_V = 1:
//   C_V = max(1, (6 − ρ_p/ρ_f)/2)   (2.85 at 0.3, 2.71 at 0.58, 1 from 4 up).
// The term vanishes at constant velocity, so it changes the transient, not a terminal balance;
// its price is a lag of ≈ C_V ρ_f/ρ_p steps in the response to a load change (≈ 10 steps at 0.3),
// first order in Δt.
#include <algorithm>
#include <numbers>

#include "bridgelb/ibm/vec.hpp"

namespace bridgelb::ibm {

/// Default C_V for a particle/fluid density ratio (see above): ρ_p/ρ_f + 2 C_V ≥ 6, C_V ≥ 1.
inline double auto_virtual_mass(double density_ratio) {
    return std::max(1.0, 0.5 * (6.0 - density_ratio));
}

struct Sphere {
    V3 x{0, 0, 0}, v{0, 0, 0}, w{0, 0, 0};
    double radius = 0;
    double density = 1;  ///< ρ_p/ρ_f
    bool fixed = false;
    double virtual_mass = -1.0;  ///< C_V (0: none; < 0, the default: auto_virtual_mass(density))
    V3 dv_prev{0, 0, 0}, dw_prev{0, 0, 0};  ///< U^n − U^{n−1}, ω^n − ω^{n−1}

    double mass() const { return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
    double inertia() const { return 0.4 * mass() * radius * radius; }
    double cv() const { return virtual_mass >= 0 ? virtual_mass : auto_virtual_mass(density); }
    /// Momentum including the virtual-mass term, the quantity conserved with the fluid's.
    V3 momentum() const { return mass() * v + (cv() * mass() / density) * dv_prev; }
};

inline void advance(Sphere& s, const V3& force, const V3& torque, double dt = 1.0) {
    if (s.fixed) return;
    const V3 v0 = s.v;
    const double cm = s.cv() * s.mass() / s.density, ci = s.cv() * s.inertia() / s.density;
    const V3 dv = (1.0 / (s.mass() + cm)) * (dt * force + cm * s.dv_prev);
    const V3 dw = (1.0 / (s.inertia() + ci)) * (dt * torque + ci * s.dw_prev);
    s.v += dv, s.w += dw;
    s.dv_prev = dv, s.dw_prev = dw;
    s.x += (0.5 * dt) * (v0 + s.v);
}

}  // namespace bridgelb::ibm
