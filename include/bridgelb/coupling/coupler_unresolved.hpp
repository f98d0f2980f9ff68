#pragma once
// The unresolved mode behind the coupled driver's Coupler interface (coupling/coupler.hpp): the
// case's geometry voxelised into an lbm::Fluid with its porous formulation on (cell flags, the
// case's face conditions), the mud's local viscosity from the strain rate of the volume-averaged
// flow, and the Coupling of coupling.hpp (void fraction, Di Felice or another drag law,
// pressure-gradient and viscous forces, implicit drag, the reaction spread back). SI across the
// interface, lattice inside.
//
// Hydrostatics: the lattice carries p − ρ_f g·x; the grains get −V_p ∇P̄ with ∇P̄ = ρ_f g
// inside their pressure-gradient force, so the loads include buoyancy
// (grain_loads adds nothing), and the fluid gets −∇P̄ + ρ_f ε g, which the spread reaction of
// that force cancels where grains sit.
#include <memory>

#include "bridgelb/coupling/coupler.hpp"

namespace bridgelb::coupling {

/// The refusals `bridgelb check` applies: [unresolved] options at the case's dx and the
/// largest grain (kernel width ≥ dx, void-fraction clamp in (0, 1], a known drag law).
void check_unresolved_case(const CouplerInput& in);

std::unique_ptr<Coupler> make_unresolved_coupler(const CouplerInput& in);

}  // namespace bridgelb::coupling
