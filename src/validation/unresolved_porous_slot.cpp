// Validation of the unresolved mode's fluid: lbm::Fluid with its volume-averaged (porous)
// formulation (Guo & Zhao 2002, Phys. Rev. E 66:036304) stepped as the unresolved coupler
// steps it (unresolved::Coupling before and after every step, here with no grains).
//  * unresolved-powerlaw-slot — the reference study's §3.1 mud (power law fitted to its Fann
//    readings θ600 = 51.5, θ300 = 37.0: n = 0.477) driven through a slot 2, 4 and 8 cells
//    across, void fraction 1. Flux per unit span against the analytic power-law slit,
//      q = 2n/(2n+1) (G/K)^{1/n} h^{2+1/n},   h the half aperture
//    (docs/references.md §3.1; Bird, Stewart & Lightfoot 2002, §8.3; Chhabra & Richardson
//    2008, §3.2): ≤ 1 % at 16 cells across and second order (observed ≥ 1.8 from 4, 8, 16).
//    The reference-study lattice has 2 cells across its 3 mm aperture: the mud's shear rate
//    there comes from each cell's non-equilibrium moments, which see the walls (the old
//    separate porous fluid took central differences that did not, and passed 19× too little
//    mud). Measured at 2 / 4 / 8 cells: −28 / −7.1 / −1.8 % (the lattice's resolution error,
//    the fluid mode's too), against the 5 / 2 / 1 % issue 14 asked: not met, reported.
//  * unresolved-powerlaw-slot-slit — the same slots with the slit closure
//    (rheology/slit_closure.hpp; its factors from geometry::slit_gaps, as a case measures them):
//    gated at issue 14's 5 / 2 / 1 % at 2 / 4 / 8 cells and 1 % at 16; measured ≤ 1.1e-12.
//  * unresolved-brinkman-slot — a uniform void fraction ε = 0.5 with a uniform implicit drag
//    K (force −K U/ε), Newtonian, in a slot of H = 16 and 32 cells: the Brinkman profile
//      U(y) = (G ε/K) [1 − cosh(λ y)/cosh(λ H/2)],  λ² = K/(ε ρ ν),
//    flux (G ε/K) [H − (2/λ) tanh(λ H/2)] (Brinkman 1949, Appl. Sci. Res. A1:27; the porous
//    LBE's Chapman–Enskog limit, Guo & Zhao 2002 Eq. 9 with the drag as the Darcy term), flux
//    within 1 % at H = 32 and the observed order of the flux error ≥ 1.5.
// Walls: halfway bounce-back (walls half a cell outside the first and last nodes); TRT Λ = 3/16,
// the production collision.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "bridgelb/geometry/slit_gap.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/rheology/fann.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/rheology/slit_closure.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

// A slot H cells across (y), one cell along x and z (periodic), walls in y.
lbm::Fluid<> make_slot(int H, double nu) {
    lbm::Fluid<> fl(1, H, 1);
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    fl.set_face(lbm::y_lo, lbm::FaceCondition::wall());
    fl.set_face(lbm::y_hi, lbm::FaceCondition::wall());
    fl.enable_porous();
    return fl;
}

// Steps as the unresolved coupler does (coupling, fluid step with the policy, coupling) until
// the flux changes by less than tol per 1000 steps; returns the flux Σ U_x over the section.
template <class Step>
double run_steady(lbm::Fluid<>& fl, const Step& step, double tol, long long max_steps,
                  long long& steps, bool& converged) {
    unresolved::Coupling cpl;
    std::vector<Vec3> none;
    const unresolved::GrainsView no_grains{none, none, {}, {}, {}, {}, {}, {}};
    std::vector<Vec3> loads;
    auto flux = [&] { return fl.volume_flux(0, 0); };
    double prev = -1;
    converged = false;
    for (steps = 0; steps < max_steps;) {
        for (int k = 0; k < 1000; ++k, ++steps) {
            cpl.before_fluid(fl, no_grains);
            step(fl);
            cpl.after_fluid(fl, loads);
        }
        const double q = flux();
        if (!std::isfinite(q)) return q;
        if (prev > 0 && std::abs(q - prev) <= tol * std::abs(q)) {
            converged = true;
            return q;
        }
        prev = q;
    }
    return flux();
}

// ---------------------------------------------------------------------------------------
struct PowerLawRun {
    double q = 0, qa = 0, err = 0;
    long long steps = 0;
    bool converged = false;
};

// The §3.1 mud (index n) through a slot H cells across. slit: with the slit closure
// (rheology/slit_closure.hpp), its factors from the gaps geometry::slit_gaps measures on the
// slot's voxels, as the case set-up (coupling::make_fluid) measures them along z.
PowerLawRun powerlaw_run(double n, int H, bool slit) {
    const double h = 0.5 * H;
    // Same dimensionless problem at every H: τ = 0.8 at the wall and u_max = 0.01.
    const double umax = 0.01, nu_wall = rheology::nu_of_tau(0.8);
    const double gw = (n + 1) / n * umax / h;  // wall shear rate of the analytic profile
    const double K = nu_wall * std::pow(gw, 1 - n);
    const double G = K * std::pow(gw, n) / h;  // wall stress G h = K γ̇_w^n
    rheology::LatticeViscosity<rheology::PowerLaw> visc{
        {K, n}, rheology::nu_of_tau(0.51), rheology::nu_of_tau(5.0), 1e-12};
    auto fl = make_slot(H, nu_wall);
    if (slit) {
        geometry::Voxels v;
        v.nx = 1, v.ny = H, v.nz = 1;
        v.flags.assign(std::size_t(H), lbm::kFluid), v.fluid_cells = H;
        geometry::SlitGapQuery query;
        query.axis = 1, query.max_cells = H, query.box_face_is_wall = {true, true};
        const auto box = geometry::make_box(Vec3(0, 0, 0), Vec3(1, H, 1));
        const auto gaps = geometry::slit_gaps(*box, Vec3(0, 0, 0), 1.0, v, query);
        std::vector<double> a(gaps.size());
        for (std::size_t i = 0; i < gaps.size(); ++i)
            a[i] = rheology::slit_shear_factor(n, gaps[i].below, gaps[i].above);
        fl.set_slit_shear_factor(a);
    }
    fl.set_body_force({G, 0, 0});
    fl.initialise(1.0, {0, 0, 0});
    fl.reset_local_viscosity(nu_wall);
    PowerLawRun r;
    r.q = run_steady(
        fl, [&](lbm::Fluid<>& f) { f.step(visc); }, 1e-11, 2000000, r.steps, r.converged);
    r.qa = 2 * n / (2 * n + 1) * std::pow(G / K, 1 / n) * std::pow(h, 2 + 1 / n);
    r.err = std::isfinite(r.q) ? std::abs(r.q - r.qa) / r.qa : INFINITY;
    return r;
}

// slit = false: each cell's own shear rate (gate: ≤ 1 % at 16 cells, order ≥ 1.8; 2 / 4 / 8
// cells reported). slit = true: the slit closure, gated at issue 14's 5 / 2 / 1 % at 2 / 4 / 8
// cells and 1 % at 16 (exact at its fixed point: measured 2026-12-24 in docs/validation.md).
validation::Result powerlaw_slot(bool slit) {
    const std::string name = slit ? "unresolved-powerlaw-slot-slit" : "unresolved-powerlaw-slot";
    // The reference study's §3.1 mud, fitted as the case files fit it (rheology.fann).
    const auto fit = rheology::fit_fann({{600, 51.5}, {300, 37.0}}, "power-law");
    const double n = std::get<rheology::PowerLaw>(fit.fitted).n;
    std::ofstream csv;
    if (!validation::output_dir().empty()) {
        csv.open(validation::output_dir() + "/" + name + ".csv");
        csv << "cells_across,flux_lattice,flux_analytic,rel_error\n";
    }
    // 2 cells across is the reference-study lattice.
    const int sizes[4] = {2, 4, 8, 16};
    nlohmann::json rows = nlohmann::json::array();
    bool converged_all = true;
    double err[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; ++k) {
        const int H = sizes[k];
        const PowerLawRun run = powerlaw_run(n, H, slit);
        err[k] = run.err;
        converged_all = converged_all && run.converged;
        rows.push_back({{"cells_across", H},
                        {"flux", run.q},
                        {"flux_analytic", run.qa},
                        {"rel_error", err[k]},
                        {"steps", run.steps},
                        {"converged", run.converged}});
        if (csv) csv << fmt::format("{},{:.9g},{:.9g},{:.6g}\n", H, run.q, run.qa, err[k]);
        fmt::print(stderr, "{}: {} cells across, flux {:.6g} vs {:.6g} ({:+.3e} %), {} steps\n",
                   name, H, run.q, run.qa, 100 * (run.q / run.qa - 1), run.steps);
    }
    const double order = std::log(err[1] / err[3]) / std::log(4.0);
    const double tol = 0.01, min_order = 1.8;
    const bool targets = err[0] <= 0.05 && err[1] <= 0.02 && err[2] <= 0.01;
    validation::Result r;
    r.name = name;
    r.quantity =
        slit
            ? "slot flux of the §3.1 power-law mud (n = 0.477) with the slit closure, eps = 1: "
              "relative error at 2 / 4 / 8 / 16 cells across (tolerances 5 / 2 / 1 / 1 %), the "
              "worst reported"
            : "slot flux of the §3.1 power-law mud (n = 0.477), unresolved mode, eps = 1: relative "
              "error at 16 cells across (tolerance 1 %) and observed order from 4, 8, 16 cells "
              "(>= 1.8); 2, 4, 8 cells reported";
    r.value = slit ? *std::max_element(err, err + 4) : err[3];
    r.reference = 0, r.rel_error = r.value, r.tolerance = tol;
    r.pass =
        converged_all && (slit ? targets && err[3] <= tol : err[3] <= tol && order >= min_order);
    r.source =
        "power-law slit flux 2n/(2n+1) (G/K)^(1/n) h^(2+1/n): docs/references.md §3.1 (Bird, "
        "Stewart & "
        "Lightfoot 2002; Chhabra & Richardson 2008); mud: Lee et al. 2022 §3.1 Fann readings";
    r.extra["n"] = n;
    r.extra["K_fitted_Pa_s_n"] = std::get<rheology::PowerLaw>(fit.fitted).K;
    r.extra["by_resolution"] = rows;
    r.extra["observed_order"] = order;
    r.extra["order_min"] = min_order;
    // Each cell's own shear rate: the node next to a wall takes the mud's viscosity at its own
    // stress for the whole half cell to the wall, where a shear-thinning mud is thinner, so an
    // under-resolved aperture passes too little; the slit closure is the near-wall model.
    r.extra["issue_targets_2_4_8_cells"] = {0.05, 0.02, 0.01};
    r.extra["issue_targets_met"] = targets;
    return r;
}

// ---------------------------------------------------------------------------------------
struct BrinkmanRun {
    int H;
    double q, qa, err;
    long long steps;
    bool converged;
};

BrinkmanRun brinkman(int H) {
    const double eps = 0.5, nu = rheology::nu_of_tau(0.8);
    const double lambda = 8.0 / H;  // the same λH at every H: a boundary layer of H/8 cells
    const double K = lambda * lambda * eps * nu;  // ρ = 1
    const double G = 1e-3 * K / eps;              // core velocity Gε/K = 1e-3
    auto fl = make_slot(H, nu);
    std::fill(fl.void_fraction().begin(), fl.void_fraction().end(), eps);
    fl.set_body_force({G, 0, 0});
    fl.initialise(1.0, {0, 0, 0});
    // The coupling rewrites ε and K each step from the grains; with none it would reset them,
    // so this case steps the fluid alone after setting its uniform medium.
    long long steps = 0;
    bool converged = false;
    double prev = -1, q = 0;
    for (; steps < 400000;) {
        for (int k = 0; k < 1000; ++k, ++steps) {
            std::fill(fl.drag_coefficient().begin(), fl.drag_coefficient().end(), K);
            fl.step();
        }
        q = fl.volume_flux(0, 0);
        if (prev > 0 && std::abs(q - prev) <= 1e-12 * std::abs(q)) {
            converged = true;
            break;
        }
        prev = q;
    }
    const double qa = G * eps / K * (H - 2 / lambda * std::tanh(lambda * H / 2));
    return {H, q, qa, std::abs(q - qa) / qa, steps, converged};
}

validation::Result brinkman_slot() {
    const BrinkmanRun a = brinkman(16), b = brinkman(32);
    const double order = std::log(a.err / b.err) / std::log(2.0);
    const double tol = 0.01, min_order = 1.5;
    auto r = validation::compare(
        "unresolved-brinkman-slot",
        "slot flux through a uniform porous medium (eps = 0.5, implicit drag K, lambda H = 8), "
        "H = 32 cells, against the Brinkman solution; observed order from H = 16, 32",
        b.q, b.qa, tol,
        "Brinkman (1949), Appl. Sci. Res. A1:27; Guo & Zhao (2002), Phys. Rev. E 66:036304");
    r.pass = r.pass && a.converged && b.converged && order >= min_order;
    r.extra["flux_error_H16"] = a.err;
    r.extra["flux_error_H32"] = b.err;
    r.extra["observed_order"] = order;
    r.extra["order_min"] = min_order;
    r.extra["steps"] = {a.steps, b.steps};
    fmt::print(stderr,
               "unresolved-brinkman-slot: H = 16 error {:.3e}, H = 32 error {:.3e}, order {:.2f}\n",
               a.err, b.err, order);
    return r;
}

BRIDGELB_VALIDATION(
    "unresolved-powerlaw-slot",
    "the study's power-law mud through a slot 2/4/8 cells across in the unresolved mode's fluid",
    [] { return powerlaw_slot(false); });
BRIDGELB_VALIDATION(
    "unresolved-powerlaw-slot-slit",
    "unresolved-powerlaw-slot with the slit closure (rheology.aperture_closure = slit)",
    [] { return powerlaw_slot(true); });
BRIDGELB_VALIDATION("unresolved-brinkman-slot",
                    "uniform porous medium with implicit drag in a slot vs the Brinkman solution",
                    brinkman_slot);
}  // namespace
