#pragma once
// lbm::Fluid — the D3Q19 lattice-Boltzmann fluid, in lattice units (dx = dt = 1, c_s² = 1/3).
// Theory and references: docs/theory/fluid.md. Everything here is plain lattice data; the
// SI⇄lattice conversion, the case file and all I/O live outside.
//
// Use (the runner's view):
//   lbm::Fluid<> fl(nx, ny, nz);                     // interior cells; ghosts are added
//   fl.set_viscosity(nu);                            // lattice ν, τ = 3ν + ½
//   fl.set_collision(lbm::CollisionKind::trt, 3.0/16);
//   fl.set_body_force({gx, gy, gz});                 // force density (uniform)
//   fl.set_face(lbm::x_lo, lbm::FaceCondition::pressure(1.001)); // each face its own
//   fl.set_face(lbm::x_hi, lbm::FaceCondition::pressure(0.999)); // condition (default
//   fl.set_face(lbm::y_lo, lbm::FaceCondition::wall());           // periodic; the two faces of
//   ...                                                         // a periodic axis go together)
//   auto vox = geometry::voxelise(shape, origin, dx, nx, ny, nz);
//   fl.set_flags(vox.flags);                         // nx·ny·nz, x fastest, 0 fluid, 1 solid
//   fl.set_wall_links(vox.links);                    // Bouzidi q; other solid links: halfway BB
//   fl.initialise(1.0, {0, 0, 0});                   // or initialise(fn) per cell
//   for (...) {
//       // coupling: fl.enable_force_field(); auto F = fl.force_field();  (3 per cell)
//       //   and, optionally, fl.declare_force_support(cells) where F is nonzero
//       fl.step();                                   // Newtonian, or fl.step(policy) for a
//                                                    // local-viscosity policy (viscosity.hpp)
//       if (auto h = fl.check_health(); !h.ok) throw RunError(...h.cell, h.value, h.what)
//   }
//   fl.fill_velocity(span) / fill_density / fill_flags / fill_viscosity / fill_shear_rate
//
// Geometry, faces, flags and wall links may be changed at any time; the link tables are rebuilt
// at the next step. Macroscopic fields (density, velocity, fluxes) are those of the last
// collision, with the half-force-corrected velocity u = (Σ cᵢ fᵢ + F/2)/ρ (Guo et al. 2002).
// Arrays the API takes or fills are over interior cells, x fastest: i = x + nx (y + ny z).
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "bridgelb/lbm/boundary.hpp"
#include "bridgelb/lbm/collision.hpp"
#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/lbm/grid.hpp"
#include "bridgelb/lbm/viscosity.hpp"

namespace bridgelb::lbm {

/// Result of check_health(): the first bad cell found (independent of the step number, which
/// the caller adds to its message).
struct Health {
    bool ok = true;
    std::array<int, 3> cell{-1, -1, -1};
    double value = 0;   ///< the offending |u| or density (NaN when not finite)
    std::string what;   ///< "non-finite density", "non-finite velocity", "|u| above limit"
};

struct MaxSpeed {
    double value = 0;
    std::array<int, 3> cell{-1, -1, -1};
};

namespace detail {
/// Lattice-sized arrays: 64-byte aligned; ≥ 4 MiB ones 2 MiB aligned and advised as
/// transparent huge pages (fluid.cpp).
void* allocate_lattice_array(std::size_t bytes);
/// For std::vector members that are lattice-sized (the per-cell force field, which the IBM
/// writes and reads at scattered cells: with 4 KiB pages nearly every such access misses the
/// TLB).
template <class T>
struct LatticeAllocator {
    using value_type = T;
    LatticeAllocator() = default;
    template <class U>
    LatticeAllocator(const LatticeAllocator<U>&) {}
    T* allocate(std::size_t n) { return static_cast<T*>(allocate_lattice_array(n * sizeof(T))); }
    void deallocate(T* p, std::size_t) noexcept { std::free(p); }
    template <class U>
    bool operator==(const LatticeAllocator<U>&) const {
        return true;
    }
};
}  // namespace detail

template <class Real = double>
class Fluid {
public:
    using real_type = Real;
    /// What a population slot holds. FP32 storage keeps fᵢ − wᵢ, the deviation from the rest
    /// equilibrium at ρ₀ = 1: it is O(δρ, Ma) and a float spends its 24 bits on it, where fᵢ
    /// itself (≈ wᵢ, up to 1/3) would lose the flow to round-off of wᵢ (Skordos 1993; Lehmann
    /// et al. 2022; docs/theory/fluid.md, "Storage precision"). FP64 storage keeps fᵢ, so its
    /// results stay bitwise what they were. Arithmetic is in double in both.
    static constexpr bool kStoresDeviation = std::is_same_v<Real, float>;
    /// fᵢ of a stored value of direction q (or of its opposite: the same wᵢ).
    static double value_of(Real stored, int q) {
        if constexpr (kStoresDeviation)
            return double(stored) + d3q19::w[std::size_t(q)];
        else
            return stored;
    }
    /// The stored value of fᵢ of direction q.
    static Real stored_of(double f, int q) {
        if constexpr (kStoresDeviation)
            return Real(f - d3q19::w[std::size_t(q)]);
        else
            return Real(f);
    }

    Fluid(int nx, int ny, int nz);

    const Grid& grid() const { return g_; }
    int nx() const { return g_.nx; }
    int ny() const { return g_.ny; }
    int nz() const { return g_.nz; }

    // ---- model --------------------------------------------------------------------------
    /// Lattice kinematic viscosity of the Newtonian path (τ = 3ν + ½). Also the starting ν of
    /// every cell for local policies (see reset_local_viscosity).
    void set_viscosity(double nu);
    double viscosity() const { return nu_; }
    void set_collision(CollisionKind kind, double magic = 3.0 / 16.0);
    CollisionKind collision() const { return kind_; }
    double magic() const { return magic_; }
    /// Uniform force density (lattice units), added to the per-cell field when enabled.
    void set_body_force(const std::array<double, 3>& f) { body_ = f; }
    const std::array<double, 3>& body_force() const { return body_; }
    /// Per-cell force density, 3 doubles per interior cell (Fx, Fy, Fz), zero-filled when
    /// enabled. The coupling code writes it before each step. The kernel reads it at every
    /// fluid cell (dense) unless a writer has declared where it is nonzero (below).
    void enable_force_field();
    void disable_force_field();
    bool has_force_field() const { return !field_.empty(); }
    /// Write access: ends a declared support (the field is dense again for the kernel). Take
    /// the span before writing, declare after; a span kept from before a declaration must
    /// not be written after it.
    std::span<double> force_field() {
        force_sparse_ = false;
        return field_;
    }
    std::span<const double> force_field() const { return field_; }
    /// Opt-in sparse field: the writer promises that the field is exactly zero outside the
    /// cells listed (padded Grid::index values, any order, repeats allowed) until the next
    /// write access. The kernel then reads the field only in the aligned 8-cell blocks of the
    /// padded index holding them; elsewhere the force is the body force alone, which is
    /// bitwise what the dense read of a zero gives. Replaces the previous declaration: O(its
    /// size + the previous one's), never O(box). Needs the field enabled.
    void declare_force_support(std::span<const std::int64_t> padded_cells);
    /// A declaration is in force (no write access, enable/disable since).
    bool force_support_declared() const { return force_sparse_; }
    /// Identifies the last declaration (unique over all fluids of the process), so a writer
    /// can tell that the one in force is its own.
    std::uint64_t force_support_version() const { return force_version_; }
    /// Blocks the kernel reads the field in, while a declaration is in force (tests).
    std::size_t force_support_blocks() const { return force_sparse_ ? force_blocks_set_.size() : 0; }

    // ---- volume-averaged (porous) formulation --------------------------------------------
    /// The unresolved mode's fluid: the generalised lattice Boltzmann equation of Guo & Zhao
    /// (2002, Phys. Rev. E 66:036304) in the same kernel, with a void fraction ε per cell and an
    /// implicit drag coefficient density K per cell. The velocity is then the superficial one,
    /// U = ε u; the equilibrium and the Guo source carry 1/ε on their quadratic terms, and the
    /// force of a cell is F = F_field + body − K U/ε, solved for U implicitly:
    ///   U = (Σ cᵢ fᵢ + (F_field + body)/2) / (ρ + K/(2ε)),
    /// stable however large K is. Everything else (TRT, Bouzidi walls, faces, local viscosity
    /// policies, checkpoints, diagnostics) is the same code as without it. Enabling it enables
    /// the force field (dense) and sets ε = 1, K = 0. docs/theory/unresolved.md §2.
    void enable_porous();
    void disable_porous();
    bool porous() const { return !eps_.empty(); }
    /// Void fraction per interior cell (x fastest), in (0, 1]; written by the coupling.
    std::span<double> void_fraction() { return eps_; }
    std::span<const double> void_fraction() const { return eps_; }
    /// Implicit drag coefficient density K per interior cell (≥ 0).
    std::span<double> drag_coefficient() { return drag_K_; }
    std::span<const double> drag_coefficient() const { return drag_K_; }
    /// Superficial velocity U (3 per interior cell) the last collision used; velocity(),
    /// fill_velocity(), fluxes and the face sweeps report it in porous mode.
    std::span<const double> porous_velocity() const { return porous_u_; }
    /// Checkpoint restore of the porous state (sizes as the spans above).
    void restore_porous(std::span<const double> eps, std::span<const double> K, std::span<const double> U);

    // ---- velocity field for an advected scalar -------------------------------------------
    /// Velocity of every interior cell at the last collision (3 per cell, x fastest; solid
    /// cells 0), written by the kernel as it collides: a transported scalar (the temperature,
    /// lbm/thermal.hpp) reads it without recomputing moments from 19 populations. Off by
    /// default (no cost); enabling it fills it from the present state. In porous mode it is
    /// the superficial velocity U (porous_velocity()).
    void enable_velocity_field();
    bool has_velocity_field() const { return porous() || !velocity_.empty(); }
    std::span<const double> velocity_field() const { return porous() ? std::span<const double>(porous_u_) : std::span<const double>(velocity_); }

    // ---- momentum field for sums over many cells -----------------------------------------
    /// ρu of every interior cell at the last collision (3 per cell, x fastest; solid cells 0),
    /// the momentum of the velocity the collision used, u = (j + F/2)/ρ, which is Σ cᵢ f*ᵢ − F/2
    /// of the populations it wrote (Guo forcing) to rounding; written by the kernel as it
    /// collides, so that a sum
    /// over a grain's cells (ibm::internal_momentum) reads 3 values a cell instead of 18
    /// populations. Off by default (no cost; plain formulation only: InputError in porous
    /// mode); enabling it enables the force field (the kernels without one do not write it)
    /// and fills it from the present populations (Σ cᵢ f*ᵢ − F/2).
    void enable_momentum_field();
    bool has_momentum_field() const { return !momentum_.empty(); }
    std::span<const double> momentum_field() const { return momentum_; }

    // ---- geometry and boundaries --------------------------------------------------------
    void set_face(Face f, const FaceCondition& c);
    const FaceCondition& face(Face f) const { return faces_[f]; }
    /// nx·ny·nz flags, kFluid or kSolid.
    void set_flags(std::span<const std::uint8_t> flags);
    void set_solid(int x, int y, int z, bool solid = true);
    bool is_fluid(int x, int y, int z) const { return flag_[g_.linear(x, y, z)] == kFluid; }
    /// Interpolated bounce-back distances; replaces earlier ones. Links not listed use halfway
    /// bounce-back.
    void set_wall_links(std::span<const WallLink> links);
    /// Number of fluid cells (kept up to date by set_flags/set_solid: O(1), the IBM forcing
    /// asks every step).
    std::int64_t fluid_cells() const { return fluid_count_; }
    /// Interpolated bounce-back does not conserve mass exactly (Bouzidi et al. 2001); with this
    /// on (default) each cell's defect is returned through its rest population, so a closed or
    /// periodic domain keeps its mass to round-off. Momentum is untouched.
    void set_bouzidi_mass_correction(bool on) { bouzidi_mass_fix_ = on; }

    // ---- a block of a decomposed lattice (FaceType::halo faces; parallel/halo.hpp) ---------
    /// Flags of the ghost cells behind halo faces (faces and edges of the ghost layer), in the
    /// padded layout: Grid::cells values at Grid::index; only those ghost entries are read.
    /// They decide, as the interior flags do, whether a link across the face streams from the
    /// neighbouring block (fluid) or bounces back (solid: halfway, or Bouzidi with the wall
    /// links of the interior cell).
    void set_halo_flags(std::span<const std::uint8_t> padded);
    std::span<const std::uint8_t> halo_flags() const { return halo_flag_; }
    /// A ghost slot the neighbouring blocks fill: slot(q, index(x, y, z)) must hold, before the
    /// links of each step, f*_q of the global lattice's cell at that ghost position (periodic
    /// axes wrapped), or, where the position lies behind an open face of the global box, the
    /// value that face's sweep wrote there on the block that holds its face cell.
    using HaloSlot = lbm::HaloSlot;
    /// Every slot of the step's halo (rebuilds the link tables first if they are out of date).
    const std::vector<HaloSlot>& halo_inflow();
    /// Called by step() after the face sweeps and before the links: must fill halo_inflow().
    void set_halo_fill(std::function<void()> fill) {
        halo_fill_ = std::move(fill), halo_begin_ = {}, halo_finish_ = {};
    }
    /// The halo overlapped with the update (replaces set_halo_fill): step() calls begin() after
    /// the face sweeps (it must take then what it sends: the step goes on to change it),
    /// updates the cells that read no halo slot (their links and collision), calls finish(),
    /// which must have filled halo_inflow(), and updates the rest. A cell is in the second
    /// part when it pulls from a halo slot, has a link that reads one (Bouzidi q < ½ with the
    /// next node across the face), or owns a slot such a link reads; the parts are cut at the
    /// 8-cell blocks of the padded index, so every cell takes the path (8-lane block or scalar
    /// head/tail) and the arithmetic of the unsplit step: the result is bitwise the same.
    void set_halo_overlap(std::function<void()> begin, std::function<void()> finish) {
        halo_fill_ = {}, halo_begin_ = std::move(begin), halo_finish_ = std::move(finish);
    }
    /// Fluid cells the overlapped step updates after finish() (rebuilds the tables if needed).
    std::int64_t halo_dependent_cells();

    // ---- state --------------------------------------------------------------------------
    /// Equilibrium at (ρ, u) everywhere (u is the physical, half-force-corrected velocity).
    void initialise(double rho, const std::array<double, 3>& u);
    /// Equilibrium at per-cell (ρ, u) from fn(x, y, z, rho, u).
    void initialise(const std::function<void(int, int, int, double&, std::array<double, 3>&)>& fn);
    /// Local policies: set every cell's stored ν to nu (the ν its next step relaxes with), γ̇ to 0.
    void reset_local_viscosity(double nu);
    /// The slit closure of a mud in an aperture a few cells across (docs/theory/rheology.md §5):
    /// a factor a ≥ 0 per interior cell (x fastest). Where a > 0, a local step evaluates its law
    /// at the shear rate a·|u| (|U|/ε in the porous formulation) instead of the one of its
    /// non-equilibrium moments; a = 0 keeps the moments' shear rate. The caller derives a from
    /// the gap and the law (coupling/slit_closure.hpp). An empty span switches it off.
    void set_slit_shear_factor(std::span<const double> a);
    std::span<const double> slit_shear_factor() const { return slit_factor_; }

    /// One time step: boundary sweeps, then the fused pull stream–collide. Newtonian.
    StepStats step() { return step(Newtonian{}); }
    /// One time step with a viscosity policy (viscosity.hpp). Defined in stream_collide.hpp.
    template <class Visc>
    StepStats step(const Visc& visc);
    long long steps_taken() const { return steps_; }

    // ---- diagnostics (lattice units) ----------------------------------------------------
    double total_mass() const;
    std::array<double, 3> total_momentum() const;  ///< Σ ρu over fluid cells
    MaxSpeed max_speed() const;
    /// First non-finite density/velocity, else the first cell with |u| > u_limit.
    Health check_health(double u_limit = 0.3) const;
    /// Volumetric flux Σ u_axis through the interior plane `axis` = `index` (cells·lattice
    /// speed = dx³/dt), fluid cells only.
    double volume_flux(int axis, int index) const;
    /// Mass flux Σ ρ u_axis through that plane.
    double mass_flux(int axis, int index) const;
    /// Density of the interior cell with linear index lin (x fastest).
    double density_at(std::int64_t lin) const;
    /// Lattice ν of the interior cell lin (local policies: its stored ν, from the γ̇ of the last
    /// step; the next step relaxes with it).
    double viscosity_at(std::int64_t lin) const;
    /// Cell flags, interior, x fastest (kFluid / kSolid).
    std::span<const std::uint8_t> flags() const { return flag_; }
    /// Σ cᵢ f*ᵢ over fluid cells of the stored post-collision populations: it changes each step
    /// by exactly the total force applied (periodic box), the momentum bookkeeping's reference.
    std::array<double, 3> population_momentum() const;
    double density(int x, int y, int z) const;
    std::array<double, 3> velocity(int x, int y, int z) const;
    /// Contiguous interior arrays (x fastest). Solid cells: ρ = 1, u = 0, ν = γ̇ = 0.
    void fill_density(std::span<double> out) const;           ///< nx·ny·nz
    void fill_velocity(std::span<double> out) const;          ///< 3·nx·ny·nz (ux, uy, uz)
    void fill_flags(std::span<std::uint8_t> out) const;       ///< nx·ny·nz
    /// Local ν from the γ̇ of the last local step, the stored ν that the next step relaxes with
    /// (Newtonian: ν).
    void fill_viscosity(std::span<double> out) const;
    /// Local γ̇ of the last step when it was a local step, else 0 (the kernel stores it: the
    /// in-place update leaves nothing to recompute it from).
    void fill_shear_rate(std::span<double> out) const;

    /// Where the post-collision population f*_q of the cell at padded index idx (Grid::index)
    /// is stored in raw_populations(). The lattice is one array updated in place with the AA
    /// pattern (Bailey et al. 2009; docs/theory/fluid.md), so the place alternates with the
    /// parity of steps_taken(): after an odd number of steps f*_q(x) sits in slot q̄ of x,
    /// after an even number in slot q of x + c_q. Always slot(q, 0) + idx.
    std::int64_t slot(int q, std::int64_t idx) const {
        return (steps_ & 1) ? d3q19::opp[q] * g_.cells + idx : q * g_.cells + idx + shift_[q];
    }
    /// Post-collision population f*_q of a cell (tests), whatever the storage holds.
    double population(int q, int x, int y, int z) const {
        return value_of(pop_[slot(q, g_.index(x, y, z))], q);
    }
    /// f*_q of an interior cell as stored (no conversion: a checkpoint keeps the bits; FP32
    /// storage holds the deviation f − w), and its inverse. With steps_taken() these are the
    /// lattice's whole evolving state: the boundary, halo and link slots are rebuilt from them
    /// before the next collision (step()), so a checkpoint holds them per cell, independent of
    /// the AA parity and of any decomposition.
    Real stored_population(int q, int x, int y, int z) const {
        return pop_[slot(q, g_.index(x, y, z))];
    }
    void set_stored_population(int q, int x, int y, int z, Real v) {
        pop_[slot(q, g_.index(x, y, z))] = v;
    }

    // ---- checkpoint access (the whole evolving state; geometry and faces come from the case)
    /// All Q·cells slots, ghosts and padding included, in the Grid layout; what a slot holds
    /// depends on the parity of steps_taken() (slot()) and on the storage (value_of()). A
    /// checkpoint stores them with the step count; a restart writes both back before the next
    /// step.
    std::span<Real> raw_populations() { return {pop_, std::size_t(d3q19::Q) * std::size_t(g_.cells)}; }
    std::span<const Real> raw_populations() const { return {pop_, std::size_t(d3q19::Q) * std::size_t(g_.cells)}; }
    /// Per-cell ν that the next step relaxes with (derived from the last step's γ̇), interior
    /// cells x fastest (local viscosity policies; empty for a Newtonian run that never took a
    /// local step). The kernel keeps ν in the padded lattice layout; this copies it out (the
    /// reference stays valid until the next call).
    const std::vector<double>& local_viscosity() const;
    /// Writes back a stored ν field (interior_cells() values; γ̇ is 0 until the next step).
    void restore_local_viscosity(std::span<const double> nu);
    /// Also selects how raw_populations() is read (its parity; see slot()).
    void set_steps_taken(long long n) { steps_ = n; }

private:
    struct Run {  // a contiguous x-run of fluid cells
        std::int64_t idx;  // padded index of its first cell
        std::int64_t lin;  // interior linear index of its first cell
        int len;
    };
    struct Link {  // dst = ca·f[a] + cb·f[b]; finalise() builds them as q·cells + index of
        std::int64_t dst, a, b;  // the pull convention, links_[p] maps them through slot()
        double ca, cb;           // for step parity p
    };
    struct MassFix {  // the interpolated links [begin, end) of the cell whose rest slot is `cell`
        std::int64_t cell, begin, end;
    };
    struct FaceCell {
        std::int64_t ghost, inner;  // padded indices
        std::int64_t next;          // padded index of the cell behind `inner` (inward), or inner
        std::int64_t prof;          // index into the face profile (cells), or −1
    };

    void finalise();
    void apply_boundaries();
    void sweep_faces();
    /// The mass fixes [m0, m1) and links [l0, l1) of this step's parity.
    void apply_links(std::int64_t m0, std::int64_t m1, std::int64_t l0, std::int64_t l1);
    void allocate();
    double force_at(std::int64_t lin, int comp) const {
        return body_[comp] + (field_.empty() ? 0.0 : field_[3 * lin + comp]);
    }
    void moments(std::int64_t idx, std::int64_t lin, double& rho, double u[3]) const;
    /// Sum over the fluid cells of the interior plane `axis` = `index` of what(ρ, u_axis).
    template <class What>
    double plane_sum(const char* who, int axis, int index, What what) const;
    struct RunSet {  // x-runs of fluid cells and the cells before each
        std::vector<Run> runs;
        std::vector<std::int64_t> prefix{0};
    };
    template <class Visc, bool kField, bool kOdd, bool kPorous>
    StepStats kernel(const Visc& visc, const RunSet& set);
    template <class Visc>
    StepStats collide(const Visc& visc, const RunSet& set);

    Grid g_;
    struct Deleter {
        void operator()(void* p) const;
    };
    std::unique_ptr<Real[], Deleter> buf_;
    Real* pop_ = nullptr;               // the one lattice, updated in place (slot())
    std::array<std::int64_t, d3q19::Q> shift_{};  // Grid::offset(c_q)
    std::vector<std::uint8_t> flag_;   // interior, linear
    std::int64_t fluid_count_ = 0;     // cells of flag_ that are kFluid
    std::vector<double, detail::LatticeAllocator<double>> field_;  // 3 per interior cell, or empty
    // Declared support (declare_force_support): per aligned 8-cell block of the padded index
    // (i >> 3), 1 where the field may be nonzero; the blocks set, so the next declaration
    // clears only those. The kernel reads force_block_ while force_sparse_, else force_all_.
    // Both are allocated with the field.
    std::vector<std::uint8_t> force_block_, force_all_;  // (force_all_: all 1, the dense mode)
    std::vector<std::int64_t> force_blocks_set_;
    bool force_sparse_ = false;
    std::uint64_t force_version_ = 0;
    // Local policies: ν per cell in the padded layout, updated in place (each cell relaxes with
    // the ν its last step derived and writes the one its γ̇ now gives), and the γ̇ of the last
    // local step; null until the first local step.
    std::unique_ptr<double[], Deleter> nu_local_, gamma_;
    bool shear_rate_valid_ = false;  // the last step was local
    mutable std::vector<double> nu_export_;  // local_viscosity()'s interior copy
    // set_slit_shear_factor: a per interior cell (empty: off), and per aligned 8-cell block of
    // the padded index 1 where any of its cells has a > 0 (the kernel reads a only there).
    std::vector<double, detail::LatticeAllocator<double>> slit_factor_;
    std::vector<std::uint8_t> slit_block_;
    // Porous formulation (enable_porous): ε, K per interior cell, U of the last collision.
    std::vector<double, detail::LatticeAllocator<double>> eps_, drag_K_, porous_u_;
    // enable_velocity_field(): u of the last collision (plain formulation), or empty.
    std::vector<double, detail::LatticeAllocator<double>> velocity_;
    // enable_momentum_field(): j + F/2 of the last collision, or empty.
    std::vector<double, detail::LatticeAllocator<double>> momentum_;
    RunSet runs_;                                // every run
    RunSet runs_before_halo_, runs_after_halo_;  // the overlapped step's two parts
    std::array<std::vector<Link>, 2> links_;     // by step parity; links_after_halo_ on are late
    std::vector<MassFix> mass_fix_;              // mass_fix_after_halo_ on are late
    std::int64_t links_after_halo_ = 0, mass_fix_after_halo_ = 0;
    bool bouzidi_mass_fix_ = true;
    std::array<std::vector<FaceCell>, 6> face_cells_;
    std::vector<std::uint8_t> halo_flag_;  // padded; ghost cells behind halo faces
    std::vector<HaloSlot> halo_inflow_;
    std::function<void()> halo_fill_, halo_begin_, halo_finish_;
    std::array<FaceCondition, 6> faces_;
    std::vector<WallLink> wall_links_;
    double nu_ = 1.0 / 6.0;
    CollisionKind kind_ = CollisionKind::trt;
    double magic_ = 3.0 / 16.0;
    std::array<double, 3> body_{0.0, 0.0, 0.0};
    bool dirty_ = true;
    long long steps_ = 0;
};

extern template class Fluid<double>;
extern template class Fluid<float>;

}  // namespace bridgelb::lbm

#include "bridgelb/lbm/stream_collide.hpp"
