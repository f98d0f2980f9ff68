// Validation: an elastic (e = 1), frictionless gas of 1000 Hertz spheres in a box of six
// plane walls, no gravity. Velocity Verlet is symplectic, so the total energy (kinetic +
// elastic contact energy (2/5) k_n δ²) must not drift. Pass: the relative change of the mean
// energy between the first and the last 10 % of 10^5 steps is ≤ 1e-4 (issue 4).
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <random>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {
namespace {

using namespace bridgelb::dem;

Result energy() {
    const int side = 10, nsteps = 100000, every = 100;
    const double R = 1e-3, L = 34.7e-3, dt = 2e-6;  // volume fraction 0.1; dt ≈ t_c(1 m/s)/100
    Params pr;
    pr.gravity.setZero();
    System s(pr);
    Species sp;
    sp.name = "gas", sp.density = 2500, sp.youngs_modulus = 1e7, sp.poisson_ratio = 0.3;
    sp.restitution = 1.0, sp.friction = 0;
    const int a = s.add_species(sp);
    s.set_wall_material({1e7, 0.3});
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::None, RollingLaw::None, CohesionLaw::None};
    for (int k = 0; k < 3; ++k) {
        Vec3 n = Vec3::Zero();
        n[k] = -1;
        s.add_wall(geometry::make_half_space(n, 0.0));
        n[k] = 1;
        s.add_wall(geometry::make_half_space(n, L));
    }
    std::mt19937_64 rng(42);
    std::normal_distribution<double> g(0.0, 1.0 / std::sqrt(3.0));
    const double h = L / side;
    for (int i = 0; i < side; ++i)
        for (int j = 0; j < side; ++j)
            for (int k = 0; k < side; ++k)
                s.add_particle(Vec3((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h), R, a, Vec3(g(rng), g(rng), g(rng)));
    std::vector<double> t, e;
    const std::string dir = output_dir();
    s.compute_forces();
    for (int n = 0; n <= nsteps; n += every) {
        if (n > 0) s.advance(every, dt);
        t.push_back(s.time());
        e.push_back(s.kinetic_energy() + s.elastic_energy());
    }
    const std::size_t m = e.size(), w = m / 10;
    double e0 = 0, e1 = 0, emax = 0;
    for (std::size_t i = 0; i < w; ++i) e0 += e[i] / w, e1 += e[m - 1 - i] / w;
    for (double x : e) emax = std::max(emax, std::abs(x - e[0]) / e[0]);
    const double drift = std::abs(e1 - e0) / e0;
    if (!dir.empty()) {
        std::ofstream csv(dir + "/dem-energy.csv");
        csv << "t_s,energy_J,relative_change\n";
        for (std::size_t i = 0; i < m; ++i) csv << fmt::format("{:.6e},{:.9e},{:.3e}\n", t[i], e[i], e[i] / e[0] - 1);
    }
    Result r;
    r.name = "dem-energy";
    r.quantity = "relative energy drift over 1e5 steps (mean of the last vs the first 10 %)";
    r.value = drift, r.reference = 0, r.rel_error = drift, r.tolerance = 1e-4;
    r.pass = std::isfinite(drift) && drift <= 1e-4;
    r.source = "energy conservation of a symplectic integrator (Hertz, e = 1, frictionless)";
    r.extra = {{"max_relative_deviation", emax}, {"particles", side * side * side}, {"steps", nsteps},
               {"contacts_end", s.pair_contacts() + s.wall_contacts()}, {"neighbour_builds", s.neighbour_builds()}};
    return r;
}

BRIDGELB_VALIDATION("dem-energy", "DEM: elastic frictionless gas of 1000 spheres conserves energy", energy);

}  // namespace
}  // namespace bridgelb::validation
