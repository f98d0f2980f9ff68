#pragma once
// Stream–collide kernel of the volume-averaged (porous) lattice Boltzmann equation of
// Guo & Zhao (2002), "Lattice Boltzmann model for incompressible flows through porous media",
// Phys. Rev. E 66:036304, BGK form, on the D3Q19 set of lbm/d3q19.hpp and the padded layout of
// lbm/grid.hpp. With the superficial velocity U = ε u and the void fraction ε per cell:
//   f^eq_i = w_i ρ [1 + 3 c_i·U + 9/2 (c_i·U)²/ε − 3/2 U²/ε]            (their Eq. 13)
//   S_i    = w_i (1 − ω/2) [3 c_i·F + 9 (c_i·U)(c_i·F)/ε − 3 U·F/ε]      (their Eq. 14)
//   ρ U    = Σ c_i f_i + F/2,
// which recovers ∂(ρU)/∂t + ∇·(ρUU/ε) = −∇p + ∇·(ρν(∇U + ∇Uᵀ)) + F with p = c_s² ρ, i.e.
// the reference study's Eq. (14) (p its pressure, F = −F_pf + body forces), and ∇·U = 0 for
// Eq. (13) when ∂ε/∂t is small (docs/theory/unresolved.md).
//
// The grain drag enters implicitly (as Guo & Zhao treat their Darcy term): the force per cell
// is F = F_e + M − K U/ε, with K = Σ_i W_ic β'_i and M = Σ_i W_ic β'_i ṽ_i (coupling.hpp), so
//   U = (Σ c_i f_i + (F_e + M)/2) / (ρ + K/(2ε)),
// which stays stable however large K is (small grains, dense beds). The kernel writes the U
// and ρ it used, so the coupling can hand the grains exactly the opposite of what the fluid got.
#include <cstdint>

#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/lbm/grid.hpp"

namespace bridgelb::unresolved {

/// Plain data of one porous step. Arrays marked "lin" are per interior cell (x fastest);
/// populations are q·cells + grid.index(x, y, z).
struct PorousStepData {
    lbm::Grid grid;
    const double* src = nullptr;        ///< post-collision populations (ghost/solid slots filled)
    double* dst = nullptr;
    const std::uint8_t* solid = nullptr;///< lin, 1 = solid (skipped)
    const double* eps = nullptr;        ///< lin void fraction
    const double* K = nullptr;          ///< lin implicit drag coefficient density, or null
    const double* M = nullptr;          ///< 3·lin, or null
    const double* Fe = nullptr;         ///< 3·lin explicit force density, or null
    const double* omega = nullptr;      ///< lin per-cell ω, or null (then omega0)
    double omega0 = 1.0;
    double body[3] = {0, 0, 0};         ///< uniform force density
    double body_eps[3] = {0, 0, 0};     ///< force density multiplied by ε (ρ ε g)
    double* rho_out = nullptr;          ///< lin
    double* u_out = nullptr;            ///< 3·lin superficial U
    double* force_out = nullptr;        ///< 3·lin total F applied, or null
};

void porous_stream_collide(const PorousStepData& s);

/// Equilibrium of the porous model (used for initialisation).
inline double porous_feq(int q, double rho, const double U[3], double eps) {
    using namespace lbm::d3q19;
    const double cu = cx[q] * U[0] + cy[q] * U[1] + cz[q] * U[2];
    const double uu = U[0] * U[0] + U[1] * U[1] + U[2] * U[2];
    return w[q] * rho * (1.0 + 3.0 * cu + (4.5 * cu * cu - 1.5 * uu) / eps);
}

}  // namespace bridgelb::unresolved
