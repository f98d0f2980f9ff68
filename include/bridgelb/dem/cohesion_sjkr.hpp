#pragma once
// Cohesion law `sjkr`: simplified Johnson–Kendall–Roberts cohesion (Johnson et al. 1971;
// the reference study's Eqs. (5)–(6); LIGGGHTS `cohesion_model_sjkr.h`):
//   F_c = k A (attractive), k the cohesion energy density (J/m³), A the overlap-circle area
//   A = −π (l−r_i−r_j)(l+r_i−r_j)(l−r_i+r_j)(l+r_i+r_j)/(4 l²),  l the centre distance
//   (the minus makes A > 0 in contact, where l < r_i + r_j; Eq. 6 as printed drops it);
//   at a wall A = π (R² − l²), l the centre–wall distance.
// It acts only while the spheres overlap. `none` gives no cohesion.
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

/// Overlap-circle area of two spheres at centre distance l (Eq. 6).
inline double sjkr_area_pair(double l, double ri, double rj) {
    return -M_PI * (l - ri - rj) * (l + ri - rj) * (l - ri + rj) * (l + ri + rj) / (4.0 * l * l);
}
/// Overlap-circle area of a sphere whose centre is l from a plane wall.
inline double sjkr_area_wall(double l, double ri) { return M_PI * (ri * ri - l * l); }

struct CohesionNone {
    static constexpr const char* name = "none";
    static constexpr const char* summary = "no cohesion";
    static double eval(const ContactGeom&, const PairCoeffs&) { return 0.0; }
};

struct CohesionSjkr {
    static constexpr const char* name = "sjkr";
    static constexpr const char* summary = "simplified JKR, F = k A (Eqs. 5-6)";
    /// Normal force (N) along n; negative = attraction.
    static double eval(const ContactGeom& g, const PairCoeffs& c) {
        const double a = g.rj > 0 ? sjkr_area_pair(g.dist, g.ri, g.rj) : sjkr_area_wall(g.dist, g.ri);
        return -c.k_coh * a;
    }
};

}  // namespace bridgelb::dem
