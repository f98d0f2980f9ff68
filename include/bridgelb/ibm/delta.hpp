#pragma once
// Regularised (discrete) delta functions of the immersed boundary method, 1-D factors of the
// tensor-product kernel δ(x) = φ(x) φ(y) φ(z) in lattice units (dx = 1).
//  - roma3: Roma, Peskin & Berger (1999), J. Comput. Phys. 153:509, Eq. 22 — 3-point support,
//    the default (as in Uhlmann 2005 and Breugem 2012):
//      φ(r) = (1 + √(1 − 3r²))/3                 for |r| ≤ ½,
//      φ(r) = (5 − 3|r| − √(1 − 3(1 − |r|)²))/6  for ½ ≤ |r| ≤ 3/2, 0 beyond.
//  - peskin4: Peskin (2002), Acta Numerica 11:479, Eq. 6.27 — 4-point support:
//      φ(r) = (3 − 2|r| + √(1 + 4|r| − 4r²))/8   for |r| ≤ 1,
//      φ(r) = (5 − 2|r| − √(−7 + 12|r| − 4r²))/8 for 1 ≤ |r| ≤ 2, 0 beyond.
// Both satisfy Σ_j φ(x − j) = 1 and Σ_j (x − j) φ(x − j) = 0 for every x (unit tests).
#include <cmath>
#include <string>

namespace bridgelb::ibm {

enum class DeltaKernel { roma3, peskin4 };

inline double roma3(double r) {
    r = std::abs(r);
    if (r <= 0.5) return (1.0 + std::sqrt(1.0 - 3.0 * r * r)) / 3.0;
    if (r <= 1.5) {
        const double s = 1.0 - r;
        return (5.0 - 3.0 * r - std::sqrt(std::max(0.0, 1.0 - 3.0 * s * s))) / 6.0;
    }
    return 0.0;
}

inline double peskin4(double r) {
    r = std::abs(r);
    if (r <= 1.0) return (3.0 - 2.0 * r + std::sqrt(1.0 + 4.0 * r - 4.0 * r * r)) / 8.0;
    if (r <= 2.0) return (5.0 - 2.0 * r - std::sqrt(std::max(0.0, -7.0 + 12.0 * r - 4.0 * r * r))) / 8.0;
    return 0.0;
}

inline double delta1d(DeltaKernel k, double r) { return k == DeltaKernel::roma3 ? roma3(r) : peskin4(r); }

/// Cells per axis in the stencil (3 or 4).
inline int stencil_width(DeltaKernel k) { return k == DeltaKernel::roma3 ? 3 : 4; }

/// First stencil cell along an axis for a marker at coordinate x (cell centres at integers).
inline int stencil_start(DeltaKernel k, double x) {
    return k == DeltaKernel::roma3 ? int(std::lround(x)) - 1 : int(std::floor(x)) - 1;
}

/// "roma3" / "peskin4"; throws InputError otherwise.
DeltaKernel delta_kernel_from_name(const std::string& name);
inline const char* delta_kernel_name(DeltaKernel k) { return k == DeltaKernel::roma3 ? "roma3" : "peskin4"; }

}  // namespace bridgelb::ibm
