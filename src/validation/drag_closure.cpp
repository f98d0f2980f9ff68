// The frozen-configuration comparison of resolved and unresolved grain forces
// (validation/drag_closure.hpp).
#include "bridgelb/validation/drag_closure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <span>

#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/forcing.hpp"
#include "bridgelb/ibm/solid_fraction.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/unresolved/coupling.hpp"

namespace bridgelb::validation::closure {
namespace {

constexpr double pi = std::numbers::pi;

int round_up(int v, int m) {
    return ((v + m - 1) / m) * m;
}

// At least n grains, and as many as the rounded-up box needs to keep the solid fraction phi.
int grains_for(int n, double phi, double volume) {
    return std::max(n, int(std::lround(phi * volume / (pi / 6))));
}

// Random sequential addition: each candidate centre uniform in [lo, hi) per axis, accepted when
// its surface gap to every grain (periodic images on the periodic axes) is at least `gap`.
void add_random(FrozenConfig& c, int n, std::uint64_t seed, double gap, std::array<double, 3> lo,
                std::array<double, 3> hi) {
    const auto L = c.box();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const long long max_tries = 200000LL * n;
    long long tries = 0;
    while (int(c.x.size()) < n) {
        if (++tries > max_tries)
            throw InputError(
                fmt::format("frozen configuration: random addition placed {} of {} grains at solid "
                            "fraction {:.3f}; lower the solid fraction or the number of grains",
                            c.x.size(), n, c.solid_fraction()));
        std::array<double, 3> p;
        for (int a = 0; a < 3; ++a) p[a] = lo[a] + (hi[a] - lo[a]) * u01(rng);
        bool ok = true;
        for (const auto& q : c.x) {
            double r2 = 0;
            for (int a = 0; a < 3; ++a) {
                double dd = p[a] - q[a];
                if (a < 2 || !c.slot) dd -= L[a] * std::round(dd / L[a]);
                r2 += dd * dd;
            }
            if (r2 < (1.0 + gap) * (1.0 + gap)) {
                ok = false;
                break;
            }
        }
        if (ok) c.x.push_back(p), c.d.push_back(1.0);
    }
}

// An empty periodic cube sized for n grains of diameter 1 at solid fraction phi, its edge
// rounded up to a multiple of `edge_multiple` base lengths (so the unresolved lattices divide it).
FrozenConfig periodic_cube(const char* kind, int n, double phi, int base_per_d, int edge_multiple) {
    FrozenConfig c;
    c.kind = kind, c.base_per_d = base_per_d;
    const double edge_d = std::cbrt(n * pi / 6 / phi);
    const int edge_b = round_up(int(std::ceil(edge_d * base_per_d)), edge_multiple);
    c.box_b = {edge_b, edge_b, edge_b};
    return c;
}

// Holds U_s at its target: G = F_grains/V (the grains' resistance, fed forward) + I + (U_t − U)/T,
// with I the integral of the error (the walls' resistance in a slot) — a PI controller on the
// first-order response of the mean flow, critically damped for gain 1/T and integral 1/(4T²).
struct FlowController {
    double target = 0, T = 200, I = 0;
    double update(double U, double F_grains_x, double V, int steps_since) {
        const double e = target - U;
        I += e * steps_since / (4 * T * T);
        return F_grains_x / V + I + e / T;
    }
};

// Steps `one_step` until steady: every 500 steps the grain forces (lattice) must move by less
// than tol × their mean magnitude and U_s must be within 1e-3 of the target.
template <class Step, class Measure>
void run_to_steady(long long max_steps, double tol, const Step& one_step, const Measure& measure,
                   std::vector<std::array<double, 3>>& force, ModeForces& out) {
    std::vector<std::array<double, 3>> prev;
    for (out.steps = 0; out.steps < max_steps;) {
        for (int k = 0; k < 500; ++k, ++out.steps) one_step(out.steps);
        const double U = measure();
        if (!std::isfinite(U))
            throw RunError("frozen configuration: the flow diverged (U_s is not finite) after " +
                           std::to_string(out.steps) + " steps");
        if (!prev.empty()) {
            double mean = 0, change = 0;
            for (std::size_t i = 0; i < force.size(); ++i) {
                mean += std::hypot(force[i][0], force[i][1], force[i][2]) / double(force.size());
                change =
                    std::max(change, std::hypot(force[i][0] - prev[i][0], force[i][1] - prev[i][1],
                                                force[i][2] - prev[i][2]));
            }
            if (change <= tol * mean && std::abs(U - 1.0) < 1e-3) {
                out.converged = true;
                break;
            }
        }
        prev = force;
    }
}

double mean_superficial_x(const lbm::Fluid<>& fl, std::span<const double> phi,
                          std::vector<double>& u) {
    fl.fill_velocity(u);
    double s = 0;
    const std::size_t n = u.size() / 3;
    for (std::size_t i = 0; i < n; ++i) s += (phi.empty() ? 1.0 : 1.0 - phi[i]) * u[3 * i];
    return s / double(n);
}

// Plane Poiseuille profile of mean U across z ∈ [0, nz] (halfway walls at the faces), or uniform.
void initialise_flow(lbm::Fluid<>& fl, bool slot, double U) {
    const int nz = fl.nz();
    fl.initialise([&](int, int, int z, double& rho, std::array<double, 3>& u) {
        rho = 1.0;
        const double s = (z + 0.5) / nz;
        u = {slot ? 6 * U * s * (1 - s) : U, 0, 0};
    });
}

void check_config(const FrozenConfig& c) {
    if (c.x.empty() || c.x.size() != c.d.size())
        throw InputError(
            "frozen configuration: needs at least one grain, with a diameter for each");
    for (int a = 0; a < 3; ++a)
        if (c.box_b[a] < 1)
            throw InputError(
                "frozen configuration: every box edge must be at least one base length");
}

}  // namespace

double FrozenConfig::solid_fraction() const {
    const auto L = box();
    double v = 0;
    for (double di : d) v += pi / 6 * di * di * di;
    return v / (L[0] * L[1] * L[2]);
}

FrozenConfig random_suspension(int n, double phi, std::uint64_t seed, double gap, int base_per_d,
                               int edge_multiple) {
    if (n < 1)
        throw InputError(fmt::format("random suspension: n = {} grains; give at least 1", n));
    if (!(phi > 0 && phi <= 0.35))
        throw InputError(fmt::format(
            "random suspension: solid fraction {} is outside (0, 0.35], the range random "
            "sequential addition reaches; give a lower one",
            phi));
    FrozenConfig c = periodic_cube("suspension", n, phi, base_per_d, edge_multiple);
    const auto L = c.box();
    add_random(c, grains_for(n, phi, L[0] * L[1] * L[2]), seed, gap, {0, 0, 0}, L);
    return c;
}

FrozenConfig random_packing(int n, double phi, std::uint64_t seed, double gap, int base_per_d,
                            int edge_multiple) {
    if (n < 1) throw InputError(fmt::format("random packing: n = {} grains; give at least 1", n));
    if (!(phi >= 0.2 && phi <= 0.6))
        throw InputError(fmt::format(
            "random packing: solid fraction {} is outside [0.2, 0.6]; below 0.2 use a suspension "
            "(random addition), above 0.6 equal spheres approach random close packing (0.64)",
            phi));
    if (!(gap >= 0 && gap < 0.5))
        throw InputError(fmt::format("random packing: gap {} d is outside [0, 0.5)", gap));
    FrozenConfig c = periodic_cube("packing", n, phi, base_per_d, edge_multiple);
    const auto L = c.box();
    const int count = grains_for(n, phi, L[0] * L[1] * L[2]);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int i = 0; i < count; ++i) {
        c.x.push_back({L[0] * u01(rng), L[1] * u01(rng), L[2] * u01(rng)});
        c.d.push_back(1.0);
    }
    // Collective rearrangement: each sweep pushes every overlapping pair (minimum image) apart
    // by half its overlap each, in a fixed pair order (so a seed gives one packing); the
    // diameter grows by 1 % whenever a sweep finds no overlap, from that of solid fraction
    // 0.1 up to 1 + gap.
    const double D = 1.0 + gap;
    const double phi_D = count * pi / 6 * D * D * D / (L[0] * L[1] * L[2]);
    double dc = D * std::cbrt(std::min(1.0, 0.1 / phi_D));
    const int max_sweeps = 20000;
    for (;;) {
        bool clear = false;
        for (int sweep = 0; sweep < max_sweeps && !clear; ++sweep) {
            clear = true;
            for (int i = 0; i < count; ++i)
                for (int j = i + 1; j < count; ++j) {
                    std::array<double, 3> dd;
                    double r2 = 0;
                    for (int a = 0; a < 3; ++a) {
                        dd[a] = c.x[j][a] - c.x[i][a];
                        dd[a] -= L[a] * std::round(dd[a] / L[a]);
                        r2 += dd[a] * dd[a];
                    }
                    if (r2 >= dc * dc) continue;
                    clear = false;
                    const double r = std::sqrt(r2);
                    // 1e-9 beyond contact, so that a cleared pair stays cleared after rounding
                    const double push = 0.5 * (dc - r) + 1e-9;
                    for (int a = 0; a < 3; ++a) {
                        const double e = r > 0 ? dd[a] / r : (a == 0 ? 1.0 : 0.0);
                        c.x[i][a] -= push * e, c.x[j][a] += push * e;
                    }
                    for (auto* p : {&c.x[i], &c.x[j]})
                        for (int a = 0; a < 3; ++a) (*p)[a] -= L[a] * std::floor((*p)[a] / L[a]);
                }
        }
        if (!clear)
            throw InputError(fmt::format(
                "random packing: {} grains jammed at diameter {:.4f} (solid fraction {:.3f} at "
                "that diameter) before reaching {:.4f}; lower the solid fraction or the gap",
                count, dc, phi_D * std::pow(dc / D, 3), D));
        if (dc >= D) break;
        dc = std::min(D, dc * 1.01);
    }
    return c;
}

FrozenConfig random_slot(int n, double phi, double d_over_h, std::uint64_t seed, double gap,
                         double wall_gap, int base_per_d, int edge_multiple) {
    if (n < 1) throw InputError(fmt::format("random slot: n = {} grains; give at least 1", n));
    const int aperture_b = int(std::lround(base_per_d / d_over_h));
    const double h = double(aperture_b) / base_per_d;
    if (!(d_over_h > 0) || h < 1.0 + 2 * wall_gap)
        throw InputError(fmt::format(
            "random slot: d/h = {} leaves no room for a grain with a gap of {} d to each "
            "wall (the aperture rounds to {} d); give d/h below {:.3f}",
            d_over_h, wall_gap, h, 1.0 / (1.0 + 2 * wall_gap)));
    if (!(phi > 0 && phi <= 0.35))
        throw InputError(fmt::format(
            "random slot: solid fraction {} is outside (0, 0.35]; give a lower one", phi));
    FrozenConfig c;
    c.kind = "slot", c.slot = true, c.base_per_d = base_per_d;
    const double edge_d = std::sqrt(n * pi / 6 / phi / h);
    const int edge_b = round_up(int(std::ceil(edge_d * base_per_d)), edge_multiple);
    c.box_b = {edge_b, edge_b, aperture_b};
    const auto L = c.box();
    add_random(c, grains_for(n, phi, L[0] * L[1] * L[2]), seed, gap, {0, 0, 0.5 + wall_gap},
               {L[0], L[1], L[2] - 0.5 - wall_gap});
    return c;
}

ModeForces resolved_forces(const FrozenConfig& c, int cells_per_base, const FlowParams& f) {
    check_config(c);
    if (cells_per_base < 1) throw InputError("resolved forces: cells_per_base must be at least 1");
    const int n_d = cells_per_base * c.base_per_d;  // cells per d
    const int nx = c.box_b[0] * cells_per_base, ny = c.box_b[1] * cells_per_base,
              nz = c.box_b[2] * cells_per_base;
    lbm::Fluid<> fl(nx, ny, nz);
    const double nu = (f.tau_resolved - 0.5) / 3.0;
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    if (c.slot)
        fl.set_face(lbm::z_lo, lbm::FaceCondition::wall()),
            fl.set_face(lbm::z_hi, lbm::FaceCondition::wall());
    const double U_t = f.reynolds * nu / n_d;
    initialise_flow(fl, c.slot, U_t);
    // The IB lattice has its cell centres at integer coordinates: a point X (in d) sits at X n_d −
    // ½.
    std::vector<ibm::Body> bodies(c.x.size());
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        for (int a = 0; a < 3; ++a) bodies[i].x[a] = c.x[i][a] * n_d - 0.5;
        bodies[i].radius = 0.5 * c.d[i] * n_d;
    }
    ibm::MultiDirectForcing mdf;
    const std::size_t cells = std::size_t(nx) * ny * nz;
    std::vector<double> phi(cells), u(3 * cells);
    ibm::fill_solid_fraction(fl, std::span<const ibm::Body>(bodies), std::span<double>(phi));
    const double V = double(cells);
    FlowController ctl{U_t, 200.0};
    // first guess: twice the Stokes drag of every grain
    double G = 0;
    for (double di : c.d) G += 2 * 3 * pi * nu * di * n_d * U_t / V;
    ModeForces out;
    out.cells = std::int64_t(cells);
    std::vector<std::array<double, 3>> force(c.x.size());
    auto read_forces = [&] {
        const auto& fo = mdf.force_on_fluid();
        for (std::size_t i = 0; i < force.size(); ++i) force[i] = {-fo[i][0], -fo[i][1], -fo[i][2]};
    };
    auto one_step = [&](long long n) {
        fl.set_body_force({G, 0, 0});
        mdf.apply(fl, std::span<const ibm::Body>(bodies));
        fl.step();
        if ((n + 1) % 10 == 0) {
            read_forces();
            double Fx = 0;
            for (auto& F : force) Fx += F[0];
            G = ctl.update(mean_superficial_x(fl, phi, u), Fx, V, 10);
        }
    };
    auto measure = [&] {
        read_forces();
        return mean_superficial_x(fl, phi, u) / U_t;
    };
    run_to_steady(f.max_steps, f.tolerance, one_step, measure, force, out);
    out.u_s = measure();
    out.force.resize(force.size());
    for (std::size_t i = 0; i < force.size(); ++i)
        for (int a = 0; a < 3; ++a)
            out.force[i][a] = force[i][a] / (3 * pi * nu * c.d[i] * n_d * U_t);
    out.gradient = G * double(n_d) * n_d / (nu * U_t);
    return out;
}

ModeForces unresolved_forces(const FrozenConfig& c, const UnresolvedSetup& s, const FlowParams& f) {
    check_config(c);
    for (int a = 0; a < 3; ++a)
        if (s.base_per_cell < 1 || c.box_b[a] % s.base_per_cell != 0)
            throw InputError(fmt::format(
                "unresolved forces: dx = {} base lengths does not divide the box edge of {} "
                "base lengths (axis {}); pick a dx that divides every edge",
                s.base_per_cell, c.box_b[a], "xyz"[a]));
    const double dx_d = double(s.base_per_cell) / c.base_per_d;  // dx in d
    const int nx = c.box_b[0] / s.base_per_cell, ny = c.box_b[1] / s.base_per_cell,
              nz = c.box_b[2] / s.base_per_cell;
    lbm::Fluid<> fl(nx, ny, nz);
    const double U_t = f.u_unresolved, d_cells = 1.0 / dx_d;
    const double nu = U_t * d_cells / f.reynolds;
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    if (c.slot)
        fl.set_face(lbm::z_lo, lbm::FaceCondition::wall()),
            fl.set_face(lbm::z_hi, lbm::FaceCondition::wall());
    fl.enable_porous();
    initialise_flow(fl, c.slot, U_t);
    const std::size_t N = c.x.size();
    std::vector<Vec3> xl(N), vl(N, Vec3::Zero());
    std::vector<double> dl(N), ml(N, 1.0);
    std::vector<std::uint8_t> fixed(N, 1);
    for (std::size_t i = 0; i < N; ++i) {
        xl[i] = Vec3(c.x[i][0], c.x[i][1], c.x[i][2]) / dx_d;  // cells span [i, i+1)
        dl[i] = c.d[i] * d_cells;
    }
    const unresolved::GrainsView gv{xl, vl, dl, ml, fixed, {}, {}, {}};
    unresolved::CouplingOptions o;
    o.law = s.law, o.kernel_width = s.kernel_width;
    unresolved::validate(o);
    unresolved::Coupling cpl(o);
    const std::size_t cells = std::size_t(nx) * ny * nz;
    const double V = double(cells);
    std::vector<double> u(3 * cells);
    std::vector<Vec3> loads(N, Vec3::Zero());
    FlowController ctl{U_t, 200.0};
    double G = 0;
    for (double di : c.d) G += 2 * 3 * pi * nu * di * d_cells * U_t / V;
    ModeForces out;
    out.cells = std::int64_t(cells);
    std::vector<std::array<double, 3>> force(N);
    auto read_forces = [&] {
        for (std::size_t i = 0; i < N; ++i) force[i] = {loads[i][0], loads[i][1], loads[i][2]};
    };
    auto one_step = [&](long long n) {
        cpl.before_fluid(fl, gv, Vec3(-G, 0, 0));
        fl.set_body_force({G, 0, 0});
        fl.step();
        cpl.after_fluid(fl, loads);
        if ((n + 1) % 10 == 0) {
            double Fx = 0;
            for (auto& F : loads) Fx += F[0];
            G = ctl.update(mean_superficial_x(fl, {}, u), Fx, V, 10);
        }
    };
    auto measure = [&] {
        read_forces();
        return mean_superficial_x(fl, {}, u) / U_t;
    };
    run_to_steady(f.max_steps, f.tolerance, one_step, measure, force, out);
    out.u_s = measure();
    out.force.resize(N);
    for (std::size_t i = 0; i < N; ++i)
        for (int a = 0; a < 3; ++a) out.force[i][a] = force[i][a] / (3 * pi * nu * dl[i] * U_t);
    out.gradient = G * d_cells * d_cells / (nu * U_t);
    const auto& ub = cpl.grain_fluid_velocity();
    const auto& ei = cpl.grain_eps();
    for (std::size_t i = 0; i < N; ++i)
        out.seen.push_back(ei[i] * ub[i][0] / U_t), out.eps.push_back(ei[i]);
    // total force of a grain in the mean state: drag β U_s/ε̄ plus its share V_p G of the mean
    // pressure gradient, G V = N F, so F = drag / (1 − φ) = β U_s / ε̄²
    const double eps_mean = 1.0 - c.solid_fraction();
    const double beta =
        unresolved::drag_coefficient(s.law, d_cells, eps_mean, U_t / eps_mean, 1.0, nu);
    out.law_force = beta / (3 * pi * nu * d_cells * eps_mean * eps_mean);
    return out;
}

GrainComparison compare(const ModeForces& r, const ModeForces& u) {
    GrainComparison g;
    const std::size_t n = std::min(r.force.size(), u.force.size());
    double sr = 0, su = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& a = r.force[i];
        const auto& b = u.force[i];
        const double na = std::hypot(a[0], a[1], a[2]), nb = std::hypot(b[0], b[1], b[2]);
        g.ratio.push_back(na > 0 ? nb / na : 0.0);
        g.cosine.push_back(na > 0 && nb > 0 ? (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb)
                                            : 0.0);
        g.mean_ratio += g.ratio.back() / double(n);
        g.mean_cosine += g.cosine.back() / double(n);
        sr += a[0], su += b[0];
    }
    g.total_ratio = sr != 0 ? su / sr : 0.0;
    return g;
}

}  // namespace bridgelb::validation::closure
