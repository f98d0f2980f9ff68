#pragma once
// Ghost planes, one cell wide, of per-cell fields across the faces of a rank's block: what a
// central difference along an axis reads beyond the block (the unresolved coupling's ∇ρ and
// ∇²U at the kernel cells, unresolved/coupling.hpp). Face neighbours only (the stencil has no
// diagonal), periodic seams split between ranks included; a face that is no halo face
// (parallel::Decomposition::halo_face) gets none. Non-blocking point-to-point messages.
#include <array>
#include <span>
#include <vector>

#include "bridgelb/parallel/decomposition.hpp"

namespace bridgelb::parallel {

class FieldHalo {
  public:
    FieldHalo(const Decomposition& d, int rank);
    /// Whether a neighbour block lies behind face f (lbm::Face order: x_lo, x_hi, y_lo, ...).
    bool has(int face) const { return peer_[std::size_t(face)] >= 0; }
    /// The neighbour's cell plane behind face f, per_cell values per cell, cells of the plane
    /// in the order of the two other axes (the lower one fastest). `values` is this block's
    /// cells × per_cell (x fastest); faces without a neighbour come back empty. Collective
    /// between neighbours.
    std::array<std::vector<double>, 6> exchange(std::span<const double> values, int per_cell) const;
    /// Cells of face f's plane.
    std::size_t plane_cells(int face) const;

  private:
    Block block_;
    std::array<int, 6> peer_{-1, -1, -1, -1, -1, -1};
};

}  // namespace bridgelb::parallel
