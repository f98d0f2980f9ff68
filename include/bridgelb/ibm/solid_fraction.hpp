#pragma once
// Volume fraction of a resolved sphere in each lattice cell, and the momentum of the fluid that
// the immersed boundary leaves inside it.
//
// With an immersed boundary the lattice fluid fills the particle too. Its momentum
// I = ∫_{V_p} ρ u dV enters the particle's equations of motion (Breugem 2012, J. Comput. Phys.
// 231:4469, Eqs. 11–12; Kempe & Fröhlich 2012, J. Comput. Phys. 231:3663, §2.3): evaluating it
// from the actual Eulerian velocity, rather than Uhlmann's (2005) rigid-body estimate ρ V_p U_p,
// is what keeps particles lighter than the fluid (ρ_p/ρ_f down to ≈ 0.3) stable.
//
// Cell fraction: the linear ramp φ = clamp(R − |x − x_c| + ½, 0, 1) of the cell-centre
// distance (a first-order estimate of the cut-cell volume; Σ φ equals the sphere volume to
// O(dx²/R²)). The same φ gives the solid-fraction output field.
#include <algorithm>
#include <span>

#include "bridgelb/ibm/forcing.hpp"
#include "bridgelb/ibm/vec.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace bridgelb::ibm {

inline double cell_solid_fraction(double distance_from_centre, double radius) {
    return std::clamp(radius - distance_from_centre + 0.5, 0.0, 1.0);
}

/// Linear and angular (about the centre) momentum of the lattice fluid inside a body:
/// Σ φ ρ u and Σ φ (x − x_c) × ρ u over fluid cells, periodic faces wrapped. On a block
/// (frame): the sums over the block's cells, the body in the global lattice's coordinates.
template <class Real>
void internal_momentum(const lbm::Fluid<Real>& fl, const Body& b, V3& linear, V3& angular,
                       const BlockFrame& frame = {});

/// Solid fraction of all bodies per interior cell (x fastest), clamped to 1 where bodies overlap.
template <class Real>
void fill_solid_fraction(const lbm::Fluid<Real>& fl, std::span<const Body> bodies,
                         std::span<double> out, const BlockFrame& frame = {});

}  // namespace bridgelb::ibm
