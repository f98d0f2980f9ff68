#pragma once
// Driver of the coupled modes (simulation.mode = "resolved" | "unresolved"): mud and grains in
// the case's geometry. Per fluid step (docs/design.md §2):
//   coupler.before_fluid → fluid step (viscosity policy) → hydrodynamic loads →
//   DEM substeps with the loads, buoyancy and virtual mass held fixed →
//   grains through an open face removed (counted per face) → grains injected at the inlet,
//   moving with the fluid → monitors (loss rate, Q/Q0, grains per region, bridge) → output.
// Output: fluid VTI + particle VTP series (one .pvd), loss-rate CSV, JSON summary, a progress
// line, and a one-line verdict ("bridge at t = … s, … mm from the mouth; loss rate down by …%").
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "bridgelb/app/run_options.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/core/vec3.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/study/monitors.hpp"

namespace bridgelb::app {

/// The first bridge (study/bridges.hpp: a contact cluster of grains touching both fracture faces).
struct BridgeRecord {
    bool formed = false;
    double time = 0;         ///< s, first detection
    double distance = 0;     ///< m, from the fracture mouth into the fracture
    std::size_t grains = 0;  ///< grains in the bridging cluster
    double q_over_q0 = 1;    ///< at detection
};

/// Everything the coupled loop evolves besides the fluid populations and the DEM particles,
/// in one place so that a checkpoint can save and restore it.
struct CoupledState {
    long long step = 0;
    double time = 0;                       ///< s
    std::vector<dem::Injector> injectors;  ///< one per inlet: the injection RNG and its debt
    std::array<long long, 6> left{};       ///< grains removed through each domain face
    long long injected = 0;
    double q0 = 0;               ///< reference loss rate (clean mud), m³/s
    bool q0_fixed = false;       ///< q0 frozen when the first grain entered the fracture
    double q_loss = 0;           ///< latest loss rate, m³/s
    double cumulative_loss = 0;  ///< ∫ Q_loss dt, m³
    long long clamped_low = 0, clamped_high = 0;
    /// Virtual-mass memory per grain id: U^n − U^{n−1}, ω^n − ω^{n−1} (m/s, 1/s).
    coupling::VirtualMassMemory dv_prev;
    BridgeRecord bridge;
    std::optional<study::LossMonitor> loss;  ///< the study's loss monitor (its rows are the CSV)
};

int run_coupled_case(const config::Case& c, const coupling::LatticeSetup& s,
                     const units::Converter& conv, const RunOptions& opt);
/// `bridgelb check` of a coupled case: every refusal of the run, without stepping.
int check_coupled_case(const config::Case& c, const coupling::LatticeSetup& s,
                       const units::Converter& conv);

}  // namespace bridgelb::app
