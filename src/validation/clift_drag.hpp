#pragma once
// The standard drag curve of a rigid sphere, Clift, Grace & Weber (1978), "Bubbles, Drops and
// Particles", Table 5.2, the two branches below Re = 260 — the reference of the sphere-drag,
// settling, rising and density-stability validations.
#include <cmath>

namespace bridgelb::validation {

inline double cd_clift(double re) {
    if (re <= 20) return 24 / re * (1 + 0.1315 * std::pow(re, 0.82 - 0.05 * std::log10(re)));
    return 24 / re * (1 + 0.1935 * std::pow(re, 0.6305));
}

}  // namespace bridgelb::validation
