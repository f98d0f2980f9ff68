// Benchmark "dem": the issue-4 packed bed. 20 000 spheres (0.6 and 1.2 mm, 50/50 by number,
// 1150 kg/m³, E = 10 MPa, ν = 0.3, e = 0.5, μ = μ_r = 0.75, cohesion 1 MJ/m³; hertz +
// history + sjkr + cdt; dt = 1e-6 s) poured into a 20 × 20 mm box and settled into a bed; then
// particle-steps per second in the packed phase with 1 and 2 threads, the mean contacts per
// particle, and the STREAM copy bandwidth of the same process (the force loop is memory-bound
// only partly; the ratio shows how far it is from streaming its data once per step).
// --n sets the particle count, --steps the timed steps per thread count.
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bridgelb/bench/registry.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/dem/system.hpp"

namespace bridgelb::bench {
namespace {

using namespace bridgelb::dem;

int run(const Options& o) {
    const std::size_t n = o.n > 0 ? std::size_t(o.n) : 20000;
    const int steps = o.steps > 0 ? o.steps : 2000;
    const double dt = 1e-6, L = 20e-3;
    const int max_threads = o.threads > 0 ? o.threads : omp_get_max_threads();
    Params pr;
    System s(pr);
    Species sp;
    sp.name = "lcm", sp.density = 1150, sp.youngs_modulus = 10e6, sp.poisson_ratio = 0.3;
    sp.restitution = 0.5, sp.friction = 0.75, sp.rolling_friction = 0.75, sp.cohesion = 1e6;
    const int a = s.add_species(sp);
    s.set_wall_material({10e6, 0.3});
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::Cdt, CohesionLaw::Sjkr};
    // Mean grain volume 0.509 mm³. Random sequential insertion of this bidisperse mix jams
    // near 0.29 solids fraction, so grains are inserted loose (0.22) and settle into the bed.
    const double vol = double(n) * 0.5 * M_PI / 6 * (std::pow(0.6e-3, 3) + std::pow(1.2e-3, 3));
    const double H = vol / (L * L * 0.22);
    for (int k = 0; k < 3; ++k) {
        Vec3 nn = Vec3::Zero();
        nn[k] = -1;
        s.add_wall(geometry::make_half_space(nn, 0.0));
        if (k < 2) {
            nn[k] = 1;
            s.add_wall(geometry::make_half_space(nn, L));
        }
    }
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(L, L, H));
    req.count = n;
    req.seed = 1;
    req.mix = {{a, 1.0, SizeDistribution::classes({0.6e-3, 1.2e-3}, {0.5, 0.5}, SizeDistribution::Basis::Number)}};
    auto t0 = std::chrono::steady_clock::now();
    insert_random(s, req);
    const double t_insert = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Pour and settle. To keep the bench short the pour runs under 10 g (impacts of ≤ 2.5 m/s
    // still last ≥ 35 steps) until the bed is packed (mean coordination ≥ 4, kinetic energy
    // per grain below that of a small grain at 1 cm/s), then relaxes for 5000 steps under g.
    omp_set_num_threads(max_threads);
    t0 = std::chrono::steady_clock::now();
    const double m_small = 1150 * M_PI / 6 * std::pow(0.6e-3, 3);
    int settle_steps = 0;
    s.params().gravity = Vec3(0, 0, -98.1);
    while (settle_steps < 60000) {
        s.advance(1000, dt);
        settle_steps += 1000;
        if (s.mean_coordination() >= 4 && s.kinetic_energy() / n < 0.5 * m_small * 1e-4) break;
    }
    s.params().gravity = Vec3(0, 0, -9.81);
    s.advance(5000, dt);
    settle_steps += 5000;
    const double t_settle = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json out = {{"benchmark", "dem"}, {"particles", n}, {"dt_s", dt}, {"insert_s", t_insert},
                          {"settle_steps", settle_steps}, {"settle_s", t_settle}};
    double zmax = 0;
    for (std::size_t i = 0; i < s.particles().size(); ++i) zmax = std::max(zmax, s.particles().x[i].z());
    out["bed_height_m"] = zmax;
    nlohmann::json runs = nlohmann::json::array();
    for (int th : {1, 2}) {
        if (th > max_threads && th > 1) break;
        omp_set_num_threads(th);
        s.advance(100, dt);  // warm up
        const auto b0 = s.neighbour_builds();
        t0 = std::chrono::steady_clock::now();
        s.advance(steps, dt);
        const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = double(n) * steps / w;
        runs.push_back({{"threads", th}, {"particle_steps_per_s", rate}, {"seconds", w}, {"steps", steps},
                        {"neighbour_builds", s.neighbour_builds() - b0},
                        {"mean_contacts_per_particle", s.mean_coordination()}});
    }
    omp_set_num_threads(max_threads);
    out["runs"] = runs;
    out["pair_contacts"] = s.pair_contacts();
    out["wall_contacts"] = s.wall_contacts();
    out["mean_contacts_per_particle"] = s.mean_coordination();
    out["kinetic_energy_J"] = s.kinetic_energy();
    out["stream_copy_GBps"] = stream_copy_bandwidth(std::size_t(1) << 27, 3) / 1e9;
    out["target_particle_steps_per_s_2_threads"] = 6e6;
    if (o.json) {
        std::cout << out.dump() << std::endl;
    } else {
        std::cout << fmt::format("dem bench: {} particles, settled in {} steps ({:.1f} s), bed height {:.2f} mm\n", n,
                                 settle_steps, t_settle, zmax * 1e3);
        for (auto& r : runs)
            std::cout << fmt::format("  {} thread(s): {:.3g} particle-steps/s, {:.2f} contacts per particle\n",
                                     int(r["threads"]), double(r["particle_steps_per_s"]),
                                     double(r["mean_contacts_per_particle"]));
        std::cout << fmt::format("  STREAM copy {:.1f} GB/s\n", double(out["stream_copy_GBps"]));
    }
    return 0;
}

}  // namespace
BRIDGELB_BENCH("dem", "DEM packed bed of 20k cohesive grains: particle-steps/s with 1 and 2 threads", run);
}  // namespace bridgelb::bench
