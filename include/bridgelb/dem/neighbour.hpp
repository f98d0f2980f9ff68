#pragma once
// Pair search for polydisperse spheres: hierarchical cell lists (Ogarko & Luding 2012,
// Comput. Phys. Commun. 183:931). Particles are sorted into size levels whose radii differ by
// at most a factor 2; each level has its own grid with cells of 2 R_max(level) + skin. A
// particle looks for partners in its own level and in every coarser level, in the few cells
// its own reach covers, so a 13:1 size ratio costs no more than a monodisperse packing.
// Output is deterministic (by particle, then level, then cell, then index) for any thread
// count.
#include <vector>

#include "bridgelb/core/vec3.hpp"

namespace bridgelb::dem {

/// All pairs (i, j) with |x_i − x_j| < r_i + r_j + skin, each once. `pi`/`pj` are replaced.
void find_pairs(const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                std::vector<int>& pi, std::vector<int>& pj);

}  // namespace bridgelb::dem
