#pragma once
// Builds the lattice-Boltzmann fluid of a case: voxelised scene, collision, faces in lattice
// units, body force. Shared by every mode that has a fluid.
#include <array>
#include <memory>
#include <string>

#include "bridgelb/app/setup.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace bridgelb::app {

struct FluidSetup {
    std::unique_ptr<lbm::Fluid<double>> fluid;
    std::array<std::string, 6> face_type;  ///< as in the case: wall/periodic/velocity/pressure
};

FluidSetup make_fluid(const config::Case& c, const LatticeSetup& s, const units::Converter& conv);

inline constexpr const char* kFaceNames[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

}  // namespace bridgelb::app
