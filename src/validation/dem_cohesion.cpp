// Validation of the sjkr cohesion law (the reference study's Eqs. 5–6; LIGGGHTS
// cohesion_model_sjkr). (1) At prescribed overlaps the cohesive force equals k·A, with A the
// overlap-circle area computed here independently from the lens geometry,
// A = π (R_i² − x²), x = (l² + R_i² − R_j²)/(2l); at a wall A = π(R² − l²). (2) Two equal spheres released at rest (no gravity, e = 0.5) settle where the
// Hertz repulsion (4/3) Y* √(R*δ) δ balances k (π/4) δ (4R − δ) (docs/references.md §5.4 [DER]), solved
// here by bisection. Tolerance 2 % (issue 4). The static tolerance is the round-off bound of
// an area computed from the centre distance: 64 ε (l/δ + 1), ε the double precision epsilon.
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {
namespace {

using namespace bridgelb::dem;
constexpr double kRho = 2500, kY = 1e7, kNu = 0.3;

int setup(System& s, double kcoh, double e) {
    Species sp;
    sp.name = "sticky", sp.density = kRho, sp.youngs_modulus = kY, sp.poisson_ratio = kNu;
    sp.restitution = e, sp.friction = 0.5, sp.cohesion = kcoh;
    const int a = s.add_species(sp);
    s.set_wall_material({kY, kNu});
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::None, CohesionLaw::Sjkr};
    return a;
}

double hertz_el(double reff, double delta, double ystar) {
    return 4.0 / 3.0 * ystar * std::sqrt(reff * delta) * delta;
}

Result cohesion() {
    const double kcoh = 1e6;  // the reference study's 1 MJ/m³
    const double ys_pair = 1.0 / (2 * (1 - kNu * kNu) / kY);
    double worst_static = 0;
    nlohmann::json stat = nlohmann::json::array();
    const double radii[][2] = {{1e-3, 1e-3}, {1e-3, 0.5e-3}, {1.3e-3, 0.1e-3}};
    for (auto& rr : radii)
        for (double frac : {1e-4, 1e-2, 0.1, 0.3}) {
            Params pr;
            pr.gravity.setZero();
            System s(pr);
            const int a = setup(s, kcoh, 0.5);
            const double ri = rr[0], rj = rr[1];
            const double l = (ri + rj) - frac * std::min(ri, rj);
            s.add_particle(Vec3(0, 0, 0), ri, a);
            s.add_particle(Vec3(l, 0, 0), rj, a);
            s.compute_forces();
            const double x = (l * l + ri * ri - rj * rj) / (2 * l);
            const double area = M_PI * (ri * ri - x * x);
            const double reff = ri * rj / (ri + rj);
            // Force on particle 0 along −x is the repulsion; cohesion = total − Hertz.
            const double f_coh = -s.particles().f[0].x() - hertz_el(reff, ri + rj - l, ys_pair);
            const double err = std::abs(f_coh - (-kcoh * area)) / (kcoh * area);
            const double tol = 64 * 2.220446e-16 * (l / (ri + rj - l) + 1);
            worst_static = std::max(worst_static, err / tol);
            stat.push_back({{"tolerance", tol}, {"ri", ri}, {"rj", rj}, {"l", l}, {"F_coh", f_coh}, {"kA", kcoh * area}, {"error", err}});
        }
    for (double frac : {1e-3, 0.05, 0.3}) {  // wall: A = π (R² − l²)
        Params pr;
        pr.gravity.setZero();
        System s(pr);
        const int a = setup(s, kcoh, 0.5);
        const double r = 1e-3, l = r * (1 - frac);
        s.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));
        s.add_particle(Vec3(0, 0, l), r, a);
        s.compute_forces();
        const double area = M_PI * (r * r - l * l);
        const double f_coh = s.particles().f[0].z() - hertz_el(r, r - l, ys_pair);
        const double err = std::abs(f_coh - (-kcoh * area)) / (kcoh * area);
        const double tol = 64 * 2.220446e-16 * (l / (r - l) + 1);
        worst_static = std::max(worst_static, err / tol);
        stat.push_back({{"tolerance", tol}, {"wall", true}, {"r", r}, {"l", l}, {"F_coh", f_coh}, {"kA", kcoh * area}, {"error", err}});
    }

    // Equilibrium of two spheres, for a weak and for the study's cohesion.
    nlohmann::json eq = nlohmann::json::array();
    double worst_eq = 0;
    const std::string dir = output_dir();
    std::ofstream csv;
    if (!dir.empty()) csv.open(dir + "/dem-cohesion-sjkr.csv"), csv << "k_coh,t_s,overlap_m,overlap_eq_m\n";
    for (double k : {1e5, 1e6}) {
        const double R = 1e-3, reff = R / 2;
        auto bal = [&](double d) { return hertz_el(reff, d, ys_pair) - k * M_PI / 4 * d * (4 * R - d); };
        double lo = 1e-12, hi = R;  // bal < 0 at small δ (cohesion ∝ δ wins), > 0 at δ = R
        for (int it = 0; it < 200; ++it) {
            const double mid = 0.5 * (lo + hi);
            (bal(mid) < 0 ? lo : hi) = mid;
        }
        const double d_eq = 0.5 * (lo + hi);
        Params pr;
        pr.gravity.setZero();
        System s(pr);
        const int a = setup(s, k, 0.5);
        const double d0 = 0.02 * d_eq;
        s.add_particle(Vec3(0, 0, 0), R, a);
        s.add_particle(Vec3(2 * R - d0, 0, 0), R, a);
        const double m = kRho * 4.0 / 3.0 * M_PI * R * R * R;
        const double kn = 4.0 / 3.0 * ys_pair * std::sqrt(reff * d_eq);
        const double period = 2 * M_PI * std::sqrt(0.5 * m / kn);
        const double dt = period / 200;
        const int steps = 200 * 80;
        auto& P = s.particles();
        for (int n = 0; n < steps; n += 20) {
            s.advance(20, dt);
            if (csv) csv << fmt::format("{},{:.6e},{:.6e},{:.6e}\n", k, s.time(), 2 * R - (P.x[1] - P.x[0]).norm(), d_eq);
        }
        const double d = 2 * R - (P.x[1] - P.x[0]).norm();
        const double err = std::abs(d - d_eq) / d_eq;
        worst_eq = std::max(worst_eq, err);
        eq.push_back({{"k_coh", k}, {"overlap", d}, {"overlap_eq", d_eq}, {"overlap_over_R", d / R}, {"error", err}});
    }
    Result r;
    r.name = "dem-cohesion-sjkr";
    r.quantity = "equilibrium overlap of two cohesive spheres (worst relative error); static F = kA checked to round-off";
    r.value = worst_eq, r.reference = 0, r.rel_error = worst_eq, r.tolerance = 0.02;
    r.pass = worst_eq <= 0.02 && worst_static <= 1.0;
    r.source = "Eqs. (5)-(6) of the reference study; LIGGGHTS cohesion_model_sjkr; docs/references.md §5.4 [DER]";
    r.extra = {{"static_worst_error_over_tolerance", worst_static}, {"static", stat}, {"equilibrium", eq}};
    return r;
}

BRIDGELB_VALIDATION("dem-cohesion-sjkr", "DEM sjkr cohesion: F = kA at prescribed overlap; equilibrium overlap", cohesion);

}  // namespace
}  // namespace bridgelb::validation
