#pragma once
// Driver of `simulation.mode = "fluid"`: the lattice-Boltzmann fluid alone in the case's
// geometry, with VTK frames, a CSV of face fluxes and a JSON summary.
#include "bridgelb/app/run_options.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/coupling/setup.hpp"

namespace bridgelb::app {
int run_fluid_case(const config::Case& c, const coupling::LatticeSetup& s,
                   const units::Converter& conv, const RunOptions& opt);
}
