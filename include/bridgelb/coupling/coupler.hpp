#pragma once
// The fluid–grain coupling of one fluid step, as the coupled loop (app/run_coupled.hpp) sees it.
// Two kinds register themselves with BRIDGELB_COUPLER: "resolved" (immersed boundary,
// coupler_resolved.cpp) and "unresolved" (drag-based CFD-DEM, coupler_unresolved.cpp).
//
// Per fluid step of Δt = converter dt the loop calls
//   before_fluid(dem)            coupling forces for the coming step from the grains' state;
//   fluid_step()                 one lattice-Boltzmann step of the coupler's own fluid;
//   after_fluid(dem, F, T)       hydrodynamic force and torque on every grain (grains still
//                                where before_fluid saw them);
//   grain_loads(dem, F, T, …)    the loads the DEM holds fixed over the step (what the mode adds
//                                to F, T: buoyancy, virtual mass);
// then advances the DEM over Δt in its substeps, asking add_substep_loads before each one when
// has_substep_loads() (the resolved lubrication), removes grains at outlets, inserts new ones,
// and calls grains_changed(dem) whenever the particle set changed (indices follow the DEM's
// insertion order). Nothing in the loop depends on which kind it drives.
//
// Everything that crosses this interface is SI (m, s, kg, N); lattice units stay inside the
// coupler (architecture.md: "lattice units stay inside lbm/, the rheology policies and the
// coupling"). A coupler owns its fluid (an lbm::Fluid; the unresolved kind switches on its
// porous formulation) because the two kinds step it differently.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/vec3.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/io/hdf5.hpp"
#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/units/converter.hpp"

namespace bridgelb::coupling {

/// Signed distance (m) of a point to the walls the grains see (< 0 in the open).
using WallDistance = std::function<double(const Vec3&)>;

/// What a coupler is built from. The references outlive the coupler.
struct CouplerInput {
    const config::Case& c;
    const LatticeSetup& setup;
    const units::Converter& conv;
    dem::System& dem;
    double d_min = 0;    ///< smallest grain diameter the run can hold (insertion + injection), m
    double d_max = 0;    ///< largest, m
    int substeps = 1;    ///< DEM substeps per fluid step
    WallDistance walls;  ///< the grains' walls (scene and wall faces); empty: none
    std::array<int, 3> ranks_grid{0, 0, 0};  ///< --ranks-grid on MPI ranks; {0, 0, 0}: automatic
};

/// Per grain id, the fluid part of the last step's velocity change, linear and angular
/// (m/s, 1/s): the memory of the virtual mass (ibm/split_virtual_mass.hpp). The loop keeps it
/// (it checkpoints it and forgets grains that leave); a coupler without virtual mass ignores it.
using VirtualMassMemory = std::map<std::int64_t, std::pair<Vec3, Vec3>>;

/// Wall-clock seconds per part of the coupled step, summed over the steps since the last
/// reset (bench resolved). The loop and the coupler add to it only when given one
/// (CoupledHooks::timings, Coupler::set_timings): a run without pays one pointer test per part.
struct StepTimings {
    double forcing = 0;      ///< IB forcing less its predictor (stencils, sweeps, spreading)
    double predictor = 0;    ///< the forcing's pre-collision moments at the stencil cells
    /// The forcing's own phases (ibm::ForcingTimings), parts of `forcing`: markers and
    /// stencil weights; entry slots and the first marker forces; sweeps, spreading, support.
    double forcing_stencil = 0, forcing_markers = 0, forcing_sweeps = 0;
    double enclosed = 0;     ///< after_fluid: enclosed-fluid momentum and the loads per grain
    double fluid = 0;        ///< fluid step: stream-collide and the boundary sweeps (lbm/)
    double grain_loads = 0;  ///< buoyancy, virtual mass
    double lubrication = 0;  ///< per-substep lubrication loads
    double dem = 0;          ///< DEM substeps
    double exchange = 0;     ///< grains leaving and entering
    double monitors = 0;     ///< loss rate, health check, monitors, progress, end criteria
    double output = 0;       ///< files due this step
    double total = 0;        ///< the whole step, hooks excluded
    long long steps = 0;
};

/// Adds the seconds of its scope to *acc; does nothing (no clock read) when acc is null.
class ScopedTimer {
  public:
    explicit ScopedTimer(double* acc) : acc_(acc) {
        if (acc_) t0_ = std::chrono::steady_clock::now();
    }
    ~ScopedTimer() {
        if (acc_)
            *acc_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;

  private:
    double* acc_;
    std::chrono::steady_clock::time_point t0_;
};

class Coupler {
  public:
    virtual ~Coupler() = default;
    /// "resolved" or "unresolved" (the simulation.mode it serves).
    virtual std::string mode() const = 0;
    /// true: each grain is resolved by the lattice (the mud around it is outside its surface,
    /// where the grain heating samples it); false: grains are points in the mud.
    virtual bool resolves_grains() const { return false; }

    // ---- one fluid step -------------------------------------------------------------------
    /// The particle set changed (added/removed grains, or the first call before step 1).
    virtual void grains_changed(const dem::System& dem) = 0;
    virtual void before_fluid(const dem::System& dem) = 0;
    /// One fluid step; returns how many cells clamped their viscosity (low, high) this step.
    virtual std::array<long long, 2> fluid_step() = 0;
    /// Hydrodynamic force (N) and torque (N·m) on each grain, sized dem.particles().size().
    virtual void after_fluid(const dem::System& dem, std::span<Vec3> force,
                             std::span<Vec3> torque) = 0;
    /// The loads (N, N·m) the DEM holds fixed over the coming substeps, from the hydrodynamic
    /// loads force/torque of after_fluid; fext/text sized as the particles. Default: the
    /// hydrodynamic loads as they are (the unresolved kind: its loads hold the buoyancy,
    /// −V_p ∇P̄ with ∇P̄ = ρ_f g, and its implicit drag needs no virtual mass). The resolved
    /// kind adds the buoyancy −ρ_f V_p g (the lattice carries only the dynamic pressure) and
    /// the virtual mass of coupling.virtual_mass with its memory in `memory`.
    virtual void grain_loads(const dem::System& dem, std::span<const Vec3> force,
                             std::span<const Vec3> torque, VirtualMassMemory& memory,
                             std::span<Vec3> fext, std::span<Vec3> text) const {
        (void)dem, (void)memory;
        std::copy(force.begin(), force.end(), fext.begin());
        std::copy(torque.begin(), torque.end(), text.begin());
    }
    /// true: loads that follow the grains within a fluid step (the resolved lubrication of
    /// the gaps below the lattice's resolution), recomputed at every DEM substep; the loop
    /// then runs the substeps one at a time. false: the substeps run in one DEM call.
    virtual bool has_substep_loads() const { return false; }
    /// Once per fluid step, before its substeps.
    virtual void begin_substeps() {}
    /// Adds the loads of the coming substep to fext (which holds grain_loads' fixed loads).
    virtual void add_substep_loads(const dem::System& dem, std::span<Vec3> fext) {
        (void)dem, (void)fext;
    }

    // ---- what the loop reads (SI) ----------------------------------------------------------
    /// The coupler's fluid, read-only and in lattice units (the validations measure on it:
    /// superficial velocity and void fraction of the unresolved mode, say).
    virtual const lbm::Fluid<double>& fluid() const = 0;
    /// The same fluid, writable: for a caller that changes a boundary between steps (a
    /// validation's stepped inlet velocity). Never used by the loop itself.
    lbm::Fluid<double>& mutable_fluid() { return const_cast<lbm::Fluid<double>&>(fluid()); }
    /// Outward volume flux through domain face f (0 x_min … 5 x_max, as kFaceNames), m³/s.
    virtual double outflow(int face) const = 0;
    /// First non-finite or too-fast cell (lattice |u| > u_limit).
    virtual lbm::Health check_health(double u_limit) const = 0;
    /// Fluid velocity at a point (m/s), trilinear or nearest cell; zero outside the fluid.
    virtual Vec3 fluid_velocity(const Vec3& x) const = 0;
    /// fluid_velocity at each point: on MPI ranks one exchange for them all (collective), not
    /// one a point.
    virtual std::vector<Vec3> fluid_velocities(std::span<const Vec3> x) const {
        std::vector<Vec3> u;
        u.reserve(x.size());
        for (const Vec3& p : x) u.push_back(fluid_velocity(p));
        return u;
    }
    /// fluid_velocities without the exchange, for grains divided between the ranks: this rank's
    /// share (the points whose cell it holds; zero at the others), so that the ranks holding
    /// a grain complete it by a sum (coupling::Heat). Not collective.
    virtual std::vector<Vec3> fluid_velocities_here(std::span<const Vec3> x) const;
    /// Total momentum of the lattice fluid, kg·m/s (resolved: including the fluid inside grains).
    virtual Vec3 fluid_momentum() const = 0;
    /// Relative change of the fluid mass since the start.
    virtual double mass_drift() const = 0;
    virtual std::int64_t fluid_cells() const = 0;
    /// Fills img's cell fields (velocity, pressure, density, solid fraction or void fraction,
    /// apparent viscosity where local) and flags; the driver sets geometry and metadata.
    virtual void fill_frame(const dem::System& dem, io::ImageData& img) const = 0;
    /// Pressure (Pa, the dynamic pressure the fluid solves for) and flags (≠ 0: solid) of every
    /// cell of this rank's block (decomposition(); the whole lattice on one rank), laid out as
    /// lbm::Fluid::fill_density: the study's pressure drop across the fracture.
    virtual void fill_pressure(std::vector<double>& pressure,
                               std::vector<std::uint8_t>& flags) const = 0;
    /// The blocks of the coupler's fluid over MPI ranks (null: the whole lattice on this rank):
    /// fill_frame then fills this rank's block, which the output writes as one piece.
    virtual const parallel::Decomposition* decomposition() const { return nullptr; }
    /// Mode-specific entries of the run's JSON summary (coupling parameters, clamp counts,
    /// the "lubrication" entry).
    virtual void summarise(nlohmann::json& summary) const { (void)summary; }
    /// Stability bound of the resolved forcing at the last step (ibm::MultiDirectForcing::gain:
    /// above 2 its sweeps amplify the slip) and the centre (m) of the grain it belongs to;
    /// gain 0 for couplers without one.
    virtual std::pair<double, Vec3> forcing_gain() const { return {0.0, Vec3::Zero()}; }
    /// Where the coupler adds the seconds of its own parts (forcing, predictor, enclosed fluid,
    /// lubrication); null: not timed. Default: the coupler times nothing of its own.
    virtual void set_timings(StepTimings* t) { (void)t; }

    // ---- grains divided between MPI ranks (`bridgelb run --grains divided`) ----------------
    /// How far from a grain's centre its coupling reaches into the lattice (m): a rank whose
    /// cells lie that close must hold the grain. 0: this kind cannot divide its grains (every
    /// rank holds every grain). Default 0.
    virtual double grain_reach() const { return 0.0; }
    /// From now on `dem` holds this rank's grains and copies of the others' within the reach,
    /// laid out by `exchange` (owned grains, then the copies; the DEM integrates only its own).
    /// Only called on a decomposed coupler whose grain_reach() > 0.
    virtual void divide_grains(parallel::DemExchange& exchange) { (void)exchange; }

    // ---- checkpoints (io/checkpoint.hpp, app/checkpointing.hpp) -----------------------------
    /// true when the checkpoint writers below and load_state hold everything the coupler
    /// carries from step to step; a coupled run refuses checkpoints and --restart otherwise.
    virtual bool can_checkpoint() const { return false; }
    /// What the coupler carries besides its lattice (coupling memory, counters), taken now, as
    /// a writer of its checkpoint group that rank 0 calls. Collective on MPI ranks (per-grain
    /// memory gathered in id order, counts summed), so the group is the one a single rank
    /// writes.
    virtual std::function<void(io::h5::Location&)> state_for_checkpoint() const {
        return [](io::h5::Location&) {};
    }
    /// This rank's block of the coupler's lattice into the group's "fluid" (io::save_fluid; the
    /// first block creates it): every rank in turn, after rank 0's state_for_checkpoint writer
    /// (app::Checkpointing::write).
    virtual void save_block(io::h5::Location& group) const { (void)group; }
    /// Back from a checkpoint; called after grains_changed() with the restored grains. A
    /// decomposed coupler reads its block of the whole lattice the file holds, so a run
    /// restarts on any rank count.
    virtual void load_state(const io::h5::Location& group) { (void)group; }
};

using CouplerFactory = std::unique_ptr<Coupler> (*)(const CouplerInput&);
/// The refusals of one coupling kind that `bridgelb check` applies without building the fluid
/// (e.g. the resolved resolution limit); InputError on bad input.
using CouplerCheck = void (*)(const CouplerInput&);

/// Registers a coupling kind; returns true so it can initialise a static.
bool register_coupler(const std::string& mode, CouplerFactory make, CouplerCheck check);
/// InputError naming simulation.mode when no coupler of that mode is linked in (the check
/// runs first).
std::unique_ptr<Coupler> make_coupler(const std::string& mode, const CouplerInput& in);
void check_coupler(const std::string& mode, const CouplerInput& in);
bool has_coupler(const std::string& mode);

}  // namespace bridgelb::coupling

#define BRIDGELB_COUPLER_CAT2(a, b) a##b
#define BRIDGELB_COUPLER_CAT(a, b) BRIDGELB_COUPLER_CAT2(a, b)
/// In a coupler's .cpp: BRIDGELB_COUPLER("unresolved", make_fn, check_fn);
#define BRIDGELB_COUPLER(mode, make, check)                                                \
    [[maybe_unused]] static const bool BRIDGELB_COUPLER_CAT(bridgelb_coupler_, __LINE__) = \
        ::bridgelb::coupling::register_coupler(mode, make, check)
