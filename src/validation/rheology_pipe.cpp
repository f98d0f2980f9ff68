// Validation: power-law fluid (n = 0.5) in a circular pipe, walls by interpolated bounce-back
// (Bouzidi et al. 2001) from the voxelised cylinder, driven by a body force. Reference: the
// power-law Hagen–Poiseuille flow rate Q = π n/(3n+1) (G/(2K))^{1/n} R^{3+1/n}
// (docs/references.md §3.2; Bird, Stewart & Lightfoot 2002 Problem 8B.?; Chhabra & Richardson 2008
// Eq. 3.9). Tolerance 2% on Q at R = 16 cells.
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <numbers>
#include <vector>

#include "bridgelb/geometry/sdf.hpp"
#include "bridgelb/geometry/voxelise.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/lbm/steady.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

struct PipeRun {
    double Q = 0, Qa = 0, err = 0;
    double rho_bar = 1, mass_drift = 0;
    long long steps = 0, clamped = 0, fluid = 0;
    bool converged = false;
    std::vector<double> r, u, ua;
};

PipeRun run_pipe(double n, double R, double nu_wall) {
    const int N = int(2 * R) + 4;
    const double umax = 0.02;
    const double gw = (n + 1) / n * umax / R;          // u_max = n/(n+1) γ̇_w R
    const double K = nu_wall * std::pow(gw, 1 - n);     // ν_w = K γ̇_w^{n−1}
    const double G = 2 * K * std::pow(gw, n) / R;       // τ_w = G R/2 = K γ̇_w^n
    const double c = 0.5 * N;                           // axis at a cell corner (centres at i + ½)
    auto pipe = geometry::make_cylinder(Vec3(-10, c, c), Vec3(1, 0, 0), R, 1000);
    auto vox = geometry::voxelise(*pipe, Vec3(0, 0, 0), 1.0, 1, N, N);

    lbm::Fluid<> fl(1, N, N);
    fl.set_flags(vox.flags);
    fl.set_wall_links(vox.links);
    fl.set_viscosity(nu_wall);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    fl.set_body_force({G, 0, 0});
    fl.initialise(1.0, {0, 0, 0});
    fl.reset_local_viscosity(nu_wall);
    rheology::LatticeViscosity<rheology::PowerLaw> visc{{K, n}, rheology::nu_of_tau(0.51), rheology::nu_of_tau(5.0), 1e-12};
    // Analytic Q for the fluid as it is: the body force is a force density, so the law sees
    // G/ρ̄ (ρ̄ the mean lattice density). ρ̄ stays 1 only if the walls conserve mass; linear
    // Bouzidi does not by construction (an earlier fluid core lost ~1e-7 of the mass per step
    // here), so the drift is reported and the comparison made with the actual ρ̄.
    const double m0 = fl.total_mass();
    const double cells = double(vox.fluid_cells);
    auto q_exact = [&](double rho_bar) {
        return std::numbers::pi * n / (3 * n + 1) * std::pow(G / (2 * K * rho_bar), 1 / n) * std::pow(R, 3 + 1 / n);
    };
    // Steady when Q/Q_exact(ρ̄) changes by < 1e-7 per 1000 steps.
    double ratio_prev = 0;
    long long steps = 0;
    bool converged = false;
    while (steps < 400000) {
        for (int k = 0; k < 1000; ++k) fl.step(visc);
        steps += 1000;
        const double ratio = fl.volume_flux(0, 0) / q_exact(fl.total_mass() / cells);
        if (!std::isfinite(ratio)) break;
        if (std::abs(ratio - ratio_prev) < 1e-7) {
            converged = true;
            break;
        }
        ratio_prev = ratio;
    }
    PipeRun p;
    p.steps = steps, p.converged = converged, p.fluid = vox.fluid_cells;
    p.Q = fl.volume_flux(0, 0);
    p.rho_bar = fl.total_mass() / cells;
    p.mass_drift = fl.total_mass() / m0 - 1;
    p.Qa = q_exact(p.rho_bar);
    p.err = std::abs(p.Q - p.Qa) / p.Qa;
    std::vector<double> nu(std::size_t(N) * N);
    fl.fill_viscosity(nu);
    for (int z = 0; z < N; ++z)
        for (int y = 0; y < N; ++y) {
            if (!fl.is_fluid(0, y, z)) continue;
            const double nuv = nu[std::size_t(y) + std::size_t(N) * z];
            p.clamped += nuv >= visc.nu_max * (1 - 1e-9) || nuv <= visc.nu_min * (1 + 1e-9);
            if (z == N / 2) {  // profile along y through (nearly) the axis
                const double r = std::hypot(y + 0.5 - c, z + 0.5 - c);
                p.r.push_back((y + 0.5 - c) / R);
                p.u.push_back(fl.velocity(0, y, z)[0] / umax);
                p.ua.push_back(n / (n + 1) * std::pow(G / (2 * K * p.rho_bar), 1 / n) *
                               (std::pow(R, 1 + 1 / n) - std::pow(r, 1 + 1 / n)) / umax);
            }
        }
    return p;
}

validation::Result powerlaw_pipe_n05() {
    const double n = 0.5, nu_wall = rheology::nu_of_tau(0.65);
    const PipeRun coarse = run_pipe(n, 8, nu_wall);
    const PipeRun fine = run_pipe(n, 16, nu_wall);
    auto r = validation::compare("powerlaw-pipe-n0.5",
                                 "flow rate Q of a power-law (n = 0.5) pipe flow, R = 16 cells, interpolated "
                                 "bounce-back, TRT Λ=3/16",
                                 fine.Q, fine.Qa, 0.02,
                                 "power-law Hagen–Poiseuille, docs/references.md §3.2 (Chhabra & Richardson 2008)");
    r.pass = r.pass && fine.converged;
    r.extra["R_cells"] = 16;
    r.extra["tau_wall"] = 0.65;
    r.extra["clamp_tau"] = {0.51, 5.0};
    r.extra["clamped_cells"] = fine.clamped;
    r.extra["fluid_cells_per_section"] = fine.fluid;
    r.extra["rel_error_R8"] = coarse.err;
    r.extra["steps"] = fine.steps;
    r.extra["mean_density"] = fine.rho_bar;
    r.extra["relative_mass_drift"] = fine.mass_drift;
    r.extra["converged"] = fine.converged && coarse.converged;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        std::ofstream os(dir + "/rheology-powerlaw-pipe-n0.5.csv");
        os << "r_over_R,u_over_umax,u_analytic_over_umax\n";
        for (std::size_t i = 0; i < fine.r.size(); ++i) os << fine.r[i] << "," << fine.u[i] << "," << fine.ua[i] << "\n";
    }
    return r;
}
BRIDGELB_VALIDATION("powerlaw-pipe-n0.5", "power-law (n = 0.5) pipe flow with interpolated bounce-back: flow rate vs analytic",
                    powerlaw_pipe_n05);
}  // namespace
