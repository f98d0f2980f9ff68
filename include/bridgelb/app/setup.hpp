#pragma once
// Transitional: the case → lattice set-up moved to the coupling layer (coupling/setup.hpp).
// Kept only for code that still names it app::… (tests/unit/test_rheology_laws.cpp); new code
// includes bridgelb/coupling/setup.hpp.
#include "bridgelb/coupling/setup.hpp"

namespace bridgelb::app {
using coupling::describe;
using coupling::lattice_setup;
using coupling::LatticeSetup;
using coupling::mud_on_lattice;
}  // namespace bridgelb::app
