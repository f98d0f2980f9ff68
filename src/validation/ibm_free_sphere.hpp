#pragma once
// One resolved sphere moving freely under the fluid's load plus a constant extra force (its
// buoyancy-reduced weight): the coupled step shared by the settling-sphere, light-sphere and
// density-ratio-stability cases (the order of ibm/coupling.hpp: forcing at the sphere's present
// state, fluid step, loads, rigid-body update with the virtual mass of ibm/motion.hpp).
#include <span>

#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/motion.hpp"
#include "bridgelb/ibm/vec.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace bridgelb::validation {

/// A closed box of fluid at rest (walls on all six faces), TRT with Λ = 3/16: the vessel of the
/// free-sphere cases.
inline lbm::Fluid<> closed_box_fluid(int nx, int ny, int nz, double nu) {
    lbm::Fluid<> fl(nx, ny, nz);
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    for (int f = 0; f < 6; ++f) fl.set_face(lbm::Face(f), lbm::FaceCondition::wall());
    fl.initialise(1.0, {0, 0, 0});
    return fl;
}

class FreeSphere {
public:
    FreeSphere(lbm::Fluid<>& fluid, ibm::Sphere& sphere, const ibm::V3& extra_force)
        : fl_(fluid), s_(sphere), extra_(extra_force) {
        sync();
        cp_.initialise(fl_, bodies());
    }
    void step() {
        sync();
        cp_.before_fluid(fl_, bodies());
        fl_.step();
        cp_.after_fluid(fl_, bodies(), std::span<ibm::V3>(&force_, 1), std::span<ibm::V3>(&torque_, 1));
        using ibm::operator+;  // V3 is a std::array: no argument-dependent lookup
        ibm::advance(s_, force_ + extra_, torque_);
    }
    const ibm::V3& hydrodynamic_force() const { return force_; }
    const ibm::ResolvedCoupling& coupling() const { return cp_; }

private:
    void sync() { body_ = {s_.x, s_.v, s_.w, s_.radius}; }
    std::span<const ibm::Body> bodies() const { return {&body_, 1}; }
    lbm::Fluid<>& fl_;
    ibm::Sphere& s_;
    ibm::V3 extra_, force_{}, torque_{};
    ibm::ResolvedCoupling cp_;
    ibm::Body body_{};
};

}  // namespace bridgelb::validation
