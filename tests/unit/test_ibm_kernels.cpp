// Unit tests of the immersed-boundary building blocks: delta kernels, markers, forcing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/delta.hpp"
#include "bridgelb/ibm/markers.hpp"

using namespace bridgelb;
using namespace bridgelb::ibm;

TEST(IbmDelta, PartitionOfUnityAndFirstMoment) {
    for (DeltaKernel k : {DeltaKernel::roma3, DeltaKernel::peskin4})
        for (double x = -3.0; x <= 3.0; x += 0.0371) {
            double s0 = 0, s1 = 0;
            const int j0 = stencil_start(k, x);
            for (int j = j0; j < j0 + stencil_width(k); ++j) s0 += delta1d(k, x - j), s1 += (x - j) * delta1d(k, x - j);
            // and nothing outside the stencil
            EXPECT_EQ(delta1d(k, x - (j0 - 1)), 0.0) << delta_kernel_name(k) << " x=" << x;
            EXPECT_EQ(delta1d(k, x - (j0 + stencil_width(k))), 0.0) << delta_kernel_name(k) << " x=" << x;
            EXPECT_NEAR(s0, 1.0, 1e-12) << delta_kernel_name(k) << " x=" << x;
            EXPECT_NEAR(s1, 0.0, 1e-12) << delta_kernel_name(k) << " x=" << x;
        }
    EXPECT_NEAR(roma3(0.0), 2.0 / 3.0, 1e-15);
    EXPECT_NEAR(peskin4(0.0), 0.5, 1e-15);
}

TEST(IbmMarkers, EvenSpacingAndShellVolume) {
    const MarkerShell s = sphere_markers(6.0, 0.3, 1.0);
    EXPECT_NEAR(s.radius, 5.7, 1e-15);
    EXPECT_EQ(int(s.dir.size()), marker_count(5.7));
    // Σ ΔV is the volume of a shell of thickness dx around the marker sphere.
    const double shell = 4.0 / 3.0 * std::numbers::pi * (std::pow(6.2, 3) - std::pow(5.2, 3));
    EXPECT_NEAR(s.volume * s.dir.size(), shell, 1e-9);
    // nearest-neighbour distance ≈ spacing: mean within 20 %, no two markers closer than 0.5 dx
    double mean = 0, dmin = 1e9;
    for (std::size_t i = 0; i < s.dir.size(); ++i) {
        EXPECT_NEAR(norm(s.dir[i]), 1.0, 1e-12);
        double best = 1e9;
        for (std::size_t j = 0; j < s.dir.size(); ++j)
            if (i != j) best = std::min(best, s.radius * norm(s.dir[i] - s.dir[j]));
        mean += best, dmin = std::min(dmin, best);
    }
    mean /= double(s.dir.size());
    EXPECT_GT(mean, 0.8);
    EXPECT_LT(mean, 1.2);
    EXPECT_GT(dmin, 0.5);
    // centroid at the centre (even coverage)
    V3 c{0, 0, 0};
    for (const V3& d : s.dir) c += d;
    EXPECT_LT(norm(c) / double(s.dir.size()), 1e-3);
    EXPECT_THROW(sphere_markers(0.2, 0.3), InputError);
}

namespace {
lbm::Fluid<> quiescent_box(int n) {
    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(1.0 / 6.0);
    fl.initialise(1.0, {0, 0, 0});
    return fl;
}
}  // namespace

TEST(IbmForcing, SpreadForceEqualsMarkerForceAndSlipFalls) {
    for (DeltaKernel k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
        auto fl = quiescent_box(24);
        fl.set_face(lbm::z_lo, lbm::FaceCondition::wall());
        fl.set_face(lbm::z_hi, lbm::FaceCondition::wall());
        ForcingParams p;
        p.kernel = k, p.sweeps = 3, p.measure_slip = true;
        MultiDirectForcing mdf(p);
        // a moving, spinning sphere close to the bottom wall (stencil cut by the wall)
        Body b{{11.3, 12.1, 4.2}, {0.01, -0.004, 0.002}, {0.0, 0.001, 0.0}, 4.0};
        mdf.apply(fl, std::span<const Body>(&b, 1));
        V3 sum{0, 0, 0};
        auto F = fl.force_field();
        for (std::size_t i = 0; i < F.size(); i += 3) sum += V3{F[i], F[i + 1], F[i + 2]};
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(sum[a], mdf.force_on_fluid()[0][a], 1e-13 * std::abs(sum[a]));
        EXPECT_GT(std::abs(sum[0]), 0.0);
        const auto& s = mdf.slip();
        ASSERT_EQ(s.rms.size(), 4u);
        for (int i = 0; i < 3; ++i) EXPECT_LT(s.rms[std::size_t(i) + 1], s.rms[std::size_t(i)]) << delta_kernel_name(k);
        // the fluid reports u = u* + F/(2ρ): after the step the markers move with the body
        // up to the last sweep's residual (first step from rest: no streaming change yet of
        // the moments used by the predictor)
        fl.step();
        EXPECT_LT(s.rms[3], 0.25 * s.rms[0]);
        // a second apply() replaces, not accumulates, the field
        mdf.apply(fl, std::span<const Body>(&b, 1));
        V3 sum2{0, 0, 0};
        for (std::size_t i = 0; i < F.size(); i += 3) sum2 += V3{F[i], F[i + 1], F[i + 2]};
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(sum2[a], mdf.force_on_fluid()[0][a], 1e-13 * std::abs(sum2[a]));
    }
}

TEST(IbmForcing, PredictorMatchesNextStepMoments) {
    // The predictor's u* + F/(2ρ*) must be exactly what the fluid reports after the step.
    auto fl = quiescent_box(16);
    fl.set_face(lbm::y_lo, lbm::FaceCondition::wall());
    fl.set_face(lbm::y_hi, lbm::FaceCondition::wall());
    fl.set_body_force({1e-5, 0, 0});
    ForcingParams p;
    p.sweeps = 2, p.measure_slip = true;
    MultiDirectForcing mdf(p);
    Body b{{7.6, 3.1, 8.0}, {0.0, 0.0, 0.0}, {0, 0, 0}, 2.5};
    for (int n = 0; n < 30; ++n) {
        mdf.apply(fl, std::span<const Body>(&b, 1));
        fl.step();
    }
    // interpolate the fluid's own velocity at the markers and compare with the last slip
    mdf.apply(fl, std::span<const Body>(&b, 1));
    fl.step();
    const MarkerShell sh = sphere_markers(2.5, p.retraction);
    double s2 = 0;
    for (const V3& d : sh.dir) {
        const V3 X = b.x + sh.radius * d;
        V3 u{0, 0, 0};
        double wsum = 0;
        for (int z = int(std::lround(X[2])) - 1; z <= int(std::lround(X[2])) + 1; ++z)
            for (int y = int(std::lround(X[1])) - 1; y <= int(std::lround(X[1])) + 1; ++y)
                for (int x = int(std::lround(X[0])) - 1; x <= int(std::lround(X[0])) + 1; ++x) {
                    const double w = roma3(X[0] - x) * roma3(X[1] - y) * roma3(X[2] - z);
                    if (w == 0 || y < 0 || y >= 16) continue;
                    const auto v = fl.velocity((x + 16) % 16, y, (z + 16) % 16);
                    u += w * V3{v[0], v[1], v[2]};
                    wsum += w;
                }
        u = (1.0 / wsum) * u;
        s2 += dot(u, u);
    }
    EXPECT_NEAR(std::sqrt(s2 / double(sh.dir.size())), mdf.slip().rms[2], 1e-12);
}

TEST(IbmCoupling, InternalMomentumOfUniformFlow) {
    auto fl = quiescent_box(20);
    fl.initialise(1.0, {0.01, -0.02, 0.005});
    Body b{{9.5, 9.5, 9.5}, {0, 0, 0}, {0, 0, 0}, 5.0};
    V3 lin, ang;
    internal_momentum(fl, b, lin, ang);
    const double V = 4.0 / 3.0 * std::numbers::pi * 125.0;
    EXPECT_NEAR(lin[0] / (0.01 * V), 1.0, 0.02);
    EXPECT_NEAR(lin[1] / (-0.02 * V), 1.0, 0.02);
    EXPECT_LT(norm(ang), 1e-12);
}

// The momentum field (j + F/2, written by the kernel) and the 18 post-collision populations
// (Σ cᵢ f*ᵢ − F/2) are the same momentum in exact arithmetic: a sheared, forced flow with a
// wall, a few steps on, gives the same enclosed momenta to rounding, and keeping the field
// leaves the step bitwise as it was.
TEST(IbmCoupling, InternalMomentumFromTheMomentumFieldIsThePopulations) {
    auto with = quiescent_box(20), without = quiescent_box(20);
    with.enable_momentum_field();
    for (auto* fl : {&with, &without}) {
        fl->set_face(lbm::z_lo, lbm::FaceCondition::wall());
        fl->set_face(lbm::z_hi, lbm::FaceCondition::wall());
        fl->initialise([](int, int, int z, double& rho, std::array<double, 3>& u) {
            rho = 1.0 + 0.001 * z, u = {0.002 * z, -0.001 * z, 0.0005};
        });
        fl->enable_force_field();
        auto F = fl->force_field();
        for (std::size_t i = 0; i < F.size(); ++i) F[i] = 1e-5 * std::sin(0.37 * double(i));
        for (int s = 0; s < 3; ++s) fl->step();
    }
    const auto pw = with.raw_populations(), po = without.raw_populations();
    ASSERT_EQ(pw.size(), po.size());
    EXPECT_TRUE(std::equal(pw.begin(), pw.end(), po.begin()));
    for (const Body& b : {Body{{9.3, 10.1, 9.6}, {0, 0, 0}, {0, 0, 0}, 5.0},
                          Body{{9.7, 9.2, 3.1}, {0, 0, 0}, {0, 0, 0}, 4.0}}) {  // cut by the wall
        V3 lf, af, lp, ap;
        internal_momentum(with, b, lf, af);
        internal_momentum(without, b, lp, ap);
        ASSERT_GT(norm(ap), 1e-3);  // sheared: the angular momentum is not trivial
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(lf[a], lp[a], 1e-13 * norm(lp)) << a;
            EXPECT_NEAR(af[a], ap[a], 1e-13 * norm(ap)) << a;
        }
    }
    EXPECT_THROW(with.enable_porous(), InputError);
}

// The sweeps map the marker slip e to (1 − A) e and diverge once an eigenvalue of A passes 2
// (MultiDirectForcing::gain bounds it). Stencils cut by a wall are renormalised over their
// fluid cells and grains in contact share cells, both of which raise A: measured here, a free
// sphere gives 0.53, one pressed 0.3 dx into a wall corner with three neighbours overlapping it
// by 0.3 dx (a cohesive heap on the fracture rim) about 1.0, so the forcing keeps a margin of 2.
TEST(IbmForcing, SweepGainStaysBelowTwoAtWallsAndContacts) {
    const int n = 40;
    auto box = [&](bool corner) {
        auto fl = quiescent_box(n);
        if (corner)
            for (int z = 0; z < n; ++z)
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x)
                        if (z <= 5 || x <= 5) fl.set_solid(x, y, z);
        return fl;
    };
    for (double R : {3.0, 8.0}) {
        auto free_fl = box(false);
        MultiDirectForcing free_mdf;
        Body b{{19.3, 20.1, 19.8}, {0, 0, 0}, {0, 0, 0}, R};
        free_mdf.apply(free_fl, std::span<const Body>(&b, 1));
        EXPECT_NEAR(free_mdf.gain().value, 0.53, 0.03) << R;
        EXPECT_EQ(free_mdf.gain().body, 0);

        auto fl = box(true);
        const double ov = 0.3, c = 5.5 + R - ov;  // solid surface at 5.5
        std::vector<Body> heap{{{c, 20.0, c}, {0, 0, 0}, {0, 0, 0}, R},
                               {{c, 20.0 + 2 * R - ov, c}, {0, 0, 0}, {0, 0, 0}, R},
                               {{c + 2 * R - ov, 20.0, c}, {0, 0, 0}, {0, 0, 0}, R},
                               {{c, 20.0 - 2 * R + ov, c}, {0, 0, 0}, {0, 0, 0}, R}};
        MultiDirectForcing mdf;
        mdf.apply(fl, std::span<const Body>(heap));
        const auto g = mdf.gain();
        EXPECT_GT(g.value, free_mdf.gain().value) << R;
        EXPECT_LT(g.value, 1.5) << R;
        EXPECT_GE(g.body, 0);
    }
}

// The forcing declares its stencil cells as the field's support, so the fluid step reads the
// field there only; the coupled run must be bitwise the one that reads it everywhere.
TEST(IbmForcing, DeclaredSupportStepsBitwiseLikeDense) {
    auto dense = quiescent_box(24), sparse = quiescent_box(24);
    for (auto* f : {&dense, &sparse}) {
        f->set_face(lbm::z_lo, lbm::FaceCondition::wall());
        f->set_face(lbm::z_hi, lbm::FaceCondition::wall());
        f->set_body_force({1e-6, 0, 0});
        for (int x = 0; x < 24; ++x) f->set_solid(x, 3, 2);  // a solid row: plain and other cells
    }
    ForcingParams p;
    p.sweeps = 2;
    MultiDirectForcing md(p), ms(p);
    // a moving, spinning sphere whose stencil crosses block edges and the solid row
    Body b{{11.3, 7.1, 5.2}, {0.05, -0.03, 0.02}, {0.0, 0.001, 0.0}, 3.5};
    for (int n = 0; n < 30; ++n) {
        md.apply(dense, std::span<const Body>(&b, 1));
        (void)dense.force_field();  // write access: this fluid steps dense
        ms.apply(sparse, std::span<const Body>(&b, 1));
        ASSERT_FALSE(dense.force_support_declared());
        ASSERT_TRUE(sparse.force_support_declared()) << n;
        EXPECT_LT(sparse.force_support_blocks(), std::size_t(sparse.grid().cells / 8 / 4));
        dense.step(), sparse.step();
        for (int a = 0; a < 3; ++a) b.x[a] += b.v[a];
    }
    ASSERT_TRUE(dense.check_health().ok);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(md.force_on_fluid()[0][a], ms.force_on_fluid()[0][a]);
    const auto pd = dense.raw_populations(), ps = sparse.raw_populations();
    std::size_t diff = 0;
    for (int q = 0; q < lbm::d3q19::Q; ++q)
        for (int z = 0; z < 24; ++z)
            for (int y = 0; y < 24; ++y)
                for (int x = 0; x < 24; ++x)
                    if (dense.is_fluid(x, y, z)) {
                        const auto s = std::size_t(dense.slot(q, dense.grid().index(x, y, z)));
                        diff += pd[s] != ps[s];
                    }
    EXPECT_EQ(diff, 0u);
}

TEST(IbmForcing, ForeignForceKeepsTheFieldDense) {
    auto fl = quiescent_box(20);
    MultiDirectForcing mdf;
    Body b{{6.3, 6.1, 6.2}, {0.01, 0, 0}, {0, 0, 0}, 3.0};
    fl.enable_force_field();
    fl.force_field()[3 * (15 + 20 * (15 + 20 * 15))] = 1e-6;  // another writer, far away
    mdf.apply(fl, std::span<const Body>(&b, 1));
    EXPECT_FALSE(fl.force_support_declared());
    fl.force_field()[3 * (15 + 20 * (15 + 20 * 15))] = 0.0;  // gone: checked again, declared
    mdf.apply(fl, std::span<const Body>(&b, 1));
    EXPECT_TRUE(fl.force_support_declared());
    const auto v = fl.force_support_version();
    mdf.apply(fl, std::span<const Body>(&b, 1));  // its own declaration: no check needed
    EXPECT_TRUE(fl.force_support_declared());
    EXPECT_NE(fl.force_support_version(), v);
}
