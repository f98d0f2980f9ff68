// The dry DEM's decomposition pieces that need no MPI: ghost grains in a dem::System (not
// integrated, no walls, not in the diagnostics, an owned–ghost pair counted on one side only),
// contact history kept by ids through renumbering, and the blocks of parallel::DemBlocks.
#include <gtest/gtest.h>

#include <algorithm>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"

using namespace bridgelb;
using namespace bridgelb::dem;

namespace {
Species grain() {
    Species s;
    s.name = "g", s.density = 1150, s.youngs_modulus = 1e7, s.poisson_ratio = 0.3;
    s.restitution = 0.5, s.friction = 0.75, s.rolling_friction = 0.75;
    return s;
}

// Two overlapping grains, the second a ghost with the given id.
void touching_pair(System& s, std::int64_t ghost_id) {
    s.add_species(grain());
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::Cdt,
                             CohesionLaw::None};
    s.add_particle(Vec3(0, 0, 0), 0.5e-3, 0, Vec3(0, 0.01, 0));
    ParticleRow g;
    g.x = Vec3(0.95e-3, 0, 0), g.v = Vec3(0, -0.01, 0), g.w = Vec3::Zero();
    g.fext = Vec3::Zero(), g.text = Vec3::Zero();
    g.r = g.r_prog = 0.5e-3, g.m = 1150 * 4.0 / 3.0 * M_PI * std::pow(0.5e-3, 3);
    g.temperature = g.t_active = std::numeric_limits<double>::quiet_NaN();
    g.id = ghost_id, g.active = 1;
    s.add_row(g, true);
}
}  // namespace

TEST(DemGhosts, GhostIsNotIntegratedNorInTheDiagnostics) {
    System s;
    s.params().gravity = Vec3(0, 0, -9.81);
    touching_pair(s, 7);
    s.advance(10, 1e-7);
    const auto& P = s.particles();
    EXPECT_EQ(P.x[1], Vec3(0.95e-3, 0, 0));  // never moved
    EXPECT_EQ(P.v[1], Vec3(0, -0.01, 0));
    EXPECT_LT(P.x[0].x(), 0.0);  // the owned grain is pushed off the ghost
    EXPECT_EQ(s.owned_count(), 1u);
    EXPECT_EQ(s.pair_contacts(), 1u);  // owned id 0 < ghost id 7: counted here
    EXPECT_EQ(s.coordination_sum(), 1u);
    const double m = P.m[0];
    EXPECT_DOUBLE_EQ(s.kinetic_energy(),
                     0.5 * m * P.v[0].squaredNorm() + 0.5 / P.inv_i[0] * P.w[0].squaredNorm());
    EXPECT_EQ(s.contacts().size(), 1u);
}

TEST(DemGhosts, PairOfAGhostWithTheSmallerIdIsCountedOnItsOwnRank) {
    System s;
    s.add_species(grain());
    s.add_particle(Vec3(0, 0, 0), 0.5e-3, 0);                  // id 0
    s.add_particle(Vec3(5e-3, 0, 0), 0.5e-3, 0);               // id 1, far
    s.remove_particles([](std::size_t i) { return i == 0; });  // owned: id 1
    s.particles().x[0] = Vec3(0, 0, 0);
    ParticleRow g = s.row(0);
    g.x = Vec3(0.95e-3, 0, 0), g.id = 0;  // a ghost of the other rank's id 0
    s.add_row(g, true);
    s.compute_forces();
    EXPECT_EQ(s.pair_contacts(), 0u);             // counted on the ghost's own rank
    EXPECT_EQ(s.particles().coordination[0], 1);  // but it acts on the owned grain
    EXPECT_EQ(s.contacts().size(), 0u);
}

TEST(DemGhosts, HistoryIsKeyedByIdsThroughRenumbering) {
    System s, ref;
    s.params().gravity = ref.params().gravity = Vec3::Zero();
    touching_pair(s, 7), touching_pair(ref, 7);
    s.advance(20, 1e-7), ref.advance(20, 1e-7);
    const auto before = s.contact_history();
    ASSERT_EQ(before.size(), 1u);
    EXPECT_GT(before[0].shear.norm(), 0.0);
    // Renumber: drop both and add them back in the other order, carrying the history; the
    // springs must then be bitwise those of the System that kept its order.
    const ParticleRow a = s.row(0), b = s.row(1);
    s.remove_particles([](std::size_t) { return true; });
    s.add_row(b, true), s.add_row(a, false);
    s.carry_history(before);
    s.compute_forces(), ref.compute_forces();
    const auto after = s.contact_history(), want = ref.contact_history();
    ASSERT_EQ(after.size(), 1u);
    ASSERT_EQ(want.size(), 1u);
    const double sgn = after[0].a == want[0].a ? 1.0 : -1.0;
    EXPECT_EQ(sgn * after[0].shear, want[0].shear);
    EXPECT_EQ(sgn * after[0].roll, want[0].roll);
    EXPECT_EQ(s.particles().f[1], ref.particles().f[0]);  // the owned grain's force
}

TEST(DemBlocks, SplitOwnerDistanceAndThinBlocksRefused) {
    using parallel::DemBlocks;
    const auto d = DemBlocks::split(Vec3(0, 0, 0), Vec3(10e-3, 4e-3, 4e-3), 2, {0, 0, 0}, 1e-3);
    EXPECT_EQ(d.grid(), (std::array<int, 3>{2, 1, 1}));  // the least cut area
    EXPECT_EQ(d.owner(Vec3(4.9e-3, 1e-3, 1e-3)), 0);
    EXPECT_EQ(d.owner(Vec3(5.1e-3, 1e-3, 1e-3)), 1);
    EXPECT_EQ(d.owner(Vec3(-1e-3, 1e-3, 9e-3)), 0);  // outside the box: the nearest block
    EXPECT_EQ(d.owner(Vec3(11e-3, 1e-3, 1e-3)), 1);
    EXPECT_NEAR(d.distance(1, Vec3(4.5e-3, 1e-3, 1e-3)), 0.5e-3, 1e-15);
    EXPECT_EQ(d.distance(0, Vec3(4.5e-3, 1e-3, 1e-3)), 0.0);
    EXPECT_EQ(d.distance(0, Vec3(1e-3, 1e-3, 50e-3)), 0.0);  // outer faces extend beyond the box
    try {
        DemBlocks::split(Vec3(0, 0, 0), Vec3(6e-3, 6e-3, 6e-3), 8, {1, 1, 8}, 0.925e-3);
        FAIL() << "a block thinner than the contact range was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--ranks-grid 1x1x8"), std::string::npos) << e.what();
    }
    EXPECT_THROW(DemBlocks::split(Vec3(0, 0, 0), Vec3(6e-3, 6e-3, 6e-3), 7, {0, 0, 0}, 0.925e-3),
                 InputError);  // 7 blocks along one axis: 0.86 mm
    EXPECT_THROW(DemBlocks::split(Vec3(0, 0, 0), Vec3(6e-3, 6e-3, 6e-3), 4, {1, 1, 2}, 0.1e-3),
                 InputError);  // the grid's product is not the rank count
}

// The ranks a block's ghosts and migrants go to: the blocks within the contact range of it, so
// the 26 around it at most while blocks are a range wide, fewer at the box's faces, and more
// when grains have grown past the width the split checked.
TEST(DemBlocks, NeighboursAreTheBlocksWithinTheContactRange) {
    using parallel::DemBlocks;
    // 3×3×3 blocks of 3 mm: the centre block touches all 26 others, a corner block 7.
    const auto d = DemBlocks::split(Vec3(0, 0, 0), Vec3(9e-3, 9e-3, 9e-3), 27, {3, 3, 3}, 1e-3);
    std::vector<int> all;
    for (int r = 0; r < 27; ++r)
        if (r != 13) all.push_back(r);
    EXPECT_EQ(d.neighbours(13, 1e-3), all);
    EXPECT_EQ(d.neighbours(0, 1e-3), (std::vector<int>{1, 3, 4, 9, 10, 12, 13}));
    // 4 slabs of 2.5 mm along x: with a range of 3 mm the next slab but one comes within it.
    const auto s = DemBlocks::split(Vec3(0, 0, 0), Vec3(10e-3, 4e-3, 4e-3), 4, {4, 1, 1}, 1e-3);
    EXPECT_EQ(s.neighbours(0, 1e-3), (std::vector<int>{1}));
    EXPECT_EQ(s.neighbours(1, 1e-3), (std::vector<int>{0, 2}));
    EXPECT_EQ(s.neighbours(0, 3e-3), (std::vector<int>{1, 2}));
    // The relation is symmetric: r lists q exactly when q lists r.
    for (int r = 0; r < 27; ++r)
        for (int q : d.neighbours(r, 1e-3)) {
            const auto back = d.neighbours(q, 1e-3);
            EXPECT_TRUE(std::find(back.begin(), back.end(), r) != back.end()) << r << " " << q;
        }
}

// The blocks of a decomposed lattice in space (what a coupled run divides its grains by): a
// point belongs to the rank holding its cell, the cuts follow the balanced, unequal slabs, and
// distance and neighbours see the unequal widths.
TEST(DemBlocks, LatticeBlocksOwnTheGrainsOfTheirCells) {
    using parallel::DemBlocks;
    constexpr int NX = 30, NY = 8, NZ = 6;
    // Solid in the first 10 planes of x but a corner: the fluid-cell balance cuts x unequally.
    std::vector<std::uint8_t> flags(std::size_t(NX) * NY * NZ, 0);
    for (int z = 0; z < NZ; ++z)
        for (int y = 0; y < NY; ++y)
            for (int x = 0; x < 10; ++x)
                if (y > 1 || z > 1) flags[std::size_t(x + NX * (y + NY * z))] = 1;
    const auto d =
        parallel::Decomposition::balanced({NX, NY, NZ}, {false, false, false}, 3, {3, 1, 1}, flags);
    ASSERT_EQ(d.cuts(0).size(), 4u);
    ASSERT_GT(d.cuts(0)[2] - d.cuts(0)[1], 0);
    ASSERT_NE(d.cuts(0)[1], 10) << "the cuts should be unequal for this test";
    const Vec3 origin(-2e-3, 1e-3, 0.5e-3);
    const double dx = 0.25e-3;
    const auto b = DemBlocks::lattice(d, origin, dx);
    EXPECT_EQ(b.grid(), (std::array<int, 3>{3, 1, 1}));
    for (int z = 0; z < NZ; ++z)
        for (int y = 0; y < NY; ++y)
            for (int x = 0; x < NX; ++x) {
                const Vec3 centre = origin + Vec3(x + 0.5, y + 0.5, z + 0.5) * dx;
                const Vec3 low = origin + Vec3(x + 1e-6, y + 1e-6, z + 1e-6) * dx;
                EXPECT_EQ(b.owner(centre), d.owner(x, y, z)) << x << " " << y << " " << z;
                EXPECT_EQ(b.owner(low), d.owner(x, y, z)) << x << " " << y << " " << z;
            }
    EXPECT_EQ(b.owner(origin + Vec3(-5, 3, 3) * dx), 0);  // beyond the box: the outer blocks
    EXPECT_EQ(b.owner(origin + Vec3(NX + 5, 3, 3) * dx), 2);
    // The middle block spans [cut1, cut2): a point 1.5 cells before cut1 is 1.5 dx away.
    const double c1 = origin.x() + d.cuts(0)[1] * dx;
    EXPECT_NEAR(b.distance(1, Vec3(c1 - 1.5 * dx, 1e-3, 1e-3)), 1.5 * dx, 1e-15);
    EXPECT_EQ(b.distance(0, Vec3(c1 - 1.5 * dx, 1e-3, 1e-3)), 0.0);
    // Neighbours: block 0 reaches block 2 once the range exceeds the middle block's width.
    const double middle = (d.cuts(0)[2] - d.cuts(0)[1]) * dx;
    EXPECT_EQ(b.neighbours(0, 0.5 * middle), (std::vector<int>{1}));
    EXPECT_EQ(b.neighbours(0, 1.01 * middle), (std::vector<int>{1, 2}));
    EXPECT_NE(b.describe().find("3×1×1, cut at x "), std::string::npos) << b.describe();
    // An equal split describes its widths, as before.
    const auto e = DemBlocks::split(Vec3(0, 0, 0), Vec3(10e-3, 4e-3, 4e-3), 2, {2, 1, 1}, 1e-3);
    EXPECT_EQ(e.describe(), "2×1×1, blocks 5 × 4 × 4 mm");
}

// A periodic lattice's blocks join across the seam: a point beyond a periodic face belongs to
// the block of its image, distances are to the nearest image, and the first and last blocks of
// a periodic axis are neighbours (a grain's kernel wraps round to the other side).
TEST(DemBlocks, PeriodicLatticeBlocksJoinAcrossTheSeam) {
    using parallel::DemBlocks;
    constexpr int NX = 24, NY = 8, NZ = 6;
    const std::vector<std::uint8_t> flags(std::size_t(NX) * NY * NZ, 0);
    const auto d =
        parallel::Decomposition::balanced({NX, NY, NZ}, {true, false, false}, 3, {3, 1, 1}, flags);
    ASSERT_EQ(d.cuts(0), (std::vector<int>{0, 8, 16, 24}));
    const Vec3 origin(1e-3, 0, 0);
    const double dx = 0.5e-3, L = NX * dx;
    const auto b = DemBlocks::lattice(d, origin, dx);
    const double y = 2e-3, z = 1e-3;
    // Ownership: the image in the box (a non-periodic axis keeps its outer slabs).
    EXPECT_EQ(b.owner(Vec3(origin.x() + 0.5 * dx, y, z)), 0);
    EXPECT_EQ(b.owner(Vec3(origin.x() - 0.5 * dx, y, z)), 2);      // beyond x_min: the last block
    EXPECT_EQ(b.owner(Vec3(origin.x() + L + 0.5 * dx, y, z)), 0);  // beyond x_max: the first
    EXPECT_EQ(b.owner(Vec3(origin.x() + 10 * dx, -1.0, z)), 1);
    // A point half a cell inside block 2's far face is half a cell from block 0 across the seam,
    // and 7.5 cells from block 1.
    const Vec3 near_seam(origin.x() + L - 0.5 * dx, y, z);
    EXPECT_NEAR(b.distance(0, near_seam), 0.5 * dx, 1e-15);
    EXPECT_NEAR(b.distance(1, near_seam), 7.5 * dx, 1e-15);
    EXPECT_EQ(b.distance(2, near_seam), 0.0);
    // Neighbours: block 0 reaches block 2 across the seam at any range.
    EXPECT_EQ(b.neighbours(0, 0.1 * dx), (std::vector<int>{1, 2}));
    EXPECT_EQ(b.neighbours(2, 0.1 * dx), (std::vector<int>{0, 1}));
    // Without the periodic axis the outer blocks stay apart.
    const auto open =
        parallel::Decomposition::balanced({NX, NY, NZ}, {false, false, false}, 3, {3, 1, 1}, flags);
    const auto c = DemBlocks::lattice(open, origin, dx);
    EXPECT_EQ(c.neighbours(0, 0.1 * dx), (std::vector<int>{1}));
    EXPECT_EQ(c.owner(Vec3(origin.x() - 0.5 * dx, y, z)), 0);
    EXPECT_NEAR(c.distance(0, near_seam), 15.5 * dx, 1e-15);
}
