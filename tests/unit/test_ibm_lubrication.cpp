// Lubrication correction: the Stokes squeeze-film law below the cut-off, nothing above it; with
// a film offset, the lattice's excess removed up to the range h_r.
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

TEST(IbmLubrication, FilmOffsetRemovesTheExcessUpToTheRange) {
    const double mu = 0.1, a = 6.0, v = 1e-3, k = 6 * std::numbers::pi * mu * 9.0 * v;
    LubricationParams p;
    p.film_offset = 0.07, p.cutoff = 0.5;  // the pair's film gap is h − 0.14 down to 0.5
    const double tail = 1 / p.range - 1 / (p.range - 0.14);
    // between h_c + 2ε and h_r: the law at h minus the law at h − 2ε (negative), zero at h_r
    EXPECT_NEAR(lubrication_force(mu, a, a, 1.0, v, p), k * ((1 - 1 / 0.86) - tail), 1e-15);
    EXPECT_LT(lubrication_force(mu, a, a, 1.0, v, p), 0.0);
    EXPECT_NEAR(lubrication_force(mu, a, a, p.range - 1e-12, v, p), 0.0, 1e-12);
    EXPECT_EQ(lubrication_force(mu, a, a, p.range, v, p), 0.0);
    // below h_c + 2ε the film gap is held at h_c: the added film grows as 1/h
    EXPECT_NEAR(lubrication_force(mu, a, a, 0.3, v, p), k * ((1 / 0.3 - 1 / 0.5) - tail), 1e-15);
    // continuous where the film gap reaches h_c
    EXPECT_NEAR(lubrication_force(mu, a, a, 0.64 - 1e-9, v, p), lubrication_force(mu, a, a, 0.64 + 1e-9, v, p), 1e-9);
    // a wall is one kernel surface: shifted by ε, not 2ε
    const double tail_wall = 1 / p.range - 1 / (p.range - 0.07);
    EXPECT_NEAR(lubrication_force(mu, a, 0.0, 1.0, v, p), 4 * k * ((1 - 1 / 0.93) - tail_wall), 1e-14);
    // no offset: zero from h_c on, as the plain cut-off
    p.film_offset = 0;
    EXPECT_EQ(lubrication_force(mu, a, a, 0.6, v, p), 0.0);
}
