#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/coupling/developed_profile.hpp"

// A wide duct (200 × 16 cells) behaves as a slot away from its short sides. With mirror ghosts
// (u_ghost = −u) the discrete slot solution of u_{j+1} − 2u_j + u_{j−1} = −1 is the quadratic
// u_j = A − (j − c)²/2, c = (h − 1)/2, A = ((c + 1)² + c²)/4 from the ghost condition (its zero
// lies within 1/(8(c + ½)) cells of the halfway wall). The centre column must have that shape.
TEST(DevelopedProfile, WideDuctCentreIsTheDiscreteSlotSolution) {
    const int na = 200, nb = 16;
    std::vector<std::uint8_t> fluid(na * nb, 1);
    auto u = bridgelb::coupling::developed_profile(fluid, na, nb, 1.0);
    const double c = (nb - 1) / 2.0, A = ((c + 1) * (c + 1) + c * c) / 4;
    const int mid = na / 2;
    const double centre = u[mid + na * (nb / 2)];
    for (int j = 0; j < nb; ++j) {
        const double exact = (A - (j - c) * (j - c) / 2) / (A - 0.25 / 2);  // ÷ value at j = nb/2
        EXPECT_NEAR(u[mid + na * j] / centre, exact, 1e-6) << j;
    }
}

TEST(DevelopedProfile, MeanIsExact) {
    const int na = 20, nb = 20;
    std::vector<std::uint8_t> fluid(na * nb, 0);
    for (int b = 0; b < nb; ++b)
        for (int a = 0; a < na; ++a)
            if (std::hypot(a + 0.5 - 10, b + 0.5 - 10) < 9) fluid[a + na * b] = 1;
    auto u = bridgelb::coupling::developed_profile(fluid, na, nb, 0.05);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < na * nb; ++i)
        if (fluid[i])
            sum += u[i], ++n;
        else
            EXPECT_EQ(u[i], 0.0);
    EXPECT_NEAR(sum / n, 0.05, 1e-12);
    // Near-circular duct: centre/mean close to Hagen–Poiseuille's 2 (staircase walls).
    EXPECT_NEAR(u[10 + na * 10] / 0.05, 2.0, 0.1);
}
