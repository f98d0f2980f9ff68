#pragma once
// Plane averages of a cell field over the fracture's cross-section, for the study's pressure
// drop across the fracture (mouth minus outlet; docs/theory/study.md §5). Plain arrays in SI:
// the driver converts the lattice density to pressure first.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/study/slot_frame.hpp"

namespace bridgelb::study {

/// A cell-centred scalar on the lattice box: cell (x, y, z) has centre
/// origin + (x + ½, y + ½, z + ½) dx and sits at index x + nx (y + ny z), as
/// lbm::Fluid::fill_density / fill_flags lay them out. Cells with flag ≠ 0 (lbm::kSolid) are
/// left out; an empty `flags` takes every cell. On MPI ranks the field is one rank's block of
/// the lattice: `first` is the global index of its cell (0, 0, 0) and `lattice` the whole
/// lattice's cells per axis ({0, 0, 0}: the field is the whole lattice).
struct CellField {
    Vec3 origin{0, 0, 0};  ///< lower corner of cell (0, 0, 0) (m)
    double dx = 0;         ///< m
    int nx = 0, ny = 0, nz = 0;
    std::span<const double> value;
    std::span<const std::uint8_t> flags;
    std::array<int, 3> first{0, 0, 0};
    std::array<int, 3> lattice{0, 0, 0};
};

/// One cell of a plane: its index in the whole lattice (x fastest) and its value.
struct PlaneCell {
    std::int64_t at = 0;
    double value = 0;
};

/// The fluid cells of the slot's cross-section at `depth` that lie in `field`: centres with
/// depth − dx/2 ≤ s < depth + dx/2, |offset| < aperture_at(s)/2, |lateral| ≤ width/2, in the
/// lattice's order. InputError on array sizes that do not match nx·ny·nz.
std::vector<PlaneCell> slot_plane_cells(const SlotFrame& f, double depth, const CellField& field);

/// Mean of the cells' values summed in the lattice's order (by PlaneCell::at), so that the
/// cells of a plane gathered from the blocks of any rank grid give the whole lattice's bits.
/// NaN for no cells.
double mean_in_lattice_order(std::vector<PlaneCell> cells);

/// Mean of the field over the fluid cells of the slot's cross-section at `depth`
/// (slot_plane_cells). NaN when no cell qualifies (the plane misses the lattice or the slot is
/// under-resolved).
double slot_plane_mean(const SlotFrame& f, double depth, const CellField& field);

/// Pressure drop across the fracture: the plane mean at depth dx/2 (the first cell layer past
/// the mouth) minus the plane mean at depth L − dx/2 (the last layer before the outlet).
double fracture_pressure_drop(const SlotFrame& f, const CellField& pressure);

}  // namespace bridgelb::study
