// Drag laws, smoothing kernel, porous kernel and the momentum exchange of the unresolved mode.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "bridgelb/core/error.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/unresolved/drag_di_felice.hpp"
#include "bridgelb/unresolved/drag_gidaspow.hpp"
#include "bridgelb/unresolved/drag_law.hpp"
#include "bridgelb/unresolved/drag_schiller_naumann.hpp"
#include "bridgelb/unresolved/options.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/unresolved/smoothing.hpp"

using namespace bridgelb;
using namespace bridgelb::unresolved;

// docs/references.md §4.1 (derived from Di Felice 1994, IJMF 20:153):
// Re_p, chi, eps^-chi at eps = 0.4, 0.5, 0.6, 0.8, 0.9.
struct ChiRow {
    double re, chi, f[5];
};
static const ChiRow kChiTable[] = {
    {0.01, 3.6986, {29.635, 12.983, 6.615, 2.283, 1.477}},
    {0.1, 3.6714, {28.908, 12.741, 6.524, 2.269, 1.472}},
    {1, 3.4890, {24.457, 11.228, 5.943, 2.178, 1.444}},
    {10, 3.1264, {17.543, 8.732, 4.938, 2.009, 1.390}},
    {31.6, 3.0500, {16.358, 8.282, 4.749, 1.975, 1.379}},
    {100, 3.1264, {17.543, 8.732, 4.938, 2.009, 1.390}},
    {1000, 3.4890, {24.457, 11.228, 5.943, 2.178, 1.444}},
    {10000, 3.6714, {28.908, 12.741, 6.524, 2.269, 1.472}},
};
static const double kEps[5] = {0.4, 0.5, 0.6, 0.8, 0.9};

TEST(UnresolvedDrag, DiFeliceChiMatchesReferenceTable) {
    for (const auto& r : kChiTable) {
        // the table rounds χ to 4 decimals and ε^-χ to 3: agree to half a unit of the last digit
        EXPECT_NEAR(di_felice::chi(r.re), r.chi, 0.5e-4) << "Re " << r.re;
        for (int k = 0; k < 5; ++k)
            EXPECT_NEAR(di_felice::voidage_factor(kEps[k], r.re), r.f[k], 0.5e-3) << "Re " << r.re;
    }
}

TEST(UnresolvedDrag, DiFeliceForceIsEq8) {
    // Eq. 8 written out: f = π/8 Cd0 ρ d² ε² |w| w ε^-χ, Re = ρ d ε |w| / μ.
    const double d = 2e-4, eps = 0.7, w = 0.03, rho = 1000, mu = 1e-3;
    const double re = rho * d * eps * w / mu;
    const double f = std::numbers::pi / 8 * di_felice::cd0(re) * rho * d * d * eps * eps * w * w *
                     std::pow(eps, -di_felice::chi(re));
    EXPECT_NEAR(di_felice::coefficient(d, eps, w, rho, mu) * w, f, 1e-12 * f);
}

TEST(UnresolvedDrag, CdMatchesReferenceSingleSphereTable) {
    // docs/references.md §4.2: Re, Cd_SchillerNaumann, Cd_DiFelice(Dallavalle).
    const double t[][3] = {{0.1, 247.4012, 249.9224}, {1, 27.6, 29.4849}, {10, 4.1511, 4.6134},
                           {100, 1.0917, 1.2321}, {500, 0.5627, 0.7135}};
    for (auto& r : t) {
        EXPECT_NEAR(schiller_naumann::cd(r[0]), r[1], 1e-4 * r[1]);
        EXPECT_NEAR(di_felice::cd0(r[0]), r[2], 1e-4 * r[2]);
    }
}

TEST(UnresolvedDrag, GidaspowGivesErgunInAFixedBed) {
    // Fluid balance in a uniform bed: -dp/dx = n f / ε with n = (1-ε)/V_p and interstitial
    // slip U/ε must equal Ergun (docs/references.md §4.3: U = 0.01 m/s → 115.0906 Pa over 0.0156 m).
    const double d = 1e-3, eps = 0.451335, mu = 1.5e-3, rho = 10, U = 0.01, L = 0.0156;
    const double vp = std::numbers::pi / 6 * d * d * d;
    const double b = gidaspow::coefficient(d, eps, U / eps, rho, mu);
    const double dp = (1 - eps) / vp * b * (U / eps) / eps * L;
    EXPECT_NEAR(dp, 115.0906, 1e-3 * 115.0906);
}

TEST(UnresolvedDrag, LawsByName) {
    EXPECT_EQ(drag_law("di-felice"), DragLaw::DiFelice);
    EXPECT_EQ(drag_law("schiller-naumann"), DragLaw::SchillerNaumann);
    EXPECT_EQ(drag_law("gidaspow"), DragLaw::Gidaspow);
    try {
        drag_law("stokes");
        FAIL();
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("unknown drag law 'stokes'"), std::string::npos);
        EXPECT_NE(m.find("di-felice, schiller-naumann, gidaspow"), std::string::npos);
    }
}

TEST(UnresolvedOptions, BadInputIsAnInputError) {
    EXPECT_THROW(make_options("di-felice", 0.5e-3, 1e-3, 1e-4, 0.3, 1.0), InputError);  // width < dx
    EXPECT_THROW(make_options("di-felice", 0, 1e-3, 1e-4, 0.0, 1.0), InputError);       // clamp 0
    EXPECT_THROW(make_options("di-felice", 0, 1e-3, 1e-4, 0.3, 1.2), InputError);       // clamp > 1
    EXPECT_THROW(make_options("di-felice", 0, 1e-3, 1e-4, 0.8, 0.5), InputError);       // min > max
    EXPECT_THROW(make_options("drag", 0, 1e-3, 1e-4, 0.3, 1.0), InputError);
    const auto o = make_options("gidaspow", 0, 1e-3, 2e-3, 0.3, 1.0);
    EXPECT_EQ(o.law, DragLaw::Gidaspow);
    EXPECT_DOUBLE_EQ(o.kernel_width, 4.0);  // 2 d_max / dx
    EXPECT_DOUBLE_EQ(make_options("di-felice", 0, 1e-3, 1e-4, 0.3, 1.0).kernel_width, 3.0);
}

TEST(UnresolvedKernel, WeightsSumToOneEvenAtWalls) {
    KernelDomain dom{12, 10, 9, {true, true, false}, {}};
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    for (int t = 0; t < 50; ++t) {
        const std::array<double, 3> p{12 * u(rng), 10 * u(rng), 2 + 5 * u(rng)};
        std::vector<Weight> w;
        kernel_weights(dom, p, 3.0, w);
        double s = 0;
        for (auto& x : w) {
            s += x.w;
            EXPECT_GE(x.w, 0.0);
            EXPECT_LT(x.cell, 12 * 10 * 9);  // never beyond the closed z faces
        }
        EXPECT_NEAR(s, 1.0, 1e-14);
    }
}

TEST(UnresolvedPorous, UniformFlowAtUniformPorosityIsSteady) {
    // A uniform superficial flow through a uniform porous medium with no drag is an exact
    // steady solution of the Guo–Zhao scheme.
    lbm::Fluid<> fl(6, 5, 4);
    fl.enable_porous();
    std::fill(fl.void_fraction().begin(), fl.void_fraction().end(), 0.6);
    fl.initialise(1.0, {0.01, -0.005, 0.002});
    for (int s = 0; s < 20; ++s) fl.step();
    for (std::int64_t c = 0; c < fl.grid().interior_cells(); ++c) {
        EXPECT_NEAR(fl.porous_velocity()[3 * c], 0.01, 1e-14);
        EXPECT_NEAR(fl.density_at(c), 1.0, 1e-14);
    }
}

TEST(UnresolvedPorous, DarcyDragRelaxesToForceBalance) {
    // Uniform medium, body force G and a uniform implicit drag K U/ε: steady U = G ε / K.
    lbm::Fluid<> fl(4, 4, 4);
    fl.enable_porous();
    const double eps = 0.5, K = 0.8, G = 1e-4;
    std::fill(fl.void_fraction().begin(), fl.void_fraction().end(), eps);
    std::fill(fl.drag_coefficient().begin(), fl.drag_coefficient().end(), K);
    fl.set_body_force({G, 0, 0});
    fl.initialise(1.0, {0, 0, 0});
    for (int s = 0; s < 200; ++s) fl.step();
    EXPECT_NEAR(fl.porous_velocity()[0], G * eps / K, 1e-12);
}

TEST(UnresolvedCoupling, GrainsGainWhatTheFluidLoses) {
    // Random grains in a periodic box with a sheared flow: the coupling forces on the fluid
    // and on the grains add up to zero, and the population momentum changes by exactly the
    // fluid's share.
    lbm::Fluid<> fl(10, 8, 8);
    fl.set_viscosity(0.1);
    fl.initialise(1.0, {0, 0, 0});
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    const int N = 40;
    std::vector<Vec3> x(N), v(N), other(N, Vec3::Zero());  // no other forces
    std::vector<double> d(N, 0.8), m(N);
    for (int i = 0; i < N; ++i) {
        x[i] = Vec3(10 * u(rng), 8 * u(rng), 8 * u(rng));
        v[i] = Vec3(0.02 * (u(rng) - 0.5), 0.02 * (u(rng) - 0.5), 0.02 * (u(rng) - 0.5));
        m[i] = 2.5 * std::numbers::pi / 6 * 0.512;
    }
    Coupling c({DragLaw::DiFelice, 3.0, 0.3, 1.0, true, true, {}});
    std::vector<Vec3> f(N);
    auto p0 = fl.population_momentum();
    for (int s = 0; s < 30; ++s) {
        c.before_fluid(fl, GrainsView{x, v, d, m, {}, other, {}, {}});
        fl.step();
        c.after_fluid(fl, f);
        const Vec3 fx = c.fluid_exchange(fl), gx = c.grain_exchange();
        EXPECT_LT((fx + gx).norm(), 1e-13 * std::max(gx.norm(), 1e-6));
        auto p1 = fl.population_momentum();
        // round-off of summing 640 cells × 19 populations of O(0.1): ~1e-13 absolute
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(p1[a] - p0[a], fx[a], 1e-11);
        p0 = p1;
        for (int i = 0; i < N; ++i) v[i] += f[i] / m[i], x[i] += v[i];
    }
    EXPECT_GT(c.grain_exchange().norm(), 0.0);
}

#include "bridgelb/unresolved/settling.hpp"

TEST(UnresolvedSettling, TerminalVelocitiesOfReferenceTable) {
    // docs/references.md §4.2: quartz (2650) in water (1000, 1e-3 Pa s), g = 9.81:
    // d_mm, u_t Schiller–Naumann, u_t Di Felice (m/s).
    const double t[][3] = {{0.1, 0.00797, 0.00755}, {0.2, 0.02480, 0.02285}, {0.5, 0.07845, 0.07289},
                           {1.0, 0.15510, 0.14230}, {2.0, 0.28347, 0.24538}};
    for (auto& r : t) {
        const double d = r[0] * 1e-3;
        EXPECT_NEAR(settling_slip(DragLaw::DiFelice, d, 2650, 1000, 1e-3, 9.81), r[2], 6e-4 * r[2]) << r[0];
        EXPECT_NEAR(settling_slip(DragLaw::SchillerNaumann, d, 2650, 1000, 1e-3, 9.81), r[1], 6e-4 * r[1]) << r[0];
    }
}

TEST(UnresolvedSettling, DiFeliceImpliedRichardsonZakiExponent) {
    // docs/references.md §4.4, glass (2500) in water: d_mm, n_DiFelice_implied (fit over ε = 0.6–0.95).
    const double t[][2] = {{0.02, 4.668}, {0.1, 4.373}, {0.5, 3.051}, {2, 2.492}};
    for (auto& r : t) {
        const double d = r[0] * 1e-3;
        const double ut = settling_slip(DragLaw::DiFelice, d, 2500, 1000, 1e-3, 9.81);
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        int n = 0;
        for (double e = 0.6; e <= 0.9501; e += 0.05, ++n) {
            const double us = e * settling_slip(DragLaw::DiFelice, d, 2500, 1000, 1e-3, 9.81, e);
            const double x = std::log(e), y = std::log(us / ut);
            sx += x, sy += y, sxx += x * x, sxy += x * y;
        }
        const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        // Our least-squares fit of the balance at ε = 0.60, 0.65, …, 0.95 gives 4.441 (0.1 mm) and
        // 3.133 (0.5 mm): +1.6% and +2.7% above the docs/references.md §4.4 column, whose fit points/weights are
        // not stated. Checked here at the 5% the hindered-settling case uses (not tighter, see
        // docs/validation/unresolved.md).
        EXPECT_NEAR(slope, r[1], 0.05 * r[1]) << r[0];
    }
}

TEST(UnresolvedWallCorrection, ValueAndLimits) {
    // c(g) = 1 + A exp(-g/λ) (wall_correction.hpp): off → 1; touching (g ≤ 0) → 1 + A; one λ
    // away → 1 + A/e; far from walls → 1.
    WallCorrection w;
    EXPECT_EQ(w.factor(0.0), 1.0);
    w.enabled = true, w.amplitude = 2.0, w.range = 0.5;
    EXPECT_DOUBLE_EQ(w.factor(0.0), 3.0);
    EXPECT_DOUBLE_EQ(w.factor(-0.02), 3.0);  // a contact overlap counts as touching
    EXPECT_NEAR(w.factor(0.5), 1.0 + 2.0 / std::numbers::e, 1e-15);
    EXPECT_LT(w.factor(10.0), 1.0 + 1e-8);
    for (double g = 0; g < 3; g += 0.1) EXPECT_GE(w.factor(g), w.factor(g + 0.1));
    // the fitted default
    WallCorrection f;
    f.enabled = true;
    EXPECT_DOUBLE_EQ(f.factor(0.0), 1.0 + WallCorrection::kFittedAmplitude);
    CouplingOptions bad;
    bad.wall.range = 0;
    EXPECT_THROW(validate(bad), InputError);
    bad.wall.range = 1, bad.wall.amplitude = -1;
    EXPECT_THROW(validate(bad), InputError);
}

TEST(UnresolvedWallCorrection, ScalesTheDragOfBothGrainAndFluid) {
    // One fixed grain in a uniform stream: with the correction its drag coefficient β = f/ū (v = 0)
    // is c times the law's (the law is evaluated on the same flow of the first step), and the
    // fluid receives exactly minus the grain's drag.
    auto first_step = [](const CouplingOptions& o, double gap) {
        lbm::Fluid<> fl(8, 8, 8);
        fl.set_viscosity(0.1);
        fl.initialise(1.0, {0.01, 0, 0});
        std::vector<Vec3> x{Vec3(4, 4, 4)}, v{Vec3::Zero()}, f(1);
        std::vector<double> d{0.8}, m{1.0}, g{gap};
        std::vector<std::uint8_t> fixed{1};
        Coupling c(o);
        c.before_fluid(fl, GrainsView{x, v, d, m, fixed, {}, g, {}});
        fl.step();
        c.after_fluid(fl, f);
        EXPECT_LT((c.fluid_exchange(fl) + c.grain_exchange()).norm(), 1e-14);
        return c.grain_drag()[0][0] / c.grain_fluid_velocity()[0][0];
    };
    CouplingOptions off, on;
    on.pressure_force = off.pressure_force = false, on.viscous_force = off.viscous_force = false;
    on.wall.enabled = true, on.wall.amplitude = 1.5, on.wall.range = 0.25;
    const double b0 = first_step(off, 0.0), b1 = first_step(on, 0.0), far = first_step(on, 20.0);
    EXPECT_GT(b0, 0.0);
    EXPECT_NEAR(b1 / b0, 2.5, 1e-12);   // c(0) = 1 + 1.5
    EXPECT_NEAR(far / b0, 1.0, 1e-12);  // c(20 d) = 1 + 1.5 e^-80
}
