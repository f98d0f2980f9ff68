// Validation: Stokes flow through a simple-cubic array of fixed spheres resolved by the
// immersed boundary (one sphere in a periodic box of edge L), dimensionless drag
// K = F/(6π μ a U) against Zick & Homsy (1982), J. Fluid Mech. 115:13, Table 2:
//   c = 0.064 → K = 2.810,  c = 0.125 → K = 4.292,  c = 0.216 → K = 7.442
// (the Sangani & Acrivos 1982 series agrees to 4 digits at these c).
// Conventions (as waLBerla's SC-array test): the whole box is driven by a body-force density g
// (the IB fluid fills the sphere too), so at steady state the force on the sphere is
// F = g L³ = −Σ F_m ΔV_m; U is the superficial velocity Σ (1 − φ) u_x / L³ (φ the cell solid
// fraction); a = d/2 is the nominal radius; the markers are retracted by the default r_d =
// 0.39 dx, calibrated once on the c = 0.125, d ≈ 16 case (sphere-array-retraction, as Breugem
// 2012 does) and kept for every other case; μ = ρ ν with ρ = 1. The box edge is the
// integer L nearest d_nominal/χ, χ = (c/c_max)^{1/3}, and d = χ L exactly (≈ d_nominal).
// Gate: d ≈ 16 dx within 4 %; d ≈ 8 and 12 dx reported for convergence.
#include <cmath>
#include <fstream>
#include <numbers>

#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

struct ArrayRun {
    int L = 0;
    double d = 0, K = 0, K_flux = 0, slip = 0;
    long long steps = 0;
};

ArrayRun run_array(double c, double d_nominal, double tau, int sweeps = 2, double retraction = ibm::ForcingParams{}.retraction) {
    const double chi = std::cbrt(c / (std::numbers::pi / 6.0));
    ArrayRun r;
    r.L = int(std::lround(d_nominal / chi));
    r.d = chi * r.L;
    const int L = r.L;
    const double nu = (tau - 0.5) / 3.0, a = 0.5 * r.d;
    lbm::Fluid<> fl(L, L, L);
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    const double g = 1e-6;
    fl.set_body_force({g, 0, 0});
    fl.initialise(1.0, {0, 0, 0});
    ibm::ForcingParams p;
    p.measure_slip = true;
    p.sweeps = sweeps;
    p.retraction = retraction;
    ibm::MultiDirectForcing mdf(p);
    const ibm::Body b{{0.5 * (L - 1), 0.5 * (L - 1), 0.5 * (L - 1)}, {0, 0, 0}, {0, 0, 0}, a};
    std::vector<double> phi(std::size_t(L) * L * L), u(3 * phi.size());
    ibm::fill_solid_fraction(fl, std::span<const ibm::Body>(&b, 1), phi);
    double U_prev = 0;
    const int chunk = 200;
    for (long long n = 0; n < 200000; n += chunk) {
        for (int k = 0; k < chunk; ++k) {
            mdf.apply(fl, std::span<const ibm::Body>(&b, 1));
            fl.step();
        }
        r.steps = n + chunk;
        fl.fill_velocity(u);
        double U = 0, Uall = 0;
        for (std::size_t i = 0; i < phi.size(); ++i) U += (1 - phi[i]) * u[3 * i], Uall += u[3 * i];
        U /= double(phi.size()), Uall /= double(phi.size());
        const double F = g * double(phi.size());
        r.K = F / (6 * std::numbers::pi * nu * a * U);
        r.K_flux = F / (6 * std::numbers::pi * nu * a * Uall);
        r.slip = mdf.slip().rms.back();
        if (std::abs(U - U_prev) < 1e-6 * std::abs(U)) break;  // K to ~5 digits
        U_prev = U;
    }
    return r;
}

validation::Result sphere_array_drag() {
    const double cs[3] = {0.064, 0.125, 0.216};
    const double Kzh[3] = {2.810, 4.292, 7.442};
    const double tau = 1.0;
    nlohmann::json series = nlohmann::json::array();
    double worst = 0;
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-sphere-array-drag.csv");
        csv << "d_nominal,c,L,d,K,K_all_cells,K_ZickHomsy,rel_error,steps\n";
    }
    for (double dn : {8.0, 12.0, 16.0})
        for (int i = 0; i < 3; ++i) {
            const ArrayRun r = run_array(cs[i], dn, tau);
            const double e = r.K / Kzh[i] - 1.0;
            if (dn == 16.0) worst = std::max(worst, std::abs(e));
            series.push_back({{"d_nominal", dn}, {"c", cs[i]}, {"L", r.L}, {"d", r.d}, {"K", r.K},
                              {"K_all_cells_U", r.K_flux}, {"K_ZickHomsy", Kzh[i]}, {"rel_error", e},
                              {"marker_slip_rms", r.slip}, {"steps", r.steps}});
            if (csv) csv << dn << "," << cs[i] << "," << r.L << "," << r.d << "," << r.K << "," << r.K_flux << ","
                         << Kzh[i] << "," << e << "," << r.steps << "\n";
        }
    auto res = validation::compare("sphere-array-drag",
                                   "max |K/K_ZH − 1| over c = 0.064, 0.125, 0.216 at d ≈ 16 dx", worst, 0.0, 0.04,
                                   "Zick & Homsy 1982, J. Fluid Mech. 115:13, Table 2 (SC array): K = 2.810, "
                                   "4.292, 7.442");
    res.extra["runs"] = series;
    res.extra["tau"] = tau;
    res.extra["collision"] = "TRT, magic 3/16";
    res.extra["forcing"] = "multi-direct, 2 sweeps, Roma 3-point delta";
    res.extra["retraction_dx"] = ibm::ForcingParams{}.retraction;
    res.extra["radius"] = "nominal a = d/2; retraction calibrated on c = 0.125, d = 16 (sphere-array-retraction)";
    res.extra["force_convention"] = "F = g L^3 (whole box forced, F = -sum F_m dV_m at steady state)";
    res.extra["velocity_convention"] = "superficial U = sum (1 - phi) u_x / L^3";
    return res;
}

// marker-slip: the same Stokes array (d ≈ 8 dx, c = 0.064) run to steady state with N_s = 1, 2,
// 3 forcing sweeps; the rms residual slip |U_m − U_b| at the markers after the forcing of the
// last step, relative to the superficial velocity, must fall monotonically with N_s (Wang, Fan
// & Luo 2008, Int. J. Multiphase Flow 34:283; Breugem 2012). K is reported for each N_s.
validation::Result marker_slip() {
    nlohmann::json series = nlohmann::json::array();
    std::vector<double> slip;
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-marker-slip.csv");
        csv << "sweeps,slip_rms_over_U,K\n";
    }
    for (int ns = 1; ns <= 3; ++ns) {
        const ArrayRun r = run_array(0.064, 8.0, 1.0, ns);
        // superficial velocity back from K: U = F / (6π ν a K)
        const double Us = 1e-6 * r.L * r.L * r.L / (6 * std::numbers::pi * (0.5 / 3.0) * 0.5 * r.d * r.K);
        slip.push_back(r.slip / Us);
        series.push_back({{"sweeps", ns}, {"slip_rms", r.slip}, {"slip_rms_over_U", r.slip / Us}, {"K", r.K},
                          {"steps", r.steps}});
        if (csv) csv << ns << "," << r.slip / Us << "," << r.K << "\n";
    }
    const bool monotone = slip[1] < slip[0] && slip[2] < slip[1];
    validation::Result res;
    res.name = "marker-slip";
    res.quantity = "rms marker slip / U after N_s = 3 sweeps (pass: slip falls monotonically with N_s)";
    res.value = slip[2];
    res.reference = 0;
    res.rel_error = monotone ? 0.0 : 1.0;
    res.tolerance = 0;
    res.pass = monotone;
    res.source = "multi-direct forcing: Wang, Fan & Luo 2008, Int. J. Multiphase Flow 34:283; Breugem 2012";
    res.extra["runs"] = series;
    res.extra["case"] = "SC array c = 0.064, d ~ 8 dx, tau = 1, steady state";
    return res;
}

// sphere-array-retraction: the calibration of the marker retraction r_d (Breugem 2012, J.
// Comput. Phys. 231:4469, §3: r_d is chosen once on a reference case and then kept). Reference
// case: the SC array at c = 0.125, d ≈ 16 dx, τ = 1, 2 sweeps. Secant iteration on r_d until
// |K/K_ZH − 1| < 0.1 %, starting from 0.3 and 0.5 dx. Pass: it converged and the default
// ForcingParams::retraction is that root to ±0.01 dx (so a change of the forcing or the
// lattice that moves the root shows up here). The other eight array runs of
// sphere-array-drag are the test of the calibrated value.
validation::Result sphere_array_retraction() {
    const double c = 0.125, Kzh = 4.292;
    nlohmann::json series = nlohmann::json::array();
    double r0 = 0.3, r1 = 0.5;
    double e0 = run_array(c, 16.0, 1.0, 2, r0).K / Kzh - 1.0;
    series.push_back({{"retraction", r0}, {"rel_error", e0}});
    double e1 = run_array(c, 16.0, 1.0, 2, r1).K / Kzh - 1.0;
    series.push_back({{"retraction", r1}, {"rel_error", e1}});
    bool converged = false;
    for (int it = 0; it < 4 && !converged; ++it) {
        const double r2 = r1 - e1 * (r1 - r0) / (e1 - e0);
        const double e2 = run_array(c, 16.0, 1.0, 2, r2).K / Kzh - 1.0;
        series.push_back({{"retraction", r2}, {"rel_error", e2}});
        r0 = r1, e0 = e1, r1 = r2, e1 = e2;
        converged = std::abs(e2) < 1e-3;
    }
    const double def = ibm::ForcingParams{}.retraction;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        std::ofstream csv(dir + "/ibm-sphere-array-retraction.csv");
        csv << "retraction_dx,rel_error\n";
        for (auto& it : series) csv << it["retraction"].get<double>() << "," << it["rel_error"].get<double>() << "\n";
    }
    validation::Result res;
    res.name = "sphere-array-retraction";
    res.quantity = "retraction r_d (dx) giving K = K_ZH at c = 0.125, d ≈ 16 dx (pass: converged, default within 0.01)";
    res.value = r1;
    res.reference = def;
    res.rel_error = std::abs(r1 - def);
    res.tolerance = 0.01;
    res.pass = converged && std::abs(r1 - def) <= 0.01;
    res.source = "calibration as Breugem 2012, J. Comput. Phys. 231:4469 §3; K_ZH: Zick & Homsy 1982 Table 2";
    res.extra["iterations"] = series;
    res.extra["default_retraction"] = def;
    return res;
}

// sphere-array-tau (diagnostic, reported, not gated): the retraction was calibrated at τ = 1;
// the settling sphere runs at τ = 0.624, the light sphere at 0.56 and the lubrication test at
// 0.65. The effective radius of
// an IB sphere depends on τ through the Guo-forced velocity the markers see, so K of the SC
// array c = 0.125 at d ≈ 12 dx (L = 19) is measured at τ = 0.56, 0.624, 0.65 and 1 with the default
// r_d; the spread is what a fixed r_d costs at other relaxation times.
validation::Result sphere_array_tau() {
    const double c = 0.125, Kzh = 4.292;
    nlohmann::json series = nlohmann::json::array();
    double worst = 0;
    for (double tau : {0.56, 0.624, 0.65, 1.0}) {
        const ArrayRun r = run_array(c, 12.0, tau);
        worst = std::max(worst, std::abs(r.K / Kzh - 1));
        series.push_back({{"tau", tau}, {"K", r.K}, {"rel_error", r.K / Kzh - 1}, {"steps", r.steps}, {"L", r.L}});
    }
    validation::Result res;
    res.name = "sphere-array-tau";
    res.quantity = "max |K/K_ZH - 1| at c = 0.125, d ~ 12 dx over tau = 0.56, 0.624, 0.65, 1 (reported, not gated)";
    res.value = worst;
    res.reference = 0;
    res.rel_error = worst;
    res.tolerance = 0;
    res.pass = true;
    res.source = "Zick & Homsy 1982 Table 2 (K = 4.292 at c = 0.125)";
    res.extra["gated"] = false;
    res.extra["runs"] = series;
    res.extra["retraction_dx"] = ibm::ForcingParams{}.retraction;
    return res;
}

BRIDGELB_VALIDATION("sphere-array-tau",
                    "IBM SC array c = 0.125, d = 12 dx: K at tau = 0.56, 0.624, 0.65, 1 with the retraction calibrated "
                    "at tau = 1 (diagnostic)",
                    sphere_array_tau);

BRIDGELB_VALIDATION("sphere-array-retraction",
                    "calibration of the IBM marker retraction on the SC array c = 0.125, d = 16 dx (secant on r_d)",
                    sphere_array_retraction);

BRIDGELB_VALIDATION("marker-slip", "residual IBM marker slip after 1, 2, 3 forcing sweeps (steady Stokes array)",
                    marker_slip);

BRIDGELB_VALIDATION("sphere-array-drag",
                    "IBM sphere in a periodic box (SC array), Stokes drag K vs Zick & Homsy 1982 at c = 0.064, "
                    "0.125, 0.216",
                    sphere_array_drag);
}  // namespace
