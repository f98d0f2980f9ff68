// The unresolved coupling with its grains divided between the ranks (unresolved::BlockPlace's
// to_owners / to_ghosts over parallel::DemExchange): each rank holds the grains whose kernel
// reaches its block, sums their kernel cells there, the owner completes the sums and computes
// the loads, and the holders spread the owner's drag. Against one rank coupling every grain on
// the whole lattice (computed on every rank alongside): the grains' loads and the fluid's void
// fraction, drag coefficient and force field at every cell of each block agree to round-off
// (the sums are added in another order). Run on 2 and 4 ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/parallel/field_halo.hpp"
#include "bridgelb/unresolved/coupling.hpp"

using namespace bridgelb;

namespace {

constexpr int NX = 24, NY = 14, NZ = 12;
constexpr double kDx = 1e-3;  // the DEM's metres per lattice cell
constexpr int kGrains = 70;

// A fluid block of the lattice with walls all round (the DEM has no periodic seams), a density
// and a superficial velocity that vary smoothly over the whole lattice.
void make_fluid(lbm::Fluid<double>& f, const std::array<int, 3>& lo) {
    for (int face = 0; face < 6; ++face) {
        lbm::FaceCondition w;
        w.type = lbm::FaceType::wall;
        f.set_face(lbm::Face(face), w);
    }
    f.enable_porous();
    f.initialise([&](int x, int y, int z, double& rho, std::array<double, 3>& u) {
        const double gx = x + lo[0], gy = y + lo[1], gz = z + lo[2];
        rho = 1.0 + 0.01 * std::sin(0.3 * gx + 0.2 * gy) * std::cos(0.25 * gz);
        u = {0.0, 0.0, 0.0};
    });
    const std::int64_t C = f.grid().interior_cells();
    std::vector<double> eps(std::size_t(C), 1.0), K(std::size_t(C), 0.0), U(3 * std::size_t(C));
    for (int z = 0; z < f.nz(); ++z)
        for (int y = 0; y < f.ny(); ++y)
            for (int x = 0; x < f.nx(); ++x) {
                const double gx = x + lo[0], gy = y + lo[1], gz = z + lo[2];
                const std::size_t c = std::size_t(x + f.nx() * (y + std::int64_t(f.ny()) * z));
                U[3 * c] = 0.01 * std::cos(0.2 * gz) + 0.002 * std::sin(0.4 * gy);
                U[3 * c + 1] = 0.005 * std::sin(0.3 * gx);
                U[3 * c + 2] = 0.002 + 0.001 * std::cos(0.5 * gx + 0.3 * gz);
            }
    f.restore_porous(eps, K, U);
}

struct Grains {
    std::vector<Vec3> x, v;  // lattice units
    std::vector<double> d, m;
};

// The same pseudo-random grains on every rank (a linear congruential sequence).
Grains make_grains() {
    Grains g;
    std::uint64_t state = 987654321;
    auto next = [&] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) / double(1ULL << 53);
    };
    for (int i = 0; i < kGrains; ++i) {
        g.x.emplace_back(1 + (NX - 2) * next(), 1 + (NY - 2) * next(), 1 + (NZ - 2) * next());
        g.v.emplace_back(0.004 * (next() - 0.5), 0.004 * (next() - 0.5), 0.004 * (next() - 0.5));
        const double d = 0.6 + 0.6 * next();
        g.d.push_back(d), g.m.push_back(2.5 * std::numbers::pi / 6 * d * d * d);
    }
    return g;
}

}  // namespace

TEST(UnresolvedDivided, LoadsAndFieldsAgreeWithOneRankToRoundOff) {
    if (parallel::size() < 2) GTEST_SKIP() << "needs several ranks";
    const Grains all = make_grains();
    unresolved::CouplingOptions opt;
    opt.kernel_width = 3.0;

    // One rank's coupling of every grain on the whole lattice.
    lbm::Fluid<double> whole(NX, NY, NZ);
    make_fluid(whole, {0, 0, 0});
    unresolved::Coupling one(opt);
    one.before_fluid(whole, unresolved::GrainsView{all.x, all.v, all.d, all.m, {}, {}, {}, {}});
    std::vector<Vec3> f_one(kGrains);
    one.after_fluid(whole, f_one);

    // The lattice's blocks; the grains divided by them, copies wherever a kernel reaches.
    const std::vector<std::uint8_t> flags(std::size_t(NX) * NY * NZ, 0);
    const auto dec = parallel::Decomposition::balanced({NX, NY, NZ}, {false, false, false},
                                                       parallel::size(), {0, 0, 0}, flags);
    const int me = parallel::rank();
    const parallel::Block b = dec.block(me);
    lbm::Fluid<double> block(b.n[0], b.n[1], b.n[2]);
    make_fluid(block, b.lo);
    dem::System s;
    dem::Species sp;
    sp.name = "g", sp.density = 2500, sp.youngs_modulus = 1e7, sp.poisson_ratio = 0.3;
    s.add_species(sp);
    for (int i = 0; i < kGrains; ++i)
        s.add_particle(all.x[std::size_t(i)] * kDx, 0.5 * all.d[std::size_t(i)] * kDx, 0);
    const auto blocks = parallel::DemBlocks::lattice(dec, Vec3::Zero(), kDx);
    s.keep_share([&](std::size_t i) { return blocks.owner(s.particles().x[i]) == me; });
    // A kernel of half-width h cells covers cells whose centres lie within h√3 of the grain.
    parallel::DemExchange ex(blocks, 0.5 * opt.kernel_width * std::sqrt(3.0) * kDx);
    s.set_exchange(&ex);
    ex.migrate(s);

    parallel::FieldHalo halo(dec, me);
    unresolved::BlockPlace place;
    place.global = dec.global(), place.lo = b.lo, place.periodic = dec.periodic(), place.rank = me;
    for (int a = 0; a < 3; ++a) place.cuts[std::size_t(a)] = dec.cuts(a);
    place.global_flags = flags;
    for (int f = 0; f < 6; ++f) place.halo[std::size_t(f)] = halo.has(f);
    place.ghosts = [&](std::span<const double> v, int per_cell) {
        return halo.exchange(v, per_cell);
    };
    place.complete = [](std::span<double> v) { parallel::sum_disjoint(v); };
    place.to_owners = [&](std::span<double> v, int stride) { ex.sum_to_owners(s, v, stride); };
    place.to_ghosts = [&](std::span<double> v, int stride) { ex.copy_to_ghosts(s, v, stride); };
    unresolved::Coupling divided(opt);
    divided.set_block(std::move(place));

    const auto& P = s.particles();
    const std::size_t n = P.size();
    Grains held;
    std::vector<std::uint8_t> ghost(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto id = std::size_t(P.id[i]);
        held.x.push_back(all.x[id]), held.v.push_back(all.v[id]);
        held.d.push_back(all.d[id]), held.m.push_back(all.m[id]);
        ghost[i] = P.ghost[i];
    }
    divided.before_fluid(block,
                         unresolved::GrainsView{held.x, held.v, held.d, held.m, {}, {}, {}, ghost});
    std::vector<Vec3> f_div(n);
    divided.after_fluid(block, f_div);

    double scale = 0;
    for (const Vec3& f : f_one) scale = std::max(scale, f.norm());
    ASSERT_GT(scale, 0.0);
    std::int64_t owned = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (P.ghost[i]) {
            EXPECT_EQ(f_div[i], Vec3::Zero()) << "a copy carries no load";
            continue;
        }
        ++owned;
        EXPECT_LE((f_div[i] - f_one[std::size_t(P.id[i])]).norm(), 1e-12 * scale)
            << "grain " << P.id[i];
        EXPECT_NEAR(divided.grain_eps()[i], one.grain_eps()[std::size_t(P.id[i])], 1e-14);
    }
    EXPECT_EQ(parallel::sum(owned), kGrains);
    EXPECT_GT(parallel::sum(std::int64_t(n) - owned), 0) << "no grain held by two ranks";

    // The block's fields against the whole lattice's at the same cells.
    const auto eps = block.void_fraction(), K = block.drag_coefficient(), F = block.force_field();
    const auto eps1 = whole.void_fraction(), K1 = whole.drag_coefficient(),
               F1 = whole.force_field();
    double kmax = 0, fmax = 0;
    for (double k : K1) kmax = std::max(kmax, std::abs(k));
    for (double f : F1) fmax = std::max(fmax, std::abs(f));
    ASSERT_GT(kmax, 0.0);
    double de = 0, dk = 0, df = 0;
    for (int z = 0; z < b.n[2]; ++z)
        for (int y = 0; y < b.n[1]; ++y)
            for (int x = 0; x < b.n[0]; ++x) {
                const std::size_t c = std::size_t(x + b.n[0] * (y + std::int64_t(b.n[1]) * z));
                const std::size_t g = std::size_t(
                    x + b.lo[0] + NX * (y + b.lo[1] + std::int64_t(NY) * (z + b.lo[2])));
                de = std::max(de, std::abs(eps[c] - eps1[g]));
                dk = std::max(dk, std::abs(K[c] - K1[g]));
                for (int a = 0; a < 3; ++a)
                    df = std::max(df, std::abs(F[3 * c + a] - F1[3 * g + a]));
            }
    EXPECT_LE(de, 1e-14);
    EXPECT_LE(dk, 1e-12 * kmax);
    EXPECT_LE(df, 1e-12 * fmax);
}
