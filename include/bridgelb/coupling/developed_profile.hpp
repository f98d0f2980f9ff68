#pragma once
// Fully developed laminar (Newtonian) inflow for a duct of any cross-section: the axial
// velocity solves the Poisson problem ∇²u = −1 on the face's fluid cells with u = 0 half a
// cell outside them (White, "Viscous Fluid Flow", §3-3), scaled to the requested mean.
// For a circle this is the Hagen–Poiseuille paraboloid, for a slot the plane Poiseuille
// parabola, for the wellbore's pipe-plus-slot mouth the exact composite shape.
#include <cstdint>
#include <span>
#include <vector>

namespace bridgelb::coupling {

/// `fluid` marks the face cells (na × nb, a fastest) that are fluid. Returns na·nb values
/// whose mean over the fluid cells is `mean`; 0 on solid cells.
std::vector<double> developed_profile(std::span<const std::uint8_t> fluid, int na, int nb,
                                      double mean);

}  // namespace bridgelb::coupling
