// Rigid-sphere update with virtual mass (ibm/motion.hpp) and the hydrodynamic radius offset
// (ibm/hydrodynamic_radius.hpp): default C_V rule, its stability margin in the linear model,
// momentum bookkeeping, offset table.
#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/ibm/hydrodynamic_radius.hpp"
#include "bridgelb/ibm/motion.hpp"

using namespace bridgelb::ibm;

TEST(IbmMotion, DefaultVirtualMassRule) {
    EXPECT_NEAR(auto_virtual_mass(0.3), 2.85, 1e-12);
    EXPECT_NEAR(auto_virtual_mass(0.58), 2.71, 1e-12);
    EXPECT_NEAR(auto_virtual_mass(2.0), 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(auto_virtual_mass(4.0), 1.0);
    EXPECT_DOUBLE_EQ(auto_virtual_mass(10.0), 1.0);
    Sphere s;
    s.density = 0.5;
    EXPECT_NEAR(s.cv(), 2.75, 1e-12);  // default: automatic
    s.virtual_mass = 0.0;
    EXPECT_DOUBLE_EQ(s.cv(), 0.0);  // explicit value wins, 0 = none
}

// Linear model of the explicit coupling: F^n = −β m_f ΔU^n. With the default C_V every ratio
// 0.3 … 10 decays for β up to 5.3 (the largest measured, docs/validation/ibm.md), and the
// former C_V = 1 grows at ρ_p/ρ_f = 0.3 for β = 3.5 (d = 8 dx, τ = 0.56).
TEST(IbmMotion, VirtualMassStabilisesTheLinearModel) {
    auto growth = [](double rho, double cv, double beta) {
        Sphere s;
        s.radius = 4, s.density = rho, s.virtual_mass = cv;
        const double mf = s.mass() / rho;
        V3 prev = s.v;
        s.v = {1e-6, 0, 0};
        s.dv_prev = s.v;  // a velocity kick, then the fluid's reaction each step
        for (int n = 0; n < 200; ++n) {
            const double du = s.v[0] - prev[0];
            prev = s.v;
            advance(s, {-beta * mf * du, 0, 0}, {0, 0, 0});
        }
        return std::abs(s.v[0] - prev[0]) / 1e-6;
    };
    for (double rho : {0.3, 0.58, 1.0, 2.0, 10.0}) EXPECT_LT(growth(rho, -1, 5.3), 1e-3) << rho;
    EXPECT_GT(growth(0.3, 1.0, 3.5), 1e3);
}

TEST(IbmMotion, MomentumIncludesTheVirtualMassTerm) {
    Sphere s;
    s.radius = 3, s.density = 0.5;  // C_V = 2.75
    const V3 F{1e-3, -2e-3, 5e-4};
    V3 p0 = s.momentum();
    for (int n = 0; n < 10; ++n) advance(s, F, {0, 0, 0});
    const V3 p1 = s.momentum();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p1[k] - p0[k], 10 * F[k], 1e-12);
}

TEST(IbmHydrodynamicRadius, OffsetTable) {
    EXPECT_DOUBLE_EQ(hydrodynamic_offset(1.0), 0.0);
    EXPECT_DOUBLE_EQ(hydrodynamic_offset(1.5), 0.0);
    EXPECT_NEAR(hydrodynamic_offset(0.65), 0.0225, 1e-12);
    EXPECT_NEAR(hydrodynamic_offset(0.56), 0.0293, 1e-12);
    EXPECT_NEAR(hydrodynamic_offset(0.52), 0.0293, 1e-12);
    EXPECT_NEAR(hydrodynamic_offset(0.592), 0.5 * (0.0293 + 0.0243), 1e-12);
}
