// The volume-averaged (porous) formulation of lbm::Fluid (Guo & Zhao 2002): open faces and solid
// flags (velocity inlet, pressure outlet, halfway bounce-back at flagged cells), Darcy drag.
#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/core/error.hpp"
#include "bridgelb/lbm/fluid.hpp"

using namespace bridgelb;

namespace {
double mean_density(const lbm::Fluid<>& fl, int z) {  // over the fluid cells of the plane
    double sum = 0;
    int n = 0;
    for (int y = 0; y < fl.ny(); ++y)
        for (int x = 0; x < fl.nx(); ++x)
            if (fl.is_fluid(x, y, z)) sum += fl.density(x, y, z), ++n;
    return sum / n;
}
}  // namespace

namespace {
// A column with a uniform Darcy resistance K (F = −K U/ε per cell), periodic sides, a velocity
// inlet at z_lo and a pressure outlet at z_hi. Steady state: the mass flux ρU is the same
// through every plane, U = U0 at the inlet, and c_s² dρ/dz = −K U/ε, so the density falls
// by 3 K U/ε per cell.
struct Column {
    int n = 4, nz = 24;
    double eps = 0.6, K = 0.02, U0 = 0.01;
    lbm::Fluid<> fl{n, n, nz};
    Column() {
        fl.set_viscosity(0.1);
        fl.enable_porous();
        fl.set_face(lbm::z_lo, lbm::FaceCondition::velocity({0, 0, U0}));
        fl.set_face(lbm::z_hi, lbm::FaceCondition::pressure(1.0));
        for (auto& e : fl.void_fraction()) e = eps;
        for (auto& k : fl.drag_coefficient()) k = K;
        fl.initialise(1.0, {0, 0, 0});
        for (int s = 0; s < 6000; ++s) fl.step();
    }
};
}  // namespace

TEST(PorousFluid, VelocityInletCarriesItsFluxThroughEveryPlane) {
    Column c;
    const double q0 = c.U0 * c.n * c.n;
    EXPECT_NEAR(c.fl.volume_flux(2, 0), q0, 5e-3 * q0);  // the imposed velocity, at the first cell
    const double m0 = mean_density(c.fl, 0) * c.fl.volume_flux(2, 0);
    for (int z = 1; z < c.nz; ++z)
        EXPECT_NEAR(mean_density(c.fl, z) * c.fl.volume_flux(2, z), m0, 1e-6 * m0)
            << "plane z = " << z;
}

TEST(PorousFluid, PressureDropOfADarcyColumn) {
    Column c;
    // slope between two interior planes, away from the faces' first cell
    const int z0 = 4, z1 = c.nz - 5;
    const double slope = (mean_density(c.fl, z0) - mean_density(c.fl, z1)) / double(z1 - z0);
    double Umean = 0;
    for (int z = z0; z <= z1; ++z)
        Umean += c.fl.volume_flux(2, z) / (c.n * c.n) / double(z1 - z0 + 1);
    const double expected = 3.0 * c.K * Umean / c.eps;
    EXPECT_NEAR(slope, expected, 1e-2 * expected);
    // the pressure face holds the density of the ghost plane, one cell beyond the last
    EXPECT_NEAR(mean_density(c.fl, c.nz - 1), 1.0 + expected, 0.1 * expected);
}

TEST(PorousFluid, SolidFlagsBlockFlow) {
    // A plug of solid cells across half the section: the flux passes the other half only, and
    // no momentum is found in the solid cells.
    const int n = 6, nz = 16;
    lbm::Fluid<> fl(n, n, nz);
    fl.set_viscosity(0.1);
    fl.enable_porous();
    std::vector<std::uint8_t> flags(std::size_t(n) * n * nz, lbm::kFluid);
    for (int y = 0; y < n / 2; ++y)
        for (int x = 0; x < n; ++x) flags[fl.grid().linear(x, y, nz / 2)] = lbm::kSolid;
    fl.set_flags(flags);
    EXPECT_EQ(fl.fluid_cells(), std::int64_t(n) * n * nz - n * n / 2);
    fl.set_face(lbm::y_lo, lbm::FaceCondition::wall()),
        fl.set_face(lbm::y_hi, lbm::FaceCondition::wall());
    fl.set_face(lbm::z_lo, lbm::FaceCondition::velocity({0, 0, 0.01}));
    fl.set_face(lbm::z_hi, lbm::FaceCondition::pressure(1.0));
    fl.initialise(1.0, {0, 0, 0});
    for (int s = 0; s < 4000; ++s) fl.step();
    // y walls (the uniform inlet velocity meets the no-slip walls at the edges, so the inlet
    // plane's flux is not exactly 0.01 n²): the mass flux is the same at the plug and behind it
    auto mass_flux = [&](int z) {  // Σ ρ U_z over the plane's fluid cells
        double m = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const auto l = fl.grid().linear(x, y, z);
                if (fl.is_fluid(x, y, z)) m += fl.density_at(l) * fl.porous_velocity()[3 * l + 2];
            }
        return m;
    };
    EXPECT_NEAR(mass_flux(nz / 2), mass_flux(0), 1e-3 * std::abs(mass_flux(0)));
    EXPECT_NEAR(mass_flux(nz - 2), mass_flux(0), 1e-3 * std::abs(mass_flux(0)));

    for (int x = 0; x < n; ++x) EXPECT_EQ(fl.velocity(x, 0, nz / 2)[2], 0.0);
}

TEST(PorousFluid, PeriodicFaceNeedsPeriodicOpposite) {
    lbm::Fluid<> fl(4, 4, 4);
    fl.enable_porous();
    fl.set_face(lbm::x_lo, lbm::FaceCondition::pressure(1.0));
    fl.initialise(1.0, {0, 0, 0});
    EXPECT_THROW(fl.step(), InputError);
}

#include "bridgelb/rheology/lattice.hpp"

TEST(PorousFluid, UnitVoidFractionIsThePlainFluid) {
    // ε = 1, K = 0: the porous formulation is the plain lattice Boltzmann equation, so the
    // unresolved mode with no grains steps the fluid mode's flow (to round-off), with pressure
    // faces, solid cells and a local (power-law) viscosity.
    auto make = [](bool porous) {
        lbm::Fluid<> fl(6, 12, 5);
        fl.set_viscosity(0.1);
        fl.set_face(lbm::y_lo, lbm::FaceCondition::pressure(1.002));
        fl.set_face(lbm::y_hi, lbm::FaceCondition::pressure(1.0));
        fl.set_face(lbm::z_lo, lbm::FaceCondition::wall()),
            fl.set_face(lbm::z_hi, lbm::FaceCondition::wall());
        for (int x = 2; x < 4; ++x) fl.set_solid(x, 6, 2);
        // interpolated (Bouzidi) links on the obstacle's faces towards ±y
        std::vector<lbm::WallLink> links;
        for (int x = 2; x < 4; ++x)
            links.push_back({x, 5, 2, 3, 0.3}), links.push_back({x, 7, 2, 4, 0.7});
        fl.set_wall_links(links);
        if (porous) fl.enable_porous();
        fl.initialise(1.0, {0, 0, 0});
        fl.reset_local_viscosity(0.1);
        return fl;
    };
    auto a = make(false), b = make(true);
    rheology::LatticeViscosity<rheology::PowerLaw> visc{
        {0.05, 0.5}, rheology::nu_of_tau(0.51), rheology::nu_of_tau(5.0), 1e-12};
    for (int s = 0; s < 400; ++s) a.step(visc), b.step(visc);
    double worst = 0, scale = 0;
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 6; ++x) {
                if (!a.is_fluid(x, y, z)) continue;
                const auto ua = a.velocity(x, y, z), ub = b.velocity(x, y, z);
                for (int k = 0; k < 3; ++k)
                    worst = std::max(worst, std::abs(ua[k] - ub[k])),
                    scale = std::max(scale, std::abs(ua[k]));
            }
    // Round-off only: the two branches order a few operations differently (U = (j + F/2)/(ρ + K/2ε)
    // against (j + F/2)/ρ), so builds with other vector paths (the sanitizer build has no AVX)
    // differ in the last bits of ρ; 1e-10 relative is issue 14's "same solver" gate.
    EXPECT_GT(scale, 1e-5);
    EXPECT_LT(worst, 1e-10 * scale);
    EXPECT_NEAR(a.volume_flux(1, 11), b.volume_flux(1, 11), 1e-10 * std::abs(a.volume_flux(1, 11)));
}

#include "bridgelb/lbm/simd.hpp"

TEST(Simd, StoreXyzInvertsLoadXyz) {
    // The porous kernel writes U with store_xyz and the coupling's force is read with load_xyz.
    double in[24], out[24];
    for (int k = 0; k < 24; ++k) in[k] = 0.5 + k, out[k] = -1;
    lbm::simd::vec8 x, y, z;
    lbm::simd::load_xyz(in, x, y, z);
    for (int j = 0; j < 8; ++j) {
        EXPECT_EQ(x[j], in[3 * j]);
        EXPECT_EQ(y[j], in[3 * j + 1]);
        EXPECT_EQ(z[j], in[3 * j + 2]);
    }
    lbm::simd::store_xyz(out, x, y, z);
    for (int k = 0; k < 24; ++k) EXPECT_EQ(out[k], in[k]) << k;
}
