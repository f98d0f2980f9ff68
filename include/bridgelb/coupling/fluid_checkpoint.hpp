#pragma once
// The checkpoint of a decomposed lattice (the fluid mode's and the unresolved coupler's on MPI
// ranks): each rank's block, as io::fluid_cells gives it, assembled on rank 0 into the whole
// lattice's cells, so the file is the one a single rank writes and a run restarts from it on
// any rank count (io::load_fluid with the block's offset).
#include <span>
#include <type_traits>

#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/gather.hpp"

namespace bridgelb::coupling {

/// The whole lattice's FluidCells on rank 0; on the other ranks n and steps only. Collective.
template <class Real>
io::FluidCells<Real> gather_fluid_cells(const parallel::Decomposition& dec,
                                        const io::FluidCells<Real>& mine) {
    io::FluidCells<Real> all;
    all.n = dec.global();
    all.steps = mine.steps;
    auto gather = [&](const auto& v, int per_cell) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        return parallel::gather_blocks(dec, std::span<const T>(v), per_cell);
    };
    all.populations = gather(mine.populations, lbm::d3q19::Q);
    // Every rank has each optional field or none has (one case, one lattice).
    if (!mine.viscosity.empty()) all.viscosity = gather(mine.viscosity, 1);
    if (!mine.force.empty()) all.force = gather(mine.force, 3);
    if (mine.porous()) {
        all.void_fraction = gather(mine.void_fraction, 1);
        all.drag_coefficient = gather(mine.drag_coefficient, 1);
        all.porous_velocity = gather(mine.porous_velocity, 3);
    }
    return all;
}

}  // namespace bridgelb::coupling
