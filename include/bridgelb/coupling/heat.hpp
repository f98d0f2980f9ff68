#pragma once
// The mud's temperature field of a case ([thermal] keys) and the grains it heats: the case →
// lbm::Thermal set-up (SI ⇄ lattice), one thermal step per fluid step advected by the fluid's
// velocity, the grains' lumped-capacitance heating (dem/grain_heating.hpp) and what a run
// writes of it. Theory: docs/theory/thermal.md.
//
// Boundaries from the case: the geometry's solid cells and the `wall` box faces are held at
// thermal.wall_temperature (thermal.walls = "temperature") or adiabatic; on the wellbore shape
// the solid cells beyond the pipe wall (the fracture's faces, the formation) are held at
// thermal.fracture_temperature; open box faces (pressure, velocity) let the mud in at
// thermal.inflow_temperature and out with zero gradient; periodic faces stay periodic.
#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "bridgelb/config/case.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/io/hdf5.hpp"
#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/lbm/thermal.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/field_halo.hpp"
#include "bridgelb/parallel/halo.hpp"
#include "bridgelb/units/converter.hpp"

namespace bridgelb::parallel {
class DemExchange;
}

namespace bridgelb::coupling {

/// The [thermal] keys, SI.
struct ThermalParams {
    double conductivity = 0;                                 ///< W/(m K), the mud's
    double heat_capacity = 0;                                ///< J/(kg K), the mud's
    double density = 0;                                      ///< kg/m³ (fluid.density)
    double diffusivity = 0;                                  ///< m²/s, k / (ρ c_p)
    double initial = 0, inflow = 0, wall = 0, fracture = 0;  ///< K
    bool fixed_walls = true;
    double magic = 0.25;
    double lattice_diffusivity = 0;  ///< α dt / dx²
    double tau = 0;                  ///< τ⁻ = α_L / c_e + ½
    double grid_peclet = 0;          ///< U dx / α at the case's characteristic velocity
    double prandtl = 0;              ///< ν / α of the mud at its reference viscosity
};

/// Reads and checks the [thermal] keys (InputError naming the key and the knob to turn).
/// Call only when thermal.enabled.
ThermalParams thermal_params(const config::Case& c, const LatticeSetup& s,
                             const units::Converter& conv);
/// What `bridgelb check` prints of them.
std::string describe_thermal(const ThermalParams& p);
/// With thermal.enabled = false: refuses every other [thermal] key the case gives (they would
/// have no effect).
void refuse_unused_thermal_keys(const config::Case& c);

class Heat {
  public:
    /// nullptr when thermal.enabled is false. flags: the fluid's; face_type as FluidSetup's.
    /// dec: the blocks of a decomposed lattice (the fluid is this rank's block, its halo faces
    /// and ghost flags become the temperature's, and the temperature's halo is exchanged as the
    /// fluid's); null: the whole lattice on this rank.
    static std::unique_ptr<Heat> from_case(const config::Case& c, const LatticeSetup& s,
                                           const units::Converter& conv,
                                           const lbm::Fluid<double>& fluid,
                                           const std::array<std::string, 6>& face_type,
                                           const parallel::Decomposition* dec = nullptr);
    ~Heat();

    /// One thermal step after the fluid step that produced fluid's velocity field.
    void step(const lbm::Fluid<double>& fluid);
    /// Heats every grain over dt from the mud around it (resolved grains: the mean of the mud
    /// temperature at six points 1.5 dx outside the surface; unresolved ones: at the centre).
    /// A grain without a temperature yet takes the mud's. fluid_velocities: SI, at each point
    /// (Coupler::fluid_velocities).
    /// Collective on a decomposed lattice (every rank holds the same grains), as
    /// adopt_new_grains and temperature_at are.
    void heat_grains(
        dem::System& dem, const lbm::Fluid<double>& fluid, double dt, bool resolved,
        const std::function<std::vector<Vec3>(std::span<const Vec3>)>& fluid_velocities);
    /// Grains without a temperature (new ones) take the mud's where they are.
    void adopt_new_grains(dem::System& dem) const;
    /// The unresolved mode's grains divided between the ranks (`--grains divided`): from now
    /// on each rank heats its own grains, sampling its cells for its own grains and its copies
    /// and adding the copies' parts on the owner (exchange.sum_to_owners: exact, each cell is
    /// one rank's), and gives the copies their owner's temperature; heat_grains'
    /// fluid_velocities then returns this rank's share at each of its grains' centres (the
    /// cells it holds, zero elsewhere: Coupler::fluid_velocities_here). Activations are shared,
    /// so every rank keeps them all (summary, checkpoints). The exchange must reach the cells
    /// around a grain's centre (≥ √3 dx).
    void divide_grains(parallel::DemExchange& exchange);
    /// Mud temperature (K) at a point: trilinear over the fluid cells around it; NaN where none.
    double temperature_at(const Vec3& x) const;
    /// The mud temperature (K, NaN where no fluid cell is around) at each point and, with
    /// `fluid`, the lattice ν of the cell holding it (empty without). On a decomposed lattice
    /// each cell's value comes from the rank holding it (an exact sum) and every rank sums the
    /// stencil in one rank's order, so the result is one rank's bit for bit. Collective there.
    struct Samples {
        std::vector<double> temperature, viscosity;
    };
    Samples sample(std::span<const Vec3> points, const lbm::Fluid<double>* fluid) const;

    void append_fields(std::vector<io::ImageField>& out) const;
    /// The thermal part of a checkpoint: the populations per interior cell (f*_q as stored, Q
    /// per cell, x fastest; solid cells 0), independent of the AA parity and of rank blocks,
    /// with the step count. save(g) writes this block's cells (block_cells()) into the whole
    /// lattice's dataset, the first block (rank 0's) the shape, step count and activations too;
    /// on a decomposed lattice every rank calls it in turn on the one file
    /// (app::Checkpointing::write). load() reads this block's cells only (any rank count wrote
    /// the file).
    std::vector<double> block_cells() const;
    void save(io::h5::Location& g) const;
    void load(const io::h5::Location& g);
    /// Collective on a decomposed lattice (the ranks' sums in rank order, extremes).
    nlohmann::json summary() const;
    /// RunError text when the field has gone non-finite, else empty. Collective on a
    /// decomposed lattice: the first bad cell of the lowest rank that has one, in global cells.
    std::string health() const;
    const ThermalParams& params() const { return p_; }
    /// Grains of a temperature-activated species that have activated: when (the DEM's t_active)
    /// and where (their centre at the next fluid step, within U Δt of the event).
    struct Activation {
        std::int64_t id;
        double time;
        Vec3 x;
    };
    const std::vector<Activation>& activations() const { return activations_; }
    /// The lattice carries T − reference() (K), see reference_.
    const lbm::Thermal& lattice() const { return th_; }
    lbm::Thermal& lattice() { return th_; }
    double reference() const { return reference_; }

  private:
    Heat(const ThermalParams& p, const LatticeSetup& s, const units::Converter& conv,
         const parallel::Block& block);
    // sample() in two parts: this block's cells' share of each point's values (kSampleValues a
    // point, zero for the cells of other blocks), and the stencil's sum once they are complete.
    static constexpr std::size_t kSampleValues = 17;
    std::vector<double> block_samples(std::span<const Vec3> points,
                                      const lbm::Fluid<double>* fluid) const;
    Samples finish_samples(std::span<const Vec3> points, std::span<const double> values,
                           bool viscosity) const;
    // Where each grain feels the mud: six points 1.5 dx outside a resolved grain (±x, ±y, ±z),
    // the centre of an unresolved one; `per` points a grain, in the grains' order.
    std::vector<Vec3> mud_points(const dem::System& dem, bool resolved) const;
    void heat_own_grains(
        dem::System& dem, const lbm::Fluid<double>& fluid, double dt, bool resolved,
        const std::function<std::vector<Vec3>(std::span<const Vec3>)>& fluid_velocities);
    void share_activations(const std::vector<double>& fresh);  // id, time, x per activation
    void heat_one(dem::System& dem, std::size_t i, double T_f, const Vec3& u_f, double nu_f,
                  double dt);

    ThermalParams p_;
    Vec3 origin_;          // the block's corner (the lattice's on one rank)
    Vec3 lattice_origin_;  // the whole lattice's corner: the grains' cells are found from it
    double dx_ = 0;
    int nx_ = 0, ny_ = 0, nz_ = 0;                      // this block's (the lattice's on one rank)
    std::array<int, 3> lo_{0, 0, 0}, global_{0, 0, 0};  // its place in the whole lattice
    io::h5::CellBox box() const;                        // that place, for the checkpoint
    bool decomposed_ = false;
    lbm::Thermal th_;
    double rho_f_ = 0;
    // Diagnostics of the last heat_grains: grains heated, the smallest time constant seen.
    long long heated_ = 0;
    double min_tau_ = 0;
    double max_grain_T_ = 0;
    std::vector<Activation> activations_;
    // Advect in the advective form (U·∇T) also where the fluid is not porous: resolved grains'
    // immersed boundaries make U locally divergent (step()).
    bool advective_form_ = false;
    // The lattice carries T − reference_ (the initial temperature): the scheme's error in keeping
    // a uniform field uniform where the discrete ∇·U is not zero (open faces, the mouth's
    // corners, the immersed boundaries) is proportional to the field's value, so it acts on the
    // departure from the mud's temperature, not on the absolute temperature (measured:
    // docs/theory/thermal.md §1).
    double reference_ = 0;
    std::array<bool, 3> periodic_{};  // per axis, for the divergence of U
    std::vector<double> divu_;
    // A decomposed lattice: the temperature's halo (installed as the lattice's fill), the ghost
    // planes of U for ∇·U across the block faces, and the fluid's flags of the ghost cells.
    std::unique_ptr<parallel::HaloExchange<lbm::Thermal>> halo_;
    std::unique_ptr<parallel::FieldHalo> u_halo_;
    std::vector<std::uint8_t> ghost_flags_;
    parallel::Block block_;
    std::set<std::int64_t> activated_ids_;
    parallel::DemExchange* grain_ranks_ = nullptr;  // divided grains (divide_grains)
};

}  // namespace bridgelb::coupling
