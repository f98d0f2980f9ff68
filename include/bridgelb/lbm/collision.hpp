#pragma once
// Collision operators: BGK (Bhatnagar, Gross & Krook 1954; Qian et al. 1992) and the
// two-relaxation-time operator TRT (Ginzburg, Verhaeghe & d'Humières 2008, "Two-relaxation-
// time lattice Boltzmann scheme", Commun. Comput. Phys. 3:427), with the body-force term of
// Guo, Zheng & Shi (2002), Phys. Rev. E 65:046308, split into its even and odd parts.
//
// TRT relaxes the even part f⁺ᵢ = (fᵢ + f_īᵢ)/2 with ω⁺ (which sets ν = c_s²(1/ω⁺ − 1/2)) and
// the odd part f⁻ᵢ with ω⁻, tied by the "magic" parameter
//     Λ = (1/ω⁺ − 1/2)(1/ω⁻ − 1/2).
// Λ = 3/16 puts the halfway bounce-back wall exactly midway between nodes for Poiseuille flow
// (the profile is exact); Λ = 1/4 gives the most stable choice. BGK is TRT with ω⁻ = ω⁺.
#include <cmath>

namespace bridgelb::lbm {

enum class CollisionKind { bgk, trt };

/// Relaxation parameters of one collision, all in lattice units.
struct Relaxation {
    double omega_plus = 1.0;   ///< even rate, 1/τ
    double omega_minus = 1.0;  ///< odd rate
};

/// τ⁺ from the lattice kinematic viscosity: ν = c_s² (τ − 1/2).
inline double tau_from_nu(double nu) { return 3.0 * nu + 0.5; }
inline double nu_from_omega(double omega) { return (1.0 / omega - 0.5) / 3.0; }

/// ω⁻ for TRT from ω⁺ and Λ; for BGK ω⁻ = ω⁺.
inline double omega_minus(CollisionKind kind, double omega_plus, double magic) {
    if (kind == CollisionKind::bgk) return omega_plus;
    const double tp = 1.0 / omega_plus - 0.5;
    return 1.0 / (magic / tp + 0.5);
}

inline Relaxation relaxation(CollisionKind kind, double nu, double magic) {
    Relaxation r;
    r.omega_plus = 1.0 / tau_from_nu(nu);
    r.omega_minus = omega_minus(kind, r.omega_plus, magic);
    return r;
}

}  // namespace bridgelb::lbm
