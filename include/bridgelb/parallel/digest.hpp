#pragma once
// An order-free digest of a fluid's state (and of the grains, grains_digest): Σ over fluid cells
// and directions of a 64-bit mix of (global cell index, direction, the bits of f*_q), modulo 2⁶⁴.
// Each rank sums its block; the ranks' sums add up (parallel::sum_wrapping) to the digest one rank
// computes for the whole lattice, whatever the decomposition, so equal digests say that the
// populations of two runs are equal bit for bit (up to a 2⁻⁶⁴ chance), without gathering them.
#include <array>
#include <cstdint>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/lbm/thermal.hpp"
#include "bridgelb/parallel/decomposition.hpp"

namespace bridgelb::parallel {

/// This block's part of the digest; `global` is the whole lattice's size. FP32 storage: the
/// bits of the stored floats (Real = double or float).
template <class Real>
std::uint64_t populations_digest(const lbm::Fluid<Real>& fl, const Block& block,
                                 const std::array<int, 3>& global);
/// The same digest of the temperature's D3Q7 populations (over its fluid cells).
std::uint64_t populations_digest(const lbm::Thermal& th, const Block& block,
                                 const std::array<int, 3>& global);

/// The same kind of digest of a DEM system's grains: Σ over the owned grains of a mix of (id,
/// the bits of x, v and ω); the ranks' parts add up to the one-rank digest.
std::uint64_t grains_digest(const dem::System& s);

}  // namespace bridgelb::parallel
