// D3Q19 lattice invariants (Qian et al. 1992): moments of the weights up to fourth order.
#include <gtest/gtest.h>

#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/lbm/grid.hpp"

using namespace bridgelb::lbm;
using namespace bridgelb::lbm::d3q19;

namespace {
int c(int i, int a) { return a == 0 ? cx[i] : (a == 1 ? cy[i] : cz[i]); }
}

TEST(LbmLattice, WeightsSumToOne) {
    double s = 0;
    for (int i = 0; i < Q; ++i) s += w[i];
    EXPECT_NEAR(s, 1.0, 1e-15);
}

TEST(LbmLattice, FirstAndThirdMomentsVanish) {
    for (int a = 0; a < 3; ++a) {
        double s = 0;
        for (int i = 0; i < Q; ++i) s += w[i] * c(i, a);
        EXPECT_NEAR(s, 0.0, 1e-15);
        for (int b = 0; b < 3; ++b)
            for (int g = 0; g < 3; ++g) {
                double t = 0;
                for (int i = 0; i < Q; ++i) t += w[i] * c(i, a) * c(i, b) * c(i, g);
                EXPECT_NEAR(t, 0.0, 1e-15);
            }
    }
}

TEST(LbmLattice, SecondMomentIsIsotropic) {
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double s = 0;
            for (int i = 0; i < Q; ++i) s += w[i] * c(i, a) * c(i, b);
            EXPECT_NEAR(s, a == b ? cs2 : 0.0, 1e-15) << a << b;
        }
}

TEST(LbmLattice, FourthMomentIsIsotropic) {
    // Σ w c_a c_b c_g c_d = c_s⁴ (δ_ab δ_gd + δ_ag δ_bd + δ_ad δ_bg)
    auto d = [](int i, int j) { return i == j ? 1.0 : 0.0; };
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int g = 0; g < 3; ++g)
                for (int e = 0; e < 3; ++e) {
                    double s = 0;
                    for (int i = 0; i < Q; ++i) s += w[i] * c(i, a) * c(i, b) * c(i, g) * c(i, e);
                    const double ref = cs2 * cs2 * (d(a, b) * d(g, e) + d(a, g) * d(b, e) + d(a, e) * d(b, g));
                    EXPECT_NEAR(s, ref, 1e-15) << a << b << g << e;
                }
}

TEST(LbmLattice, OppositesAndDistinctDirections) {
    EXPECT_EQ(opp[0], 0);
    for (int i = 0; i < Q; ++i) {
        EXPECT_EQ(cx[opp[i]], -cx[i]);
        EXPECT_EQ(cy[opp[i]], -cy[i]);
        EXPECT_EQ(cz[opp[i]], -cz[i]);
        EXPECT_EQ(opp[opp[i]], i);
        EXPECT_DOUBLE_EQ(w[opp[i]], w[i]);
        for (int j = 0; j < i; ++j)
            EXPECT_FALSE(cx[i] == cx[j] && cy[i] == cy[j] && cz[i] == cz[j]) << i << " " << j;
        const int n2 = cx[i] * cx[i] + cy[i] * cy[i] + cz[i] * cz[i];
        EXPECT_LE(n2, 2);
        EXPECT_DOUBLE_EQ(w[i], n2 == 0 ? 1.0 / 3 : (n2 == 1 ? 1.0 / 18 : 1.0 / 36));
    }
}

TEST(LbmGrid, IndexIsOneToOneAndAligned) {
    Grid g(5, 4, 3);
    std::vector<int> seen(std::size_t(g.cells), 0);
    for (int z = -1; z <= g.nz; ++z)
        for (int y = -1; y <= g.ny; ++y)
            for (int x = -1; x <= g.nx; ++x) {
                const auto i = g.index(x, y, z);
                ASSERT_GE(i, 0);
                ASSERT_LT(i, g.cells);
                EXPECT_EQ(seen[std::size_t(i)]++, 0);
                EXPECT_EQ(g.index(x, y, z) + g.offset(1, -1, 1), g.index(x + 1, y - 1, z + 1));
            }
    for (int z = 0; z < g.nz; ++z)
        for (int y = 0; y < g.ny; ++y) EXPECT_EQ(g.index(0, y, z) % 8, 0);
    EXPECT_EQ(g.cells % 8, 0);
}
