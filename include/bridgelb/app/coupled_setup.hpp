#pragma once
// What the coupled loop (run_coupled.hpp) derives from a case before its first step: the DEM
// with its walls, insertion and injectors, the face types, the loss face, the fracture as the
// study sees it, the grain size range and the DEM substeps. prepare_coupled applies every
// refusal of a coupled case (an InputError naming the key); `bridgelb check` runs it too.
#include <array>
#include <string>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/vec3.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/dem/setup.hpp"
#include "bridgelb/geometry/sdf.hpp"
#include "bridgelb/study/slot_frame.hpp"
#include "bridgelb/units/converter.hpp"

namespace bridgelb::app {

struct CoupledSetup {
    dem::CaseSetup dem;
    double d_min = 0, d_max = 0;
    std::array<std::string, 6> face_type;
    int loss_face = 3;  ///< face index (0 x_min … 5 x_max); −1: none (coupling.loss_face = "none")
    int substeps = 1;
    std::array<bool, 3> wrap{};  ///< axes along which grains re-enter (coupling.periodic_grains)
    Vec3 box_lo, box_hi;         ///< lattice box, m
    double y_mouth = 0;          ///< y of the fracture mouth (m)
    double aperture = 0;
    double pipe_radius = 0;     ///< wellbore radius (m); 0 for the other shapes
    bool has_fracture = false;  ///< wellbore and slot shapes
    geometry::ShapePtr
        walls;               ///< the grains' wall surface: the scene opened through the open faces
    study::SlotFrame frame;  ///< the fracture as the study monitors see it
    /// Is a grain centre in the fracture (past the wellbore wall)?
    bool in_fracture(const Vec3& x) const {
        if (!has_fracture) return false;
        if (pipe_radius > 0) return x.y() * x.y() + x.z() * x.z() >= pipe_radius * pipe_radius;
        return true;
    }
    /// Signed distance to the walls the grains see: the scene's surface and the domain-box
    /// planes of wall faces (< 0 in the open).
    double wall_distance(const Vec3& x) const;
    /// Outward volume flux through the loss face (m³/s); 0 without one.
    double loss_rate(const coupling::Coupler& coupler) const;
    /// "x_min" … "z_max", or "none".
    std::string loss_face_name() const;
    /// What the coupler of this run is built from (refers to this set-up: keep it alive).
    coupling::CouplerInput coupler_input(const config::Case& c, const coupling::LatticeSetup& s,
                                         const units::Converter& conv);
};

CoupledSetup prepare_coupled(const config::Case& c, const coupling::LatticeSetup& s,
                             const units::Converter& conv);

/// A face the grains and the mud pass through ("pressure", "velocity").
bool open_face(const std::string& type);
/// Metres as millimetres, 3 significant digits (messages).
std::string mm(double m);

}  // namespace bridgelb::app
