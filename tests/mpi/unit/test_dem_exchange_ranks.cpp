// The grains of a decomposed lattice divided between the ranks (parallel::DemExchange with
// the lattice's blocks and a coupling reach): every rank whose cells lie within a grain's
// reach holds the grain (owned or ghost), so per-grain sums over the cells of the ranks
// holding it, completed on its owner (sum_to_owners) and copied back (copy_to_ghosts), are the
// sums over the whole lattice. The cell values are small integers, so the sums are exact and
// compared with ==. Run on 2 and 4 ranks (mpi.unit_np2, mpi.unit_np4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"

using namespace bridgelb;

namespace {

constexpr int NX = 20, NY = 14, NZ = 10;
constexpr double kDx = 1e-3;

dem::Species grain() {
    dem::Species s;
    s.name = "g", s.density = 1150, s.youngs_modulus = 1e7, s.poisson_ratio = 0.3;
    s.restitution = 0.5, s.friction = 0.5, s.rolling_friction = 0.1;
    return s;
}

// The same pseudo-random grains on every rank (a linear congruential sequence), centres
// anywhere in the box, none touching (a jittered grid of 2 mm).
void place_grains(dem::System& s, double radius) {
    s.add_species(grain());
    std::uint64_t state = 12345;
    auto next = [&] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) / double(1ULL << 53);
    };
    for (int k = 0; k < NZ / 2; ++k)
        for (int j = 0; j < NY / 2; ++j)
            for (int i = 0; i < NX / 2; ++i) {
                const Vec3 x = (Vec3(2 * i + 1, 2 * j + 1, 2 * k + 1) +
                                0.9 * Vec3(next() - 0.5, next() - 0.5, next() - 0.5)) *
                               kDx;
                s.add_particle(x, radius, 0);
            }
}

// Σ over the cells of rank `only` (−1: every cell) whose centre lies within reach of x of a
// small integer per cell, and the count of those cells.
std::pair<double, double> kernel_sum(const parallel::Decomposition& d, int only, const Vec3& x,
                                     double reach) {
    double sum = 0, count = 0;
    for (int z = 0; z < NZ; ++z)
        for (int y = 0; y < NY; ++y)
            for (int i = 0; i < NX; ++i) {
                if (only >= 0 && d.owner(i, y, z) != only) continue;
                const Vec3 c = Vec3(i + 0.5, y + 0.5, z + 0.5) * kDx;
                if ((c - x).norm() > reach) continue;
                sum += 1 + (i + 2 * y + 3 * z) % 5, count += 1;
            }
    return {sum, count};
}

struct Divided {
    parallel::Decomposition d;
    dem::System s;
    std::unique_ptr<parallel::DemExchange> ex;
};

// The grains divided by the lattice's blocks, ghosts laid out for `reach`.
void divide(Divided& v, double radius, double reach) {
    const std::vector<std::uint8_t> flags(std::size_t(NX) * NY * NZ, 0);
    v.d = parallel::Decomposition::balanced({NX, NY, NZ}, {false, false, false}, parallel::size(),
                                            {0, 0, 0}, flags);
    const auto blocks = parallel::DemBlocks::lattice(v.d, Vec3::Zero(), kDx);
    place_grains(v.s, radius);
    const int me = parallel::rank();
    const auto& P = v.s.particles();
    v.s.keep_share([&](std::size_t i) { return blocks.owner(P.x[i]) == me; });
    v.ex = std::make_unique<parallel::DemExchange>(blocks, reach);
    v.s.set_exchange(v.ex.get());
    v.ex->migrate(v.s);
}

// Per held grain its sum over this rank's cells; completed on the owners, then copied to the
// ghosts. Returns how many held grains then differ from the whole lattice's sum.
std::int64_t mismatches_after_completion(Divided& v, double reach) {
    const auto& P = v.s.particles();
    const int me = parallel::rank();
    std::vector<double> values(2 * P.size());
    for (std::size_t i = 0; i < P.size(); ++i)
        std::tie(values[2 * i], values[2 * i + 1]) = kernel_sum(v.d, me, P.x[i], reach);
    v.ex->sum_to_owners(v.s, values, 2);
    std::int64_t bad = 0;
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        const auto [sum, count] = kernel_sum(v.d, -1, P.x[i], reach);
        bad += values[2 * i] != sum || values[2 * i + 1] != count;
    }
    v.ex->copy_to_ghosts(v.s, values, 2);
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (!P.ghost[i]) continue;
        const auto [sum, count] = kernel_sum(v.d, -1, P.x[i], reach);
        bad += values[2 * i] != sum || values[2 * i + 1] != count;
    }
    return bad;
}

}  // namespace

TEST(DemExchangeRanks, KernelSumsCompleteOnTheRanksHoldingEachGrain) {
    if (parallel::size() < 2) GTEST_SKIP() << "needs several ranks";
    Divided v;
    const double reach = 1.7 * kDx;  // a kernel 3.4 cells across
    divide(v, 0.2e-3, reach);
    const auto& P = v.s.particles();
    EXPECT_EQ(parallel::sum(std::int64_t(v.s.owned_count())), std::int64_t(NX * NY * NZ / 8));
    EXPECT_GT(parallel::sum(std::int64_t(P.size() - v.s.owned_count())), 0) << "no ghosts at all";
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        const Vec3 c = P.x[i] / kDx;
        EXPECT_EQ(v.d.owner(int(c.x()), int(c.y()), int(c.z())), parallel::rank());
    }
    EXPECT_EQ(parallel::sum(mismatches_after_completion(v, reach)), 0);
}

// The same sums with ghosts laid out for the contact range only (reach 0, small grains):
// grains whose kernel reaches a block that holds no copy of them get incomplete sums, so the
// test above can fail.
TEST(DemExchangeRanks, WithoutTheReachKernelSumsAreIncomplete) {
    if (parallel::size() < 2) GTEST_SKIP() << "needs several ranks";
    Divided v;
    divide(v, 0.05e-3, 0.0);
    EXPECT_GT(parallel::sum(mismatches_after_completion(v, 1.7 * kDx)), 0);
}

// The values must be laid out as the grains of the last migration.
TEST(DemExchangeRanks, ValuesOfAnotherLayoutAreRefused) {
    Divided v;
    divide(v, 0.2e-3, 1.7 * kDx);
    std::vector<double> wrong(3 * v.s.particles().size() + 1);
    EXPECT_THROW(v.ex->sum_to_owners(v.s, wrong, 3), std::logic_error);
    EXPECT_THROW(v.ex->copy_to_ghosts(v.s, wrong, 3), std::logic_error);
}
