// The frozen configurations of the a-priori drag test (validation/drag_closure.hpp): random
// addition keeps its gaps and walls and reaches the solid fraction it was asked for, bad requests
// are refused with what to change, and the unresolved side refuses a dx that does not divide the
// box.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bridgelb/core/error.hpp"
#include "bridgelb/validation/drag_closure.hpp"

using namespace bridgelb;
using namespace bridgelb::validation::closure;

namespace {

// least surface gap between two grains of c (minimum image on the periodic axes)
double least_gap(const FrozenConfig& c) {
    const auto L = c.box();
    double g = 1e9;
    for (std::size_t i = 0; i < c.x.size(); ++i)
        for (std::size_t j = i + 1; j < c.x.size(); ++j) {
            double r2 = 0;
            for (int a = 0; a < 3; ++a) {
                double d = c.x[i][a] - c.x[j][a];
                if (a < 2 || !c.slot) d -= L[a] * std::round(d / L[a]);
                r2 += d * d;
            }
            g = std::min(g, std::sqrt(r2) - 1.0);
        }
    return g;
}

}  // namespace

TEST(DragClosure, SuspensionKeepsGapsAndSolidFraction) {
    const FrozenConfig c = random_suspension(16, 0.1, 7, 0.15, 3, 6);
    EXPECT_EQ(c.box_b[0] % 6, 0);
    EXPECT_EQ(c.box_b[0], c.box_b[2]);
    EXPECT_GE(int(c.x.size()), 16);
    // within one grain's volume of the request
    const auto L = c.box();
    EXPECT_NEAR(c.solid_fraction(), 0.1, std::numbers::pi / 6 / (L[0] * L[1] * L[2]));
    EXPECT_GE(least_gap(c), 0.15 - 1e-12);
    for (auto& p : c.x)
        for (int a = 0; a < 3; ++a) EXPECT_TRUE(p[a] >= 0 && p[a] < L[a]);
}

TEST(DragClosure, SlotKeepsGrainsOffTheWalls) {
    const FrozenConfig c = random_slot(8, 0.1, 0.5, 3, 0.15, 0.2, 3, 6);
    EXPECT_TRUE(c.slot);
    EXPECT_EQ(c.box_b[2], 6);  // h = 2 d = 6 base lengths
    for (auto& p : c.x) {
        EXPECT_GE(p[2] - 0.5, 0.2 - 1e-12);
        EXPECT_GE(c.box()[2] - p[2] - 0.5, 0.2 - 1e-12);
    }
    EXPECT_GE(least_gap(c), 0.15 - 1e-12);
}

TEST(DragClosure, PackingReachesDenseSolidFractionsWithItsGap) {
    // 0.55 is beyond random addition's ~0.38 jamming limit; with a 0.03 d gap the grown grains
    // are at 0.60, still below random close packing (0.64).
    for (double phi : {0.3, 0.55}) {
        const FrozenConfig c = random_packing(24, phi, 5, 0.03, 3, 6);
        EXPECT_EQ(c.kind, "packing");
        EXPECT_FALSE(c.slot);
        EXPECT_EQ(c.box_b[0] % 6, 0);
        const auto L = c.box();
        EXPECT_NEAR(c.solid_fraction(), phi, std::numbers::pi / 6 / (L[0] * L[1] * L[2]));
        EXPECT_GE(least_gap(c), 0.03 - 1e-9) << "phi " << phi;
        for (auto& p : c.x)
            for (int a = 0; a < 3; ++a) EXPECT_TRUE(p[a] >= 0 && p[a] < L[a]);
    }
    // a seed gives one packing
    const FrozenConfig a = random_packing(24, 0.4, 9), b = random_packing(24, 0.4, 9);
    ASSERT_EQ(a.x.size(), b.x.size());
    for (std::size_t i = 0; i < a.x.size(); ++i) EXPECT_EQ(a.x[i], b.x[i]);
}

TEST(DragClosure, PackingRefusesWhatItCannotReach) {
    try {
        random_packing(24, 0.62, 1);
        FAIL() << "phi = 0.62 accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("0.6"), std::string::npos) << e.what();
    }
    // 0.6 with a 0.1 d gap is 0.80 at the grown diameter: beyond any packing of equal spheres
    try {
        random_packing(24, 0.6, 1, 0.1);
        FAIL() << "phi 0.6 with a 0.1 d gap accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("jammed"), std::string::npos) << e.what();
    }
}

TEST(DragClosure, RefusesWhatRandomAdditionCannotDo) {
    try {
        random_suspension(8, 0.5, 1);
        FAIL() << "phi = 0.5 accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("0.35"), std::string::npos) << e.what();
    }
    try {
        random_slot(8, 0.1, 0.95, 1);
        FAIL() << "d/h = 0.95 with 0.15 d gaps accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("d/h"), std::string::npos) << e.what();
    }
    EXPECT_THROW(random_suspension(0, 0.1, 1), InputError);
}

TEST(DragClosure, UnresolvedRefusesADxThatDoesNotDivideTheBox) {
    FrozenConfig c =
        random_suspension(4, 0.05, 1, 0.15, 3, 3);  // edge a multiple of 3 base lengths only
    UnresolvedSetup s;
    s.base_per_cell = 5;
    ASSERT_NE(c.box_b[0] % 5, 0) << "test assumes an edge that 5 does not divide";
    try {
        unresolved_forces(c, s, FlowParams{});
        FAIL() << "dx = 5 b accepted on an edge of " << c.box_b[0] << " b";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("does not divide"), std::string::npos) << e.what();
    }
}

TEST(DragClosure, CompareGivesRatiosAndCosines) {
    ModeForces r, u;
    r.force = {{2, 0, 0}, {1, 1, 0}};
    u.force = {{1, 0, 0}, {0, 2, 0}};
    const GrainComparison g = compare(r, u);
    ASSERT_EQ(g.ratio.size(), 2u);
    EXPECT_DOUBLE_EQ(g.ratio[0], 0.5);
    EXPECT_NEAR(g.ratio[1], 2 / std::sqrt(2.0), 1e-14);
    EXPECT_DOUBLE_EQ(g.cosine[0], 1.0);
    EXPECT_NEAR(g.cosine[1], 1 / std::sqrt(2.0), 1e-14);
    EXPECT_NEAR(g.total_ratio, 1.0 / 3.0, 1e-14);
}
