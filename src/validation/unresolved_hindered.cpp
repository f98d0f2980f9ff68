// hindered-settling: a periodic box of grains (one per cell, jittered) settling in fluid at
// void fractions ε = 0.6–0.95, with the mixture-hydrostatic mean pressure gradient so that the
// box as a whole does not accelerate. The steady superficial slip U_s = ε |<u_f> − <v>| is
// fitted to U_s/u_t = ε^n; n must be within 5% of the Di Felice-implied column of
// docs/references.md §4.4 (glass, 2500 kg/m³, in water). Grains do not collide here (free grains
// integrated with the coupling's implicit drag): the test is about the drag/void-fraction
// coupling, and the DEM has no periodic contacts.
//
// Richardson–Zaki describes a homogeneous suspension, and without contacts a homogeneous one
// can cluster: at d = 0.5 mm (Re_t ≈ 34) the spread of the void fraction at the grains grows
// exponentially after ~5 Stokes times (grains pile into cells at the clamp ε_min, the slip
// grows, the run diverges), while 0.1 and 0.2 mm stay homogeneous over the whole run. So the
// run stops once the suspension is no longer homogeneous — the standard deviation of ε_i over
// the grains above 3× its initial (jitter) value — and U_s is averaged over the second half of
// the homogeneous part, which must span at least 3 Stokes times (else the case fails).
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <random>

#include "bridgelb/units/converter.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/unresolved/settling.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

struct Point {
    double eps, us, us_pred, eps_grain;
    int steps_run = 0, homogeneous_steps = 0;
    double stokes_times = 0;  ///< homogeneous part, in Stokes times
    bool ok = true;
};

double grain_eps_sd(const std::vector<double>& e) {
    double m1 = 0, m2 = 0;
    for (double x : e) m1 += x, m2 += x * x;
    m1 /= double(e.size()), m2 /= double(e.size());
    return std::sqrt(std::max(0.0, m2 - m1 * m1));
}

Point settle(double d, double eps, std::ofstream* csv) {
    const double rho_p = 2500, rho_f = 1000, mu = 1e-3, g = 9.81;
    const double ut = unresolved::settling_slip(unresolved::DragLaw::DiFelice, d, rho_p, rho_f, mu, g);
    const double dx = d * std::cbrt(M_PI / (6 * (1 - eps)));  // one grain per cell
    const int n = 12;
    units::ConverterInput ci;
    ci.dx = dx, ci.density = rho_f, ci.viscosity = mu, ci.velocity = ut, ci.length = d;
    ci.target_lattice_velocity = 0.02;
    units::Converter conv(ci);
    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(conv.lattice_viscosity());
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> jit(-0.1, 0.1);
    std::vector<Vec3> x, v, other, f;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) x.emplace_back(i + 0.5 + jit(rng), j + 0.5 + jit(rng), k + 0.5 + jit(rng));
    const std::size_t N = x.size();
    const double dl = d / dx, vpl = M_PI / 6 * dl * dl * dl;
    const double ml = vpl * rho_p / rho_f;
    const double gl = conv.to_lattice_acceleration(-g);
    v.assign(N, Vec3::Zero()), f.assign(N, Vec3::Zero());
    other.assign(N, Vec3(0, 0, ml * gl));
    std::vector<double> dd(N, dl), mm(N, ml);
    // mixture hydrostatics: ∇P̄ = ρ_mix g (lattice, ρ_f = 1)
    const double phi = N * vpl / double(fl.grid().interior_cells());
    const double rho_mix = 1 - phi + phi * rho_p / rho_f;
    const Vec3 gradp(0, 0, rho_mix * gl);
    fl.set_body_force({0, 0, -gradp[2]});
    unresolved::CouplingOptions o;
    o.kernel_width = 3.0;
    unresolved::Coupling cpl(o);
    fl.initialise(1.0, {0, 0, 0});
    const double tp = rho_p * d * d / (18 * mu);  // Stokes relaxation time, an upper bound
    const int steps = std::max(600, int(30 * tp / conv.dt()));
    // Run until the end or until the suspension stops being homogeneous; then average.
    std::vector<double> us_of, e_of;
    double sd0 = 0;
    int s = 0;
    for (; s < steps; ++s) {
        cpl.before_fluid(fl, unresolved::GrainsView{x, v, dd, mm, {}, other}, gradp, Vec3(0, 0, gl));
        fl.step();
        cpl.after_fluid(fl, f);
        Vec3 vm = Vec3::Zero();
        for (std::size_t i = 0; i < N; ++i) {
            v[i] += (f[i] + other[i]) / ml;
            x[i] += v[i];
            for (int a = 0; a < 3; ++a) x[i][a] -= n * std::floor(x[i][a] / n);
            vm += v[i];
        }
        vm /= double(N);
        double uz = 0, se = 0;
        for (std::int64_t c = 0; c < fl.grid().interior_cells(); ++c) uz += fl.porous_velocity()[3 * c + 2], se += fl.void_fraction()[c];
        const double ebar = se / double(fl.grid().interior_cells());
        const double us = conv.to_si_velocity(ebar * (uz / se - vm[2]));
        if (csv && s % 5 == 0) *csv << fmt::format("{},{},{:.6g},{:.6g}\n", eps, s * conv.dt(), us / ut, ebar);
        const double sd = grain_eps_sd(cpl.grain_eps());
        if (s == 0) sd0 = sd;
        if (!std::isfinite(us) || sd > 3 * sd0) break;
        double e = 0;
        for (double ei : cpl.grain_eps()) e += ei;
        us_of.push_back(us), e_of.push_back(e / double(N));
    }
    const int hom = int(us_of.size());
    double sum = 0, sume = 0;
    int nav = 0;
    for (int k = hom / 2; k < hom; ++k) sum += us_of[k], sume += e_of[k], ++nav;  // second half
    const double pred = eps * unresolved::settling_slip(unresolved::DragLaw::DiFelice, d, rho_p, rho_f, mu, g, eps);
    Point p{eps, nav ? sum / nav / ut : std::nan(""), pred / ut, nav ? sume / nav : std::nan("")};
    p.steps_run = s, p.homogeneous_steps = hom, p.stokes_times = hom * conv.dt() / tp;
    p.ok = p.stokes_times >= 3.0 && std::isfinite(p.us);
    return p;
}

double fit_slope(const std::vector<Point>& p, bool predicted) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (auto& q : p) {
        const double X = std::log(q.eps), Y = std::log(predicted ? q.us_pred : q.us);
        sx += X, sy += Y, sxx += X * X, sxy += X * Y;
    }
    const double n = double(p.size());
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

validation::Result run() {
    std::ofstream csv, pts;
    const std::string dir = validation::output_dir();
    if (!dir.empty()) {
        csv.open(dir + "/unresolved-hindered-series.csv");
        csv << "eps,t_s,us_over_ut,eps_mean\n";
        pts.open(dir + "/unresolved-hindered.csv");
        pts << "d_mm,eps,us_over_ut,us_over_ut_difelice\n";
    }
    // docs/references.md §4.4, glass in water: d_mm, n_DiFelice_implied.
    const double cases[][2] = {{0.1, 4.373}, {0.2, 3.911}, {0.5, 3.051}};
    const double epss[] = {0.6, 0.7, 0.8, 0.9, 0.95};
    double worst = 0;
    nlohmann::json rows = nlohmann::json::array();
    for (auto& c : cases) {
        std::vector<Point> p;
        for (double e : epss) {
            p.push_back(settle(c[0] * 1e-3, e, dir.empty() ? nullptr : &csv));
            if (pts) pts << fmt::format("{},{},{:.6g},{:.6g}\n", c[0], e, p.back().us, p.back().us_pred);
        }
        const double n = fit_slope(p, false), npred = fit_slope(p, true);
        bool all_ok = true;
        for (auto& q : p) all_ok = all_ok && q.ok;
        const double err = all_ok && std::isfinite(n) ? std::abs(n - c[1]) / c[1] : 1e300;
        worst = std::max(worst, err);
        nlohmann::json pj = nlohmann::json::array();
        for (auto& q : p)
            pj.push_back({{"eps", q.eps},
                          {"us_over_ut", q.us},
                          {"difelice", q.us_pred},
                          {"eps_at_grains", q.eps_grain},
                          {"steps_run", q.steps_run},
                          {"homogeneous_steps", q.homogeneous_steps},
                          {"homogeneous_stokes_times", q.stokes_times},
                          {"long_enough", q.ok}});
        rows.push_back({{"d_mm", c[0]}, {"n_measured", n}, {"n_reference", c[1]}, {"n_analytic_same_points", npred},
                        {"rel_error", err}, {"points", pj}});
        fmt::print(stderr, "d = {} mm: n = {:.4f} (reference {:.3f}, {:+.2f}%; analytic fit here {:.4f})\n", c[0], n,
                   c[1], 100 * (n / c[1] - 1), npred);
    }
    validation::Result r;
    r.name = "hindered-settling";
    r.quantity =
        "largest relative deviation of the Richardson-Zaki exponent n (d = 0.1, 0.2, 0.5 mm)";
    r.value = worst, r.reference = 0, r.rel_error = worst, r.tolerance = 0.05;
    r.pass = worst <= r.tolerance;
    r.source = "Richardson & Zaki (1954); Di Felice-implied n, docs/references.md §4.4";
    r.extra["cases"] = rows;
    return r;
}

BRIDGELB_VALIDATION("hindered-settling", "periodic suspension eps = 0.6-0.95: Richardson-Zaki exponent vs Di Felice",
                    run);
}  // namespace
