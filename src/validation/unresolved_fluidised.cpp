// ergun-fluidised: the second half of docs/references.md §4.3 — free grains on a distributor, fed
// through a velocity inlet, with a pressure outlet at the top. Below minimum fluidisation the
// bed is fixed and ΔP follows Ergun; above it the bed is carried by the fluid and ΔP levels
// off at its buoyant weight per area, (1 − ε)(ρ_p − ρ_f) g L.
//
// Regime. CFDEM's ErgunTestMPI fluid (ρ_f = 10 kg/m³, ν = 1.5e-4 m²/s, a gas-like density
// ratio of 200) cannot carry that plateau on a weakly compressible lattice: 167 Pa is
// Δρ/ρ = 3ΔP/(ρ_f (dx/dt)²) ≈ 90 at dx = 1.2 mm and τ = 1 (a first attempt gave nonsense).
// So the bed keeps §4.3's grains and geometry (d = 1 mm, ρ_p = 2000 kg/m³, ε = 0.451335,
// L = 15.6 mm, the same grain count per area) in a liquid, ρ_f = 1000 kg/m³ and
// ν = 4.5e-5 m²/s, chosen so that the plateau, 84.2 Pa, is Δρ/ρ ≈ 5% at τ = 0.55. The
// pressure needs ~450 ν* (1 − ε)²(L/d)²/ε³ ≈ 6000 steps to diffuse through the bed at
// this τ; each velocity step is held until ΔP is steady. Velocities are in units of the Ergun
// U_mf of the initial packing (2.44e-4 m/s): 0.5 (fixed bed), 1.5 and 2 (fluidised; tested,
// within 10% of the bed weight). Contacts: Hertz Y = 1e5 Pa (soft, for DEM substeps; the
// plateau is the bed's weight and does not depend on the stiffness), ν_p = 0.45, e = 0.3,
// μ = 0.5 as CFDEM's. Drag law gidaspow (Ergun-based in dense beds), as in the fixed-bed
// half. Column walls: halfway bounce-back for the fluid, box walls for the DEM (the DEM has
// no periodic contacts); the distributor is a DEM wall 4 cells above the fluid inlet, which
// sits in a grain-free plenum. Runtime: minutes, not in CI (docs/validation/unresolved.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/geometry/sdf.hpp"
#include "bridgelb/units/converter.hpp"
#include "bridgelb/unresolved/cfd_dem.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

constexpr double kD = 1e-3, kEps = 0.451335, kNu = 4.5e-5, kRhoF = 1000, kRhoP = 2000, kL = 0.0156, kG = 9.81;

double ergun_dp(double U, double eps, double L) {
    const double mu = kNu * kRhoF;
    return L * (150 * mu * (1 - eps) * (1 - eps) * U / (eps * eps * eps * kD * kD) +
                1.75 * (1 - eps) * kRhoF * U * U / (eps * eps * eps * kD));
}

validation::Result run() {
    const double dx = 1.2e-3;
    const int nx = 6, ny = 6, nz = 44;
    // a plenum of plain fluid below the distributor: the velocity inlet must not sit inside the
    // bed, where the pressure gradient per cell is ~35 times the lattice velocity and the face's
    // density extrapolation would decide the flux (it let 3x the imposed flux in)
    const int plenum = 4;
    const double A = nx * ny * dx * dx;
    const double vp = M_PI / 6 * kD * kD * kD;
    const int N = int(std::lround((1 - kEps) * kL * A / vp));  // same bed mass per area as §4.3
    const double plateau = N * vp * (kRhoP - kRhoF) * kG / A;   // 167.09 Pa up to the rounding of N
    units::ConverterInput ci;
    const double u_mf = (kRhoP - kRhoF) * kG * kD * kD * kEps * kEps * kEps / (150 * kNu * kRhoF * (1 - kEps));
    ci.dx = dx, ci.density = kRhoF, ci.viscosity = kNu * kRhoF, ci.velocity = 2 * u_mf, ci.length = kD;
    ci.target_tau = 0.55;
    units::Converter conv(ci);

    lbm::Fluid<> fl(nx, ny, nz);
    fl.set_viscosity(conv.lattice_viscosity());
    for (auto f : {lbm::x_lo, lbm::x_hi, lbm::y_lo, lbm::y_hi}) fl.set_face(f, lbm::FaceCondition::wall());
    fl.set_face(lbm::z_lo, lbm::FaceCondition::velocity({0, 0, 0}));
    fl.set_face(lbm::z_hi, lbm::FaceCondition::pressure(1.0));

    dem::Params prm;
    prm.gravity = Vec3(0, 0, -kG);
    dem::System sys(prm);
    dem::Species sp;
    sp.name = "glass", sp.density = kRhoP, sp.youngs_modulus = 1e5, sp.poisson_ratio = 0.45;
    sp.restitution = 0.3, sp.friction = 0.5;
    const int s = sys.add_species(sp);
    sys.add_wall(geometry::make_box(Vec3(0, 0, plenum * dx), Vec3(nx * dx, ny * dx, nz * dx)));
    // grains on a loose jittered lattice in the lower part of the column, falling onto the bottom
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jit(-0.05, 0.05);
    const double a = 1.05 * kD;
    const int per = int(std::floor(nx * dx / a));
    for (int k = 0, placed = 0; placed < N; ++k)
        for (int j = 0; j < per && placed < N; ++j)
            for (int i = 0; i < per && placed < N; ++i, ++placed)
                sys.add_particle(Vec3((i + 0.5 + jit(rng)) * a, (j + 0.5 + jit(rng)) * a, plenum * dx + (k + 0.5) * a),
                                 0.5 * kD, s);
    const double t_r = sys.time_step_report().rayleigh;
    const int nsub = int(std::ceil(conv.dt() / (0.2 * t_r)));

    unresolved::CouplingOptions o;
    o.law = unresolved::DragLaw::Gidaspow;
    o.kernel_width = 3.0;
    unresolved::CfdDem cd(fl, sys, conv, o, Vec3::Zero(), nsub);
    cd.set_mean_pressure_gradient(Vec3(0, 0, -kRhoF * kG));  // the lattice carries p − ρ_f g·x
    fl.initialise(1.0, {0, 0, 0});

    std::ofstream csv, series;
    const std::string dir = validation::output_dir();
    if (!dir.empty()) {
        csv.open(dir + "/unresolved-fluidised.csv");
        csv << "U_m_s,dP_Pa,dP_ergun_at_bed_eps_Pa,bed_eps,bed_height_m,plateau_Pa\n";
        series.open(dir + "/unresolved-fluidised-series.csv");
        series << "t_s,U_m_s,dP_Pa\n";
    }
    const int z_top = nz - 2;
    auto mean_density = [&](int z) {  // over the fluid cells of the plane
        double sum = 0;
        int cells = 0;
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x)
                if (fl.is_fluid(x, y, z)) sum += fl.density(x, y, z), ++cells;
        return sum / std::max(cells, 1);
    };
    auto pressure_drop = [&] {
        return conv.lattice_density_to_pressure(mean_density(plenum - 1)) -
               conv.lattice_density_to_pressure(mean_density(z_top));
    };
    auto bed = [&](double& eps, double& height) {
        // bed surface: the height below which 99% of the grains lie; ε over that height
        std::vector<double> zs;
        for (auto& x : sys.particles().x) zs.push_back(x[2]);
        std::sort(zs.begin(), zs.end());
        height = zs[std::size_t(0.99 * (zs.size() - 1))] + 0.5 * kD - plenum * dx;
        eps = 1 - N * vp / (A * height);
    };
    // settle (no flow), then the velocity steps, each held until ΔP is steady
    const int settle_steps = int(std::ceil(0.5 / conv.dt()));
    for (int k = 0; k < settle_steps; ++k) cd.step();
    const double Us[] = {0.5 * u_mf, 1.5 * u_mf, 2.0 * u_mf};
    const int window = 1000, max_steps = 40000;
    double worst = 0, t = settle_steps * conv.dt();
    nlohmann::json rows = nlohmann::json::array();
    for (double U : Us) {
        fl.set_face(lbm::z_lo, lbm::FaceCondition::velocity({0, 0, conv.to_lattice_velocity(U)}));
        double sum = 0, se = 0, sh = 0, last = -1;
        int nav = 0, k = 0;
        for (; k < max_steps; ++k, t += conv.dt()) {
            cd.step();
            const double dp = pressure_drop();
            if (series && k % 50 == 0) series << fmt::format("{:.5g},{:.5g},{:.6g}\n", t, U, dp);
            if (k % window == window - 1) {  // mean over this window vs the last
                const double m = sum / std::max(nav, 1);
                if (last > 0 && std::abs(m - last) < 0.005 * std::abs(m) && k > 4 * window) break;
                last = m;
                sum = 0, se = 0, sh = 0, nav = 0;
            }
            double e, h;
            bed(e, h);
            sum += dp, se += e, sh += h, ++nav;
        }
        const double dp = sum / nav, eps = se / nav, h = sh / nav;
        double fz = 0;  // share of the bed's buoyant weight the fluid carries
        for (auto& f : cd.hydro_force_si()) fz += f[2];
        const double support = fz / (N * vp * kRhoP * kG);
        const double u_in = conv.to_si_velocity(fl.volume_flux(2, 0) / (nx * ny));
        fmt::print(stderr, "  support {:.3f} of the weight, inlet-plane U {:.5f} m/s, top U {:.5f}\n", support, u_in,
                   conv.to_si_velocity(fl.volume_flux(2, z_top) / (nx * ny)));
        const double dpe = ergun_dp(U, eps, h);
        const bool fluidised = U > u_mf;
        nlohmann::json row{{"U", U}, {"U_over_Umf", U / u_mf}, {"steps", k + 1}, {"dP", dp}, {"dP_ergun_at_bed_eps", dpe}, {"bed_eps", eps}, {"bed_height", h},
                           {"regime", fluidised ? "fluidised" : "fixed"}};
        if (fluidised) {
            const double err = std::abs(dp - plateau) / plateau;
            worst = std::max(worst, err);
            row["rel_error_vs_plateau"] = err;
        }
        rows.push_back(row);
        if (csv) csv << fmt::format("{},{:.6g},{:.6g},{:.5f},{:.6g},{:.6g}\n", U, dp, dpe, eps, h, plateau);
        fmt::print(stderr, "U = {:.3g} m/s ({:.2f} U_mf, {} steps): dP = {:.2f} Pa (plateau {:.2f}, Ergun at bed eps {:.3f}: {:.2f}), bed {:.2f} mm\n",
                   U, U / u_mf, k + 1, dp, plateau, eps, dpe, 1e3 * h);
    }
    validation::Result r;
    r.name = "ergun-fluidised";
    r.quantity = "largest relative deviation of the fluidised-bed pressure drop from the bed weight, U = 1.5, 2 U_mf";
    r.value = worst, r.reference = plateau, r.rel_error = worst, r.tolerance = 0.10;
    r.pass = worst <= r.tolerance;
    r.source = "bed weight (1-eps)(rho_p-rho_f) g L (84.2 Pa here; 167.09 Pa at CFDEM's gas density); docs/references.md §4.3";
    r.extra["points"] = rows;
    r.extra["grains"] = N;
    r.extra["dem_substeps"] = nsub;
    r.extra["u_mf"] = u_mf;
    r.extra["tau"] = 0.5 + 3 * conv.lattice_viscosity();
    r.extra["plateau_lattice_density_ratio"] = conv.pressure_to_lattice_density(plateau) - 1;
    return r;
}

BRIDGELB_VALIDATION("ergun-fluidised",
                    "free grains, velocity inlet: pressure drop levels off at the bed weight (docs/references.md §4.3)", run);
}  // namespace
