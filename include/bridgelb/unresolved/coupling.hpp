#pragma once
// Unresolved CFD-DEM exchange in lattice units (docs/design.md §6; the reference study's Eqs. 7–15,
// after Zhou et al. 2010, J. Fluid Mech. 661:482, "model B" form of Eq. 14).
//
// Per step, before the fluid:
//   1. kernel weights W_ic of every grain (smoothing.hpp), void fraction
//      ε_c = clamp(1 − Σ_i V_i W_ic, eps_min, eps_max);
//   2. at each grain, from the last fluid step: ε_i, interstitial u_i = Σ W U/ε, ∇p, ∇·τ and
//      the apparent viscosity ν_i (so the drag Re uses the local viscosity of any rheology);
//   3. explicit forces of Eq. 7: pressure gradient −V_i ∇p (∇p = c_s²∇ρ + the imposed mean
//      gradient) and viscous V_i ∇·τ, with ∇·τ ≈ ρν∇²U;
//   4. drag β_i from the law (f_d = β_i (u − v)), times the wall correction c(gap_i) when it is
//      on (wall_correction.hpp), made implicit for the grain by backward
//      Euler over the fluid step: β'_i = β_i/(1 + β_i Δt/m_i), ṽ_i = v_i + Δt G_i/m_i
//      (G_i the other known forces: gravity and the last contact forces, so a grain resting on
//      a floor is not predicted to fall), so grains far lighter than β Δt stay stable;
//   5. spread to the fluid: K_c = Σ W β', M_c = Σ W β' ṽ, F_c = −Σ W (f_∇p + f_∇τ) (M_c and
//      F_c summed into the fluid's force field).
// The fluid step then applies F_c + M_c − K_c U_c/ε_c (implicit in U_c). After it, the grain
// gets f_d,i = Σ_c W_ic β'_i (U_c/ε_c − ṽ_i) = β'_i (ū_i − ṽ_i): summed over grains this is
// exactly minus the drag the fluid received, so what the grains gain the fluid loses, to
// round-off (checked each step in debug builds, and by tests).
//
// On a lattice decomposed over ranks (set_block) every rank holds every grain and computes the
// same kernel weights over the whole lattice; each samples the fields at the kernel cells of
// its own block, the samples are completed over the ranks (each cell's on one rank: an exact
// sum), and every rank then runs the per-grain arithmetic of one rank on the same values, so
// the loads are those of one rank, bit for bit. Each rank spreads into its own cells only.
// With the grains divided between the ranks (BlockPlace::to_owners) a rank holds only the
// grains whose kernel reaches its block: it sums each grain's kernel cells of its own block,
// the owner adds the other holders' sums and runs the per-grain arithmetic, and the holders get
// the drag back to spread. The loads then agree with one rank's to round-off (the sums are
// added in another order), not bit for bit.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/unresolved/drag_law.hpp"
#include "bridgelb/unresolved/smoothing.hpp"
#include "bridgelb/unresolved/wall_correction.hpp"

namespace bridgelb::unresolved {

struct CouplingOptions {
    DragLaw law = DragLaw::DiFelice;
    double kernel_width = 3.0;   ///< support width of the kernel, cells (≥ 1)
    double eps_min = 0.3;        ///< void-fraction clamp (documented in docs/theory/unresolved.md)
    double eps_max = 1.0;
    bool pressure_force = true;  ///< f_∇p of Eq. 7
    bool viscous_force = true;   ///< f_∇·τ of Eq. 7
    WallCorrection wall;         ///< fitted drag multiplier near walls (off by default)
};

/// Throws InputError when the width is below one cell or the clamp is outside (0, 1].
void validate(const CouplingOptions& o);

/// Grains in lattice units (positions in cells, cell (i,j,k) spanning [i, i+1)).
struct GrainsView {
    std::span<const Vec3> x, v;
    std::span<const double> d, m;          ///< diameter, mass (lattice)
    std::span<const std::uint8_t> fixed;   ///< empty: none fixed
    std::span<const Vec3> other;           ///< other known forces over the step (gravity, contacts), or empty
    std::span<const double> wall_gap;      ///< gap to the nearest wall over d; empty: no correction
    /// Divided grains (BlockPlace::to_owners): 1 for a grain held as a copy of another rank's
    /// (its loads are its owner's); empty: every grain given is this rank's.
    std::span<const std::uint8_t> ghost;
};

/// Periodic axes of a fluid (both faces of the axis periodic).
std::array<bool, 3> periodic_axes(const lbm::Fluid<double>& fl);

/// The fluid's block in a lattice decomposed over ranks, and the two exchanges the coupling
/// needs of the ranks (app/coupling code wires them to parallel/; no MPI here).
struct BlockPlace {
    std::array<int, 3> global{0, 0, 0};                 ///< the whole lattice, cells
    std::array<int, 3> lo{0, 0, 0};                     ///< global index of the block's first cell
    std::array<bool, 3> periodic{false, false, false};  ///< the whole lattice's periodic axes
    std::vector<std::uint8_t> global_flags;  ///< every cell's flag (x fastest; ≠ 0 solid)
    std::array<bool, 6> halo{};              ///< faces with a neighbour block behind them
    int rank = 0;                            ///< this block's rank
    /// Slab boundaries of each axis (parallel::Decomposition::cuts): rank a + A (b + B c)
    /// holds slabs a, b, c.
    std::array<std::vector<int>, 3> cuts;
    /// The neighbours' planes behind each halo face of per-cell values (block cells ×
    /// per_cell, x fastest; plane cells in the order of the two other axes, lower fastest).
    std::function<std::array<std::vector<double>, 6>(std::span<const double>, int)> ghosts;
    /// Σ over the ranks in place, each element nonzero on one rank at most (exact).
    std::function<void(std::span<double>)> complete;
    /// Grains divided between the ranks (both set, or neither): this rank is given the grains
    /// whose kernel reaches its cells, its own and copies of others' (GrainsView::ghost), and
    /// per-grain values (laid out as the grains given, `stride` doubles a grain) cross only
    /// between the ranks holding a grain: to_owners adds the copies' values to their owner's,
    /// to_ghosts gives the copies their owner's (parallel::DemExchange). Empty: every rank is
    /// given every grain and `complete` sums over all ranks.
    std::function<void(std::span<double>, int)> to_owners, to_ghosts;
};

class Coupling {
public:
    explicit Coupling(CouplingOptions o = {});
    const CouplingOptions& options() const { return o_; }
    /// The fluid passed to before_fluid/after_fluid is this block of a decomposed lattice
    /// (grain positions stay in the whole lattice's cells).
    void set_block(BlockPlace place);

    /// Steps 1–5 above, on the fluid's porous formulation (enabled here if it is not yet):
    /// writes its void fraction, drag coefficient and force field. grad_p_mean is the imposed
    /// mean pressure gradient (lattice force density) that the caller also applies to the fluid
    /// as a body force −grad_p_mean; force_eps a force density the fluid gets multiplied by
    /// the local ε (ρ_f ε g of the momentum equation).
    void before_fluid(lbm::Fluid<double>& fl, const GrainsView& g, const Vec3& grad_p_mean = Vec3::Zero(),
                      const Vec3& force_eps = Vec3::Zero());
    /// Total hydrodynamic force (drag + pressure gradient + viscous) on each grain, lattice.
    void after_fluid(const lbm::Fluid<double>& fl, std::span<Vec3> force);

    // Diagnostics of the last exchange (lattice units).
    /// Σ_c of the coupling forces on the fluid in the last step, computed on demand from the
    /// fluid's fields (one pass over the box: a diagnostic, not part of the step; on a block,
    /// its cells' share).
    Vec3 fluid_exchange(const lbm::Fluid<double>& fl) const;
    /// Σ_i of the forces on the grains (divided grains: on this rank's own)
    Vec3 grain_exchange() const { return grain_ex_; }
    const std::vector<double>& grain_eps() const { return eps_i_; }
    const std::vector<double>& grain_reynolds() const { return re_i_; }
    const std::vector<Vec3>& grain_fluid_velocity() const { return ub_i_; }  ///< ū_i (after fluid)
    const std::vector<Vec3>& grain_drag() const { return fd_i_; }
    const std::vector<double>& grain_wall_factor() const { return wall_c_; }  ///< c_i (1: none)

  private:
    CouplingOptions o_;
    std::vector<Weight> w_;
    std::vector<std::int64_t> local_;  // per entry: the cell in this block, or −1
    // Per grain, who sums its kernel cells: this rank (its block holds them all), another
    // rank, or all ranks from samples (it straddles blocks); sort_grains.
    static constexpr std::uint8_t kMine = 0, kOther = 1, kStraddles = 2;
    void sort_grains(std::size_t n);
    std::vector<std::uint8_t> home_;
    std::vector<std::uint8_t> ghost_;      // per grain: a copy of another rank's (divided grains)
    std::vector<std::int64_t> sample_at_;  // per grain: its first sample (straddling grains)
    std::vector<double> sums_;             // per grain the sums before the step, then the samples
    std::vector<double> after_;            // per grain u after the step, then the samples
    std::vector<double> field_;        // ρ and U per cell, packed for the ghost planes
    bool ghost_flags_ = false;
    std::vector<std::int64_t> start_;
    bool decomposed_ = false;
    BlockPlace place_;
    std::vector<double> ghost_solid_[6];  // the ghost planes' flags (1: solid)
    std::vector<Weight> slot_;   // per-grain scratch of the parallel weight build
    std::vector<int> count_;
    std::vector<std::uint8_t> touched_;  // cells under some kernel this step
    std::vector<int> slab_of_;           // deterministic parallel scatter: grains by z-slab
    std::vector<std::int64_t> slab_start_;
    std::vector<std::size_t> slab_grains_;
    int nslab_ = 1;
    std::vector<double> beta_, eps_i_, re_i_, wall_c_, solid_frac_, gradrho_, lapu_;
    std::vector<Vec3> vt_, fexp_, ub_i_, fd_i_;
    std::vector<double> rho_;        // per cell: ρ of the last step (for ∇p)
    Vec3 force_eps_ = Vec3::Zero();  // the last before_fluid's force_eps (in F, not exchange)
    Vec3 grain_ex_ = Vec3::Zero();
};

}  // namespace bridgelb::unresolved
