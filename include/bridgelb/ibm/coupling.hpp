#pragma once
// Resolved-particle coupling of one fluid step (docs/design.md §2, steps 1 and 3):
//   before_fluid(): multi-direct forcing (forcing.hpp) writes the IB force for the coming step;
//   after_fluid():  hydrodynamic force and torque on each particle,
//       F_h = −Σ_m F_m ΔV_m + (I^n − I^{n−1})/Δt,   T_h = −Σ_m r_m × F_m ΔV_m + (L^n − L^{n−1})/Δt,
//     with I, L the linear and angular momentum of the lattice fluid inside the particle
//     (solid_fraction.hpp), evaluated after each fluid step (Breugem 2012, J. Comput. Phys.
//     231:4469, Eqs. 11–12; Kempe & Fröhlich 2012, J. Comput. Phys. 231:3663; Uhlmann 2005).
// Gravity is not in F_h: the particle gets (ρ_p − ρ_f) V_p g from the caller, since the
// lattice fluid carries no hydrostatic pressure gradient.
//
// Call sequence of a resolved run (the driver's loop; lattice units inside, SI in dem::System):
//   ResolvedCoupling cp(params);
//   plan = soft_contact_plan(dt_f, m*_min, e, 10, 40);   // ibm/substepping.hpp, once: k_n for
//                                                       // dem (kn_fixed), substeps per step
//   cp.initialise(fluid, bodies);                      // enclosed momentum at t = 0
//   each fluid step:
//     cp.before_fluid(fluid, bodies);                  // IB force at X^n, U^n into the field
//     fluid.step(visc);
//     cp.after_fluid(fluid, bodies, F_h, T_h);         // loads of this step
//     external load of grain p = F_h + (ρ_p − ρ_f) V_p g (SI via the converter), held fixed;
//     repeat plan.substeps times:                      // soft contacts last ≥ 10 fluid steps
//         add lubrication_force() (ibm/lubrication.hpp) for pairs/walls with gap < h_c, from
//         the substep's gap and approach speed (ibm/lubrication_loads.hpp; the coupled
//         driver does this, coupling.lubrication);
//         dem.advance(1, plan.dem_dt);
//     bodies ← dem positions, velocities, spins.
// A fixed-load substep loop is what Costa et al. (2015) do; the virtual-mass term of
// ibm/motion.hpp belongs to the driver's particle update when ρ_p/ρ_f is small.
//
// Momentum bookkeeping: the fluid gains Σ F_m ΔV_m per step exactly, the particle loses it and
// gains ΔI, so P_fluid − Σ I + Σ m_p U_p is conserved to round-off (validation
// momentum-balance).
#include <span>
#include <vector>

#include "bridgelb/ibm/forcing.hpp"
#include "bridgelb/ibm/solid_fraction.hpp"
#include "bridgelb/ibm/substepping.hpp"

namespace bridgelb::ibm {

class ResolvedCoupling {
public:
    explicit ResolvedCoupling(ForcingParams p = {}) : forcing_(p) {}
    /// On a block of a decomposed lattice (forcing.hpp): the forcing's and the enclosed
    /// momentum's frame; every call below is then collective.
    void set_frame(BlockFrame f) { forcing_.set_frame(std::move(f)); }
    MultiDirectForcing& forcing() { return forcing_; }
    const MultiDirectForcing& forcing() const { return forcing_; }

    /// Stores the enclosed-fluid momentum of the bodies at their present positions (call once
    /// before the first step, and whenever bodies are added or removed).
    template <class Real>
    void initialise(const lbm::Fluid<Real>& fl, std::span<const Body> bodies);

    template <class Real>
    void before_fluid(lbm::Fluid<Real>& fl, std::span<const Body> bodies) {
        forcing_.apply(fl, bodies);
    }

    /// After fl.step(): hydrodynamic loads per body (lattice units, Δt = 1), bodies still at
    /// the positions given to before_fluid(). `internal = false` drops the enclosed-fluid term
    /// (fixed bodies in steady flow, Uhlmann's original scheme).
    template <class Real>
    void after_fluid(const lbm::Fluid<Real>& fl, std::span<const Body> bodies, std::span<V3> force,
                     std::span<V3> torque, bool internal = true);

    const std::vector<V3>& enclosed_momentum() const { return lin_prev_; }
    const std::vector<V3>& enclosed_angular_momentum() const { return ang_prev_; }
    /// Puts back the enclosed momenta of a checkpoint (after initialise() with the same bodies).
    void restore_enclosed(std::vector<V3> lin, std::vector<V3> ang) {
        lin_prev_ = std::move(lin), ang_prev_ = std::move(ang);
    }

private:
  /// Enclosed linear and angular momentum of every body (completed over the blocks).
  template <class Real>
  void enclosed(const lbm::Fluid<Real>& fl, std::span<const Body> bodies, std::vector<V3>& lin,
                std::vector<V3>& ang) const;

  MultiDirectForcing forcing_;
  std::vector<V3> lin_prev_, ang_prev_, lin_now_, ang_now_;
};

}  // namespace bridgelb::ibm
