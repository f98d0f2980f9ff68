#pragma once
// A coupler's questions to its fluid when the lattice is decomposed over MPI ranks (the
// FluidSetup's block), answered the same on every rank: what crosses a face, whether the run is
// healthy, the pressure of the whole box, the cell holding a point, the summary's rank figures.
// One implementation for the couplers that run on ranks (unresolved and resolved); on one rank
// each is the lattice's own answer. The collective ones say so.
#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/io/hdf5.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/parallel/halo.hpp"
#include "bridgelb/units/converter.hpp"

namespace bridgelb::coupling {

inline bool decomposed(const FluidSetup& fs) {
    return fs.decomposition.ranks() > 1;
}

/// Volume flux out through a face of the global box (m³/s, > 0 leaving), the blocks on the
/// face's plane adding their part in rank order. Collective on ranks.
double outflow_through(const FluidSetup& fs, const units::Converter& conv, int face);

/// The lattice's health; on ranks the first rank's failing cell (global coordinates), the same
/// answer on every rank. Collective on ranks.
lbm::Health health_of(const FluidSetup& fs, double u_limit);

/// This block's fluid cell holding the point x (m; origin: the lattice's first corner), none
/// when the point lies on another block, outside the box or in a solid cell.
std::optional<std::array<int, 3>> fluid_cell_at(const FluidSetup& fs, const Vec3& origin, double dx,
                                                const Vec3& x);

/// The fluid's velocity (m/s) at each point: velocity_of(cell) on the block holding it, zero
/// outside the fluid; on ranks the holder's value for every rank (an exact sum). Collective.
/// exchange = false: this block's share only (zero at the points other blocks hold), not
/// collective.
std::vector<Vec3> velocities_at(const FluidSetup& fs, const Vec3& origin, double dx,
                                std::span<const Vec3> points,
                                const std::function<Vec3(const std::array<int, 3>&)>& velocity_of,
                                bool exchange = true);

/// This rank's block of the fluid into the checkpoint group's "fluid" (created by the first
/// block): io::save_fluid with the block's place in the lattice (Coupler::save_block).
void save_fluid_block(const FluidSetup& fs, io::h5::Location& group);

/// The summary's populations digest (equal across rank counts when the populations are, bit
/// for bit) and, on ranks, the rank grid and the halo's bytes and seconds per step (the halo
/// exchanged `per_step` times a step). Collective on ranks.
void summarise_lattice(nlohmann::json& j, const FluidSetup& fs,
                       const parallel::HaloExchange<lbm::Fluid<double>>* halo, int per_step = 1);

}  // namespace bridgelb::coupling
