#pragma once
// Smoothing kernel that maps a grain onto the lattice cells around it (docs/design.md §6). Used for
// the void fraction (particle volume spread over cells), for interpolating fluid quantities
// to the grain, and for spreading the reaction force back (the reference study's Eq. 15),
// always with the same weights, so what the grains gain the fluid loses.
//
// Tensor product of the 1-D cosine ("raised cosine") kernel of Peskin (2002, Acta Numerica
// 11:479, Eq. 6.13 family) with half-width h = width/2 (lattice units, cells):
//   φ(r) = 1 + cos(π r / h)  for |r| < h, else 0,
// evaluated at cell centres (x + ½) and normalised so that the weights of one grain sum to 1
// exactly (volume and momentum are then conserved to round-off). Cells beyond a wall face
// or flagged solid get no weight; periodic axes wrap. A width ≥ the grain diameter (and ≥ 1
// cell) keeps the void fraction smooth when d ≈ dx (Deb & Tafti 2013; Sun & Xiao 2015).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace bridgelb::unresolved {

struct KernelDomain {
    int nx = 0, ny = 0, nz = 0;
    std::array<bool, 3> periodic{true, true, true};
    std::span<const std::uint8_t> solid;  ///< nx·ny·nz, x fastest; empty = no solid cells
};

struct Weight {
    std::int64_t cell;  ///< interior linear index x + nx (y + ny z)
    double w;
};

/// Appends the weights of a grain at lattice position p (cell (i,j,k) spans [i, i+1)) to
/// `out`; returns how many were appended. A grain whose kernel touches no fluid cell gets
/// weight 1 on the nearest cell.
int kernel_weights(const KernelDomain& dom, const std::array<double, 3>& p, double width,
                   std::vector<Weight>& out);

}  // namespace bridgelb::unresolved
