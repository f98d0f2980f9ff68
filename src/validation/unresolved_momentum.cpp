// momentum-balance-unresolved: a closed (fully periodic, no walls, no gravity) box of fluid and
// colliding grains, through the full coupled path with dem::System. Fluid + grain momentum
// must stay at its initial value to 1e-10 relative over 1000 fluid steps: the drag, pressure
// and viscous forces the grains receive are taken from the fluid to round-off. (Walls would
// exchange momentum with the box, hence no walls.)
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <random>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/units/converter.hpp"
#include "bridgelb/unresolved/cfd_dem.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

validation::Result run() {
    const double dx = 1e-3, rho_f = 1000, mu = 0.1, d = 0.8e-3;
    const int n = 12, steps = 1000;
    units::ConverterInput ci;
    ci.dx = dx, ci.density = rho_f, ci.viscosity = mu, ci.velocity = 0.02, ci.length = d;
    ci.target_tau = 0.8;
    units::Converter conv(ci);
    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(conv.lattice_viscosity());
    fl.initialise(1.0, {0, 0, 0});
    dem::Params prm;
    prm.gravity = Vec3::Zero();
    dem::System sys(prm);
    dem::Species sp;
    sp.name = "glass", sp.density = 2500, sp.youngs_modulus = 1e6, sp.restitution = 0.5, sp.friction = 0.3;
    const int s = sys.add_species(sp);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> xs;
    while (xs.size() < 150) {  // random, non-overlapping, away from the periodic seam
        Vec3 x(d + (n * dx - 2 * d) * u(rng), d + (n * dx - 2 * d) * u(rng), d + (n * dx - 2 * d) * u(rng));
        bool ok = true;
        for (auto& y : xs) ok = ok && (x - y).norm() > 1.05 * d;
        if (ok) xs.push_back(x);
    }
    for (auto& x : xs) sys.add_particle(x, 0.5 * d, s, Vec3(0.04 * (u(rng) - 0.5), 0.04 * (u(rng) - 0.5), 0.04 * u(rng)));
    const int nsub = 50;
    unresolved::CouplingOptions o;
    o.kernel_width = 3.0;
    unresolved::CfdDem cd(fl, sys, conv, o, Vec3::Zero(), nsub);
    sys.check_time_step(conv.dt() / nsub);
    const Vec3 p0 = cd.fluid_momentum() + cd.grain_momentum();
    double scale = 0;
    for (std::size_t i = 0; i < sys.particles().size(); ++i) scale += sys.particles().m[i] * sys.particles().v[i].norm();
    double worst = 0, exchanged = 0;
    std::ofstream csv;
    if (!validation::output_dir().empty()) {
        csv.open(validation::output_dir() + "/unresolved-momentum.csv");
        csv << "step,fluid_z,grains_z,total_drift_rel\n";
    }
    for (int k = 1; k <= steps; ++k) {
        cd.step();
        const Vec3 pf = cd.fluid_momentum(), pg = cd.grain_momentum();
        const double drift = (pf + pg - p0).norm() / scale;
        worst = std::max(worst, drift);
        exchanged = std::max(exchanged, pf.norm() / scale);
        if (csv) csv << fmt::format("{},{:.9e},{:.9e},{:.3e}\n", k, pf[2], pg[2], drift);
    }
    auto r = validation::compare("momentum-balance-unresolved",
                                 "max over 1000 steps of |P_fluid + P_grains - P_0| / sum m|v_0|", worst, 0, 1e-10,
                                 "exact exchange (docs/design.md §6); reference study Eqs. 14-15");
    r.rel_error = worst;
    r.pass = worst <= 1e-10;
    r.extra["grains"] = sys.particles().size();
    r.extra["max_fluid_momentum_fraction"] = exchanged;
    r.extra["pair_contacts_at_end"] = sys.pair_contacts();
    r.extra["dem_neighbour_builds"] = sys.neighbour_builds();
    return r;
}

BRIDGELB_VALIDATION("momentum-balance-unresolved",
                    "closed periodic box of fluid and colliding grains: total momentum conserved to 1e-10", run);
}  // namespace
