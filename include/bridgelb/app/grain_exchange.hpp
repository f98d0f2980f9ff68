#pragma once
// The grains that leave and enter the coupled run after each fluid step (run_coupled.hpp):
// removal at the domain faces (a grain leaves once it touches an open face moving outwards, or
// is beyond the box; counted per face in CoupledState::left, its virtual-mass memory
// forgotten) and injection at the inlets (CoupledState::injectors), with the rate following the
// mean normal fluid velocity at the inlet (coupling.inject_rate = "fluid") and the new grains
// moving with the fluid (coupling.inlet_velocity = "fluid") when the case says so. Along the
// periodic axes of coupling.periodic_grains the grains re-enter at the opposite face instead.
#include <vector>

#include "bridgelb/app/coupled_setup.hpp"
#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/dem/system.hpp"

namespace bridgelb::app {

class GrainExchange {
  public:
    /// The references outlive the exchange; st.injectors already holds the run's injectors.
    GrainExchange(const config::Case& c, const CoupledSetup& p, double dx, CoupledState& st);
    /// Wraps the grains along the periodic axes, removes those that leave; true when any left.
    bool remove_leaving(dem::System& dem);
    /// Injects at every inlet; true when any grain was added.
    bool inject(dem::System& dem, const coupling::Coupler& coupler);

  private:
    const CoupledSetup& p_;
    CoupledState& st_;
    double dx_;
    bool inlet_fluid_, rate_follows_fluid_;
    std::vector<std::vector<Vec3>>
        inlet_points_;  // per injector, for coupling.inject_rate = "fluid"
};

}  // namespace bridgelb::app
