#pragma once
// The dry DEM decomposed over MPI ranks (docs/architecture.md, "Parallel DEM"): the DEM domain
// box cut into equal blocks (a plain volume split: the grains have no lattice whose fluid cells
// parallel::Decomposition would balance), each grain owned by the rank whose block holds its
// centre, and ghost copies of every grain within the contact range (largest diameter + skin)
// of another block. The exchange is the owner-computes scheme of LAMMPS/LIGGGHTS (Plimpton
// 1995, J. Comput. Phys. 117:1; Kloss et al. 2012): at each list build grains migrate to their
// new owners with their contact history and the ghosts are laid out anew; between builds the
// ghosts' x, v, ω are refreshed after every drift (forward communication), each message going
// to a neighbour block only (point to point; the blocks within the contact range). An owned–ghost
// pair is evaluated on both ranks, each keeping the force on its own grain, so no force is sent
// back. dem::System sees this only through dem::Exchange; MPI stays in parallel/.
//
// For a coupled run the blocks can be the lattice's own (DemBlocks::lattice), and a grain is
// also a ghost wherever its coupling stencil reaches (DemExchange's `reach`): every rank whose
// cells a grain's kernel covers then holds the grain, sums its kernel cells' share, and
// sum_to_owners / copy_to_ghosts complete such per-grain values between the ranks holding the
// grain only (point to point, as the refresh).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/dem/system.hpp"

namespace bridgelb::parallel {

class Decomposition;

/// Blocks of space over a rank grid A×B×C (rank = a + A (b + B c)), cut along each axis at
/// given planes; the outer faces extend to infinity (a grain beyond the box is in the block
/// next to it), except along a periodic axis, where the box's two faces are one seam: a point
/// belongs to the block of its image in the box, and distances are to the nearest image.
class DemBlocks {
  public:
    /// Equal blocks of the box [lo, hi]. grid = {0, 0, 0}: the factorisation of `ranks` with
    /// the least cut area. InputError (naming --ranks-grid) when a block is narrower than
    /// `range` along a cut axis: its ghosts would then come from beyond its face neighbours.
    static DemBlocks split(const Vec3& lo, const Vec3& hi, int ranks, std::array<int, 3> grid,
                           double range);
    /// The blocks of a decomposed lattice in space (cell i spans [origin + i dx, origin +
    /// (i + 1) dx)), so that a grain belongs to the rank holding the cell of its centre. Blocks
    /// narrower than a grain's range are allowed: their neighbours then include the blocks
    /// beyond the face ones. The lattice's periodic axes are periodic here too, so that a
    /// grain's copies reach the blocks its kernel wraps round to (the DEM's contacts do not
    /// act across a seam: a copy there stays at its owner's position, far from the other
    /// side's grains).
    static DemBlocks lattice(const Decomposition& d, const Vec3& origin, double dx);
    int ranks() const { return grid_[0] * grid_[1] * grid_[2]; }
    const std::array<int, 3>& grid() const { return grid_; }
    /// The rank whose block holds x (a point outside the box: the nearest block).
    int owner(const Vec3& x) const;
    /// Distance from x to the rank's block (0 inside).
    double distance(int rank, const Vec3& x) const;
    /// The other ranks whose blocks come within `range` of this rank's block, ascending: those
    /// its grains' ghosts and migrants go to (the ≤ 26 blocks around it while blocks are at
    /// least a range wide; across a periodic seam too).
    std::vector<int> neighbours(int rank, double range) const;
    /// "2×1×1, blocks 15 × 12 × 14 mm".
    std::string describe() const;

  private:
    /// Per axis the block boundaries, grid + 1 ascending values (the outer two bound the box
    /// the blocks were made for; owner and distance treat them as infinitely far).
    std::array<std::vector<double>, 3> bounds_{std::vector<double>{0, 1}, std::vector<double>{0, 1},
                                               std::vector<double>{0, 1}};
    std::array<int, 3> grid_{1, 1, 1};
    std::array<bool, 3> periodic_{false, false, false};
    std::array<int, 3> coords(int rank) const;
    /// The block's extent along axis k, its outer faces at ±infinity (a periodic axis: at the
    /// box's faces).
    std::pair<double, double> extent(int rank, int k) const;
    /// The box's length along a periodic axis k (0 along the others).
    double period(int k) const;
};

/// Communication figures of a run so far (this rank's).
struct DemExchangeStats {
    std::int64_t migrations = 0;          ///< list builds (migrate calls)
    std::int64_t refreshes = 0;           ///< ghost refreshes (one per substep between builds)
    std::int64_t moved = 0;               ///< grains that changed owner
    std::int64_t ghosts = 0;              ///< ghosts held after the last migration
    std::uint64_t ghost_bytes = 0;        ///< bytes this rank sent in all refreshes
    std::uint64_t migrate_bytes = 0;      ///< bytes this rank sent in all migrations
    double refresh_s = 0, migrate_s = 0;  ///< wall time in them (s)
};

class DemExchange final : public dem::Exchange {
  public:
    /// reach (m): a grain is also a ghost on every block within reach (+ the skin) of its
    /// centre, not only within the contact range: the coupling's stencil of a coupled run.
    explicit DemExchange(DemBlocks blocks, double reach = 0);
    /// Reaches that grow with the grains (they may expand): also every block within r_max +
    /// `own` of a centre (a resolved grain's markers and their stencils) and within 2 r_max +
    /// `pair` (a gap force acting beyond contact, such as lubrication), m.
    void set_reach_beyond_radius(double own, double pair) { beyond_one_ = own, beyond_two_ = pair; }
    bool any(bool local) override;
    double min(double local) override;
    void max(std::span<double> values) override;
    std::vector<double> gather_all(std::span<const double> local) override;
    bool owns(const Vec3& x) const override { return blocks_.owner(x) == rank_; }
    void migrate(dem::System& s) override;
    void refresh(dem::System& s) override;
    const DemBlocks& blocks() const { return blocks_; }
    const DemExchangeStats& stats() const { return stats_; }

    // Per-grain values between the ranks holding a grain, laid out as s.particles() (owned
    // grains, then the ghosts), `stride` doubles a grain; valid between two migrations (the
    // layout of the last one). Collective; messages to the neighbour blocks only.
    /// Each owned grain's values += those its ghosts hold on the other ranks, added in
    /// ascending rank order after its own; the ghosts' values are left as they are.
    void sum_to_owners(const dem::System& s, std::span<double> values, int stride);
    /// Each ghost's values become its owner's.
    void copy_to_ghosts(const dem::System& s, std::span<double> values, int stride);
    /// Segments of different lengths a grain: grain i's values at [offsets[i], offsets[i+1])
    /// (offsets: one per grain and one more; every rank holding a grain gives it a segment of
    /// the same length). Each grain's segment becomes, on every rank holding it, the sum of its
    /// segments on those ranks: the owner adds its copies' (ascending rank order after its own)
    /// and sends the total back. Exact when each element is nonzero on one rank only.
    void sum_over_holders(const dem::System& s, std::span<double> values,
                          std::span<const std::int64_t> offsets);

  private:
    void check_layout(const dem::System& s, std::span<double> values, int stride) const;
    DemBlocks blocks_;
    double reach_ = 0, beyond_one_ = 0, beyond_two_ = 0;
    int rank_ = 0;
    std::vector<int> peers_;                ///< neighbours at the last migration (ascending)
    std::vector<std::vector<int>> send_;    ///< per peer: owned grains it holds copies of
    std::vector<std::size_t> ghost_begin_;  ///< per peer: index of its first ghost here
    std::vector<std::size_t> ghost_count_;  ///< per peer: its ghosts here
    DemExchangeStats stats_;
};

/// The owned grains of every rank gathered on rank 0 in id order (what one rank holds: its
/// grains are in insertion order, which is id order), total forces included; the other ranks
/// get none. Collective.
dem::Particles gather_grains(const dem::System& s);
/// This rank's own grains (not its copies), in its order, as gather_grains lays them out: the
/// rank's piece of a grain frame.
dem::Particles owned_grains(const dem::System& s);
/// The whole system's state on rank 0, as one rank exports it (dem/state.hpp): the owned
/// grains of every rank in id order (one rank's order: insertion order), their contact forces,
/// and every touching contact's springs once, keyed (smaller id, larger id) and sorted, with
/// the lists left to the next build (lists_valid = 0). What a checkpoint on several ranks
/// writes, so that it restarts on any rank count; the other ranks get an empty state.
/// Collective.
dem::SystemState gather_state(const dem::System& s);
/// Per-grain values of the owned grains (`stride` doubles a grain, laid out as s's grains;
/// the copies' are not taken) on rank 0, in id order: gather_grains' order, so value k·stride…
/// belongs to its k-th grain. The other ranks get none. Collective. What follows a divided
/// run's grains into its output and checkpoints (hydrodynamic loads, coupling memory).
std::vector<double> gather_by_id(const dem::System& s, std::span<const double> values, int stride);
/// Every rank's counted contacts (dem::System::contacts) on rank 0, i and j the grains' places
/// in gather_grains' order (j < 0: a wall, −1 − its index). Collective.
std::vector<dem::ContactInfo> gather_contacts(const dem::System& s);

}  // namespace bridgelb::parallel
