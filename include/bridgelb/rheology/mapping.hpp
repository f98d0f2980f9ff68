#pragma once
// From an SI law to the kernel's lattice policy: the viscosity range the mud shows over the
// shear rates it must resolve, mapped onto the relaxation time tau = 1/2 + 3 nu dt/dx², and a
// refusal (InputError) when that range does not fit the stable window [tau_min, tau_max]
// at the chosen dx and dt. The viscosity clamp [nu_min, nu_max] defaults to the same
// window, so a cell is clamped only outside the range the user asked to resolve.
//
// Why the window: TRT/BGK lose accuracy and stability as tau -> 1/2 (Krüger et al. 2017,
// §4.5 / §10.7: tau ≳ 0.51 in practice for shear flows), and at large tau the
// non-equilibrium part grows and the diffusive scaling error (∝ (tau − 1/2)²) with it;
// OpenLB's power-law example keeps tau in [0.509, 10].
#include <optional>
#include <string>

#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/rheology/law.hpp"

namespace bridgelb::rheology {

struct ShearRange {
    double lo = 5.11;   ///< [1/s] default: a six-speed viscometer's range, 3 rpm ...
    double hi = 1022;   ///< [1/s] ... 600 rpm
};

struct ClampSettings {
    double tau_min = 0.51;  ///< lattice relaxation time window, lower
    double tau_max = 5.0;   ///< upper
    std::optional<double> nu_min_si;  ///< [m²/s] overrides the clamp from tau_min
    std::optional<double> nu_max_si;  ///< [m²/s] overrides the clamp from tau_max
    double shear_rate_floor_si = 1e-3;  ///< [1/s]
};

struct LatticeMap {
    LatticePolicy policy;           ///< what the kernel gets
    Law lattice_law;                ///< the law in lattice units
    ShearRange range;               ///< [1/s] checked range
    double nu_lo_si = 0, nu_hi_si = 0;  ///< [m²/s] kinematic viscosity over the range
    double tau_lo = 0, tau_hi = 0;  ///< tau over the range
    double nu_min = 0, nu_max = 0;  ///< clamp, lattice
    double tau_clamp_min = 0, tau_clamp_max = 0;
    double shear_rate_floor = 0;    ///< lattice
    double dx = 0, dt = 0, rho = 0;
};

/// Maps `law` (SI) at density rho [kg/m³], spacing dx [m], step dt [s]. Throws InputError
/// when the viscosity over `range` falls outside [tau_min, tau_max], naming the shear-rate
/// sub-range that does and the knob to turn (dt, the range, or the window).
LatticeMap map_to_lattice(const Law& law, double rho, double dx, double dt, const ShearRange& range = {},
                          const ClampSettings& clamp = {});

/// Lines for `bridgelb check`: law, range, tau range, clamp.
std::string format(const LatticeMap& m);
nlohmann::json to_json(const LatticeMap& m);

}  // namespace bridgelb::rheology
