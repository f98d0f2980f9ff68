#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/app/developed_profile.hpp"

// A slot of h cells between walls half a cell outside: the exact discrete solution of the
// 5-point problem with mirror ghosts is the parabola u ∝ y(h − y) at cell centres (the
// Laplacian of a quadratic is exact), so max/mean = 1.5 to round-off.
TEST(DevelopedProfile, SlotIsPlanePoiseuille) {
    const int na = 1, nb = 16;
    std::vector<std::uint8_t> fluid(nb, 1);
    auto u = bridgelb::app::developed_profile(fluid, na, nb, 1.0);
    double mx = *std::max_element(u.begin(), u.end());
    // Discrete: u_j ∝ (j+½)(h − j − ½); mean over cells = (h² − ... )/6: compute exactly.
    double s = 0, m = 0;
    for (int j = 0; j < nb; ++j) {
        double y = j + 0.5, v = y * (nb - y);
        s += v, m = std::max(m, v);
    }
    EXPECT_NEAR(mx, m / (s / nb), 1e-6);
}

TEST(DevelopedProfile, MeanIsExact) {
    const int na = 20, nb = 20;
    std::vector<std::uint8_t> fluid(na * nb, 0);
    for (int b = 0; b < nb; ++b)
        for (int a = 0; a < na; ++a)
            if (std::hypot(a + 0.5 - 10, b + 0.5 - 10) < 9) fluid[a + na * b] = 1;
    auto u = bridgelb::app::developed_profile(fluid, na, nb, 0.05);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < na * nb; ++i)
        if (fluid[i]) sum += u[i], ++n;
        else EXPECT_EQ(u[i], 0.0);
    EXPECT_NEAR(sum / n, 0.05, 1e-12);
    // Near-circular duct: centre/mean close to Hagen–Poiseuille's 2 (staircase walls).
    EXPECT_NEAR(u[10 + na * 10] / 0.05, 2.0, 0.1);
}
