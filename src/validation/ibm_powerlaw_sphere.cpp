// Validation (reported, not gated): creeping flow of a power-law fluid past a fixed resolved
// sphere, drag correction X(n) defined by F_D = 3π K U^n d^{2−n} X(n), i.e. C_D = 24 X/Re_PL with
// Re_PL = ρ U^{2−n} d^n / K (docs/references.md §3.4; the data sheet first used wrote the force as
// 3π K d^n U^{2−n} X, which is not a force: the exponents were swapped there),
// for n = 0.6 and 0.8, against the closed-form fit attributed to Renaud, Mauret & Chhabra
// (2004, Can. J. Chem. Eng. 82:1066), X(n) = 6^{(n−1)/2} [3/(n² + n + 1)]^{n+1}: X(0.6) = 1.381,
// X(0.8) = 1.213. docs/references.md §3.4 flags those values as unverified, so the case
// reports the figures and always passes; rel_error is the larger deviation, for reading only.
// Setup: d = 8 dx in a cube of edge 8 d, velocity U on five faces (uniform stream at the box
// boundary), pressure outlet at x_hi; TRT; power-law ν = K γ̇^{n−1} clamped to τ ∈ [0.51, 8];
// K set so that the viscosity at the shear rate U/d is 0.5 (τ = 2), U = 0.002, so
// Re_PL = ρ U^{2−n} d^n / K = 0.032. The confinement of the box (a cube of 8 d) raises the drag
// well above the unbounded value; it is removed by dividing by the same box's Newtonian
// result, X(n) ≈ X_box(n)/X_box(1) (the wall factor of shear-thinning fluids is smaller than
// the Newtonian one, so this slightly underestimates X for n < 1). Run to steady state.
#include <cmath>
#include <fstream>
#include <numbers>

#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

double x_renaud(double n) {
    return std::pow(6.0, 0.5 * (n - 1)) * std::pow(3.0 / (n * n + n + 1), n + 1);
}

struct PlRun {
    double X_box = 0, clamped_frac = 0;
    long long steps = 0;
};

PlRun run_powerlaw(double n, double d, int L, double U, double nu_c) {
    const double K = nu_c * std::pow(U / d, 1 - n);  // ν(U/d) = nu_c
    lbm::Fluid<> fl(L, L, L);
    fl.set_viscosity(nu_c);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    for (int f = 0; f < 6; ++f) fl.set_face(lbm::Face(f), lbm::FaceCondition::velocity({U, 0, 0}));
    fl.set_face(lbm::x_hi, lbm::FaceCondition::pressure(1.0));
    fl.initialise(1.0, {U, 0, 0});
    fl.reset_local_viscosity(nu_c);
    rheology::LatticeViscosity<rheology::PowerLaw> visc{
        {K, n}, rheology::nu_of_tau(0.51), rheology::nu_of_tau(8.0), 1e-12};
    const ibm::Body b{{0.5 * L - 0.5, 0.5 * L - 0.5, 0.5 * L - 0.5}, {0, 0, 0}, {0, 0, 0}, 0.5 * d};
    ibm::ResolvedCoupling cp;
    cp.initialise(fl, std::span<const ibm::Body>(&b, 1));
    const double unit = 3 * std::numbers::pi * K * std::pow(U, n) * std::pow(d, 2 - n);
    ibm::V3 F, T;
    PlRun r;
    double prev = 0;
    for (int c = 0; c < 100; ++c) {
        lbm::StepStats st;
        for (int k = 0; k < 200; ++k) {
            cp.before_fluid(fl, std::span<const ibm::Body>(&b, 1));
            st = fl.step(visc);
            cp.after_fluid(fl, std::span<const ibm::Body>(&b, 1), std::span<ibm::V3>(&F, 1),
                           std::span<ibm::V3>(&T, 1), false);
        }
        r.steps += 200;
        r.X_box = F[0] / unit;
        r.clamped_frac = double(st.clamped_low + st.clamped_high) / (double(L) * L * L);
        if (!std::isfinite(r.X_box))
            throw RunError("powerlaw-sphere-drag: drag not finite at n = " + std::to_string(n));
        if (c > 5 && std::abs(r.X_box - prev) < 2e-5 * std::abs(r.X_box)) break;
        prev = r.X_box;
    }
    return r;
}

validation::Result powerlaw_sphere_drag() {
    const double d = 8, U = 0.002, nu_c = 0.5;
    const int L = 64;
    const PlRun newt = run_powerlaw(1.0, d, L, U, nu_c);
    nlohmann::json rows = nlohmann::json::array();
    double worst = 0;
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-powerlaw-sphere-drag.csv");
        csv << "n,X_box,X_corrected,X_Renaud2004\n";
        csv << 1.0 << "," << newt.X_box << "," << 1.0 << "," << 1.0 << "\n";
    }
    for (double n : {0.8, 0.6}) {
        const PlRun r = run_powerlaw(n, d, L, U, nu_c);
        const double X = r.X_box / newt.X_box, ref = x_renaud(n);
        worst = std::max(worst, std::abs(X / ref - 1));
        rows.push_back({{"n", n},
                        {"X_box", r.X_box},
                        {"X_corrected", X},
                        {"X_Renaud2004", ref},
                        {"rel_error", X / ref - 1},
                        {"clamped_fraction", r.clamped_frac},
                        {"steps", r.steps}});
        if (csv) csv << n << "," << r.X_box << "," << X << "," << ref << "\n";
    }
    validation::Result res;
    res.name = "powerlaw-sphere-drag";
    res.quantity = "max |X(n)/X_ref - 1| at n = 0.6, 0.8 (reported only: reference unverified)";
    res.value = worst;
    res.reference = 0;
    res.rel_error = worst;
    res.tolerance = 0;
    res.pass = true;
    res.source =
        "docs/references.md §3.4: X(n) = 6^((n-1)/2) [3/(n^2+n+1)]^(n+1), attributed to Renaud, Mauret & "
        "Chhabra 2004 [MEM, unverified]";
    res.extra["gated"] = false;
    res.extra["runs"] = rows;
    res.extra["newtonian_box_factor"] = newt.X_box;
    res.extra["newtonian_steps"] = newt.steps;
    res.extra["Re_PL"] = U * d / nu_c;
    res.extra["lattice"] = {{"d_cells", d}, {"box", L}, {"U", U}, {"nu_at_U_over_d", nu_c}};
    return res;
}

BRIDGELB_VALIDATION(
    "powerlaw-sphere-drag",
    "fixed IBM sphere in creeping power-law flow (n = 0.6, 0.8): drag correction X(n), reported "
    "against docs/references.md §3.4 (unverified, not gated)",
    powerlaw_sphere_drag);
}  // namespace
