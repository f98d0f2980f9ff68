#pragma once
// One coupled step of the unresolved mode (docs/design.md §2, "one time step of the coupled run"):
// coupling.before_fluid → porous fluid step → coupling.after_fluid → dem.advance(n_sub) with
// the hydrodynamic loads held fixed. The DEM lives in SI, the fluid in lattice units; this is
// the one place that converts between them for the unresolved mode (through units::Converter).
//
// Hydrostatics: the lattice pressure carries only the dynamic part. The caller sets the mean
// pressure gradient ∇P̄ (SI, e.g. ρ_f g for a grain settling in a large box, or the mixture
// weight ρ_mix g in a periodic suspension, or the driving gradient of a bed); the fluid then
// gets −∇P̄ + ρ_f ε g, every grain −V_p ∇P̄ within its pressure-gradient force and m g from
// the DEM.
#include <array>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/units/converter.hpp"
#include "bridgelb/unresolved/coupling.hpp"

namespace bridgelb::unresolved {

class CfdDem {
public:
    /// origin: SI position of the lattice corner (cell (0,0,0) spans [origin, origin + dx)).
    CfdDem(lbm::Fluid<double>& fluid, dem::System& dem, const units::Converter& conv, CouplingOptions opt,
           const Vec3& origin, int dem_substeps);

    void set_mean_pressure_gradient(const Vec3& grad_p_si);  ///< Pa/m
    const Vec3& mean_pressure_gradient() const { return gradp_; }
    /// One fluid step and dem_substeps DEM steps (dt = converter dt).
    void step();
    /// Wraps grain positions into the box along the fluid's periodic axes.
    void wrap_periodic();

    Coupling& coupling() { return cpl_; }
    const std::vector<Vec3>& hydro_force_si() const { return fhyd_; }
    /// Fluid momentum Σ ρ_f ε u dV (SI, kg m/s), from the populations.
    Vec3 fluid_momentum() const;
    /// Grain momentum Σ m v (SI).
    Vec3 grain_momentum() const;
    /// Lattice position of an SI point.
    Vec3 to_lattice(const Vec3& x) const { return (x - origin_) / conv_.dx(); }

private:
    lbm::Fluid<double>& fl_;
    dem::System& dem_;
    const units::Converter& conv_;
    Coupling cpl_;
    Vec3 origin_;
    int nsub_;
    Vec3 gradp_ = Vec3::Zero(), force_eps_ = Vec3::Zero();
    std::vector<Vec3> xl_, vl_, other_, flat_, fhyd_, vprev_;
    bool have_prev_ = false;  // vprev_ and fhyd_ hold the previous step (same particle set)
    std::vector<double> dl_, ml_;
    std::vector<std::uint8_t> fixed_;
};

}  // namespace bridgelb::unresolved
