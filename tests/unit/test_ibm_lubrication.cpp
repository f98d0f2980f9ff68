// Lubrication correction: the Stokes squeeze-film law below the cut-off, nothing above it.
#include <gtest/gtest.h>

#include <numbers>

#include "bridgelb/ibm/lubrication.hpp"

using namespace bridgelb::ibm;

TEST(IbmLubrication, SqueezeFilmLawAndCutoff) {
    const double mu = 0.1, a = 6.0, v = 1e-3;
    LubricationParams p;
    // two equal spheres: a* = a/2; F = 6π μ a*² v (1/h − 1/h_c)
    const double h = 0.3;
    EXPECT_NEAR(lubrication_force(mu, a, a, h, v, p),
                6 * std::numbers::pi * mu * 9.0 * v * (1 / h - 1 / p.cutoff), 1e-15);
    // sphere–wall uses a* = a: four times the equal-sphere force at the same gap
    EXPECT_NEAR(lubrication_force(mu, a, 0.0, h, v, p) / lubrication_force(mu, a, a, h, v, p), 4.0, 1e-12);
    // continuous (zero) at the cut-off and zero beyond, sign follows the approach speed
    EXPECT_NEAR(lubrication_force(mu, a, a, p.cutoff - 1e-12, v, p), 0.0, 1e-12);
    EXPECT_EQ(lubrication_force(mu, a, a, 5.0, v, p), 0.0);
    EXPECT_LT(lubrication_force(mu, a, a, h, -v, p), 0.0);
    // below h_min the force saturates (finite at contact)
    EXPECT_EQ(lubrication_force(mu, a, a, 0.0, v, p), lubrication_force(mu, a, a, 0.01 * 3.0, v, p));
    // 1/h growth: halving the gap well below h_c nearly doubles the force
    const double f1 = lubrication_force(mu, a, a, 0.1, v, p), f2 = lubrication_force(mu, a, a, 0.05, v, p);
    EXPECT_GT(f2 / f1, 1.9);
}
