// bench unresolved: one coupled unresolved step (docs/design.md §2) on a 100³ lattice with 20 000
// grains — the step time split into coupling (void fraction, interpolation, drag, spreading,
// before + after the fluid), fluid (porous stream–collide) and DEM (substeps with contacts),
// reported with the STREAM-copy roofline of the fluid part.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "bridgelb/bench/registry.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/units/converter.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace {
using namespace bridgelb;
using clk = std::chrono::steady_clock;

int bench_unresolved(const bench::Options& o) {
    if (o.threads > 0) omp_set_num_threads(o.threads);
    const int n = o.n > 0 ? o.n : 100;
    const int steps = o.steps > 0 ? o.steps : 10;
    const std::size_t grains = std::size_t(20000.0 * double(n) * n * n / 1e6);
    const double dx = 1e-3, d = 0.6e-3, rho_f = 1000;
    units::ConverterInput ci;
    ci.dx = dx, ci.density = rho_f, ci.viscosity = 0.05, ci.velocity = 0.05, ci.length = d;
    ci.target_tau = 0.8;
    units::Converter conv(ci);
    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(conv.lattice_viscosity());
    // a closed bottom and top, periodic sides
    fl.set_face(lbm::z_lo, lbm::FaceCondition::wall()), fl.set_face(lbm::z_hi, lbm::FaceCondition::wall());
    // The same box without the porous formulation: the plain fluid step it is compared with.
    lbm::Fluid<> plain(n, n, n);
    plain.set_viscosity(conv.lattice_viscosity());
    plain.set_face(lbm::z_lo, lbm::FaceCondition::wall()), plain.set_face(lbm::z_hi, lbm::FaceCondition::wall());
    dem::Params prm;
    dem::System sys(prm);
    dem::Species sp;
    sp.name = "lcm", sp.density = 2500, sp.youngs_modulus = 5e6;
    const int s = sys.add_species(sp);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    // jittered lattice of grains filling the box (non-overlapping)
    const int per = int(std::ceil(std::cbrt(double(grains))));
    const double a = n * dx / per;
    std::size_t placed = 0;
    for (int k = 0; k < per && placed < grains; ++k)
        for (int j = 0; j < per && placed < grains; ++j)
            for (int i = 0; i < per && placed < grains; ++i, ++placed)
                sys.add_particle(Vec3((i + 0.5 + 0.2 * (u(rng) - 0.5)) * a, (j + 0.5 + 0.2 * (u(rng) - 0.5)) * a,
                                      (k + 0.5 + 0.2 * (u(rng) - 0.5)) * a),
                                 0.5 * d, s, Vec3(0, 0, -0.01));
    const int nsub = 10;
    const double dt_dem = conv.dt() / nsub;
    sys.params().dt_override = true;  // timing only
    unresolved::CouplingOptions opt;
    opt.kernel_width = 3.0;
    unresolved::Coupling cpl(opt);
    fl.initialise(1.0, {0, 0, 0});
    const std::size_t N = sys.particles().size();
    std::vector<Vec3> xl(N), vl(N), other(N), f(N);
    std::vector<double> dl(N, d / dx), ml(N);
    double t_cpl = 0, t_fl = 0, t_dem = 0;
    auto run = [&](bool timed) {
        auto t0 = clk::now();
        auto& p = sys.particles();
        for (std::size_t i = 0; i < N; ++i) {
            xl[i] = p.x[i] / dx;
            vl[i] = p.v[i] * (conv.dt() / dx);
            ml[i] = p.m[i] / (rho_f * dx * dx * dx);
            other[i] = ml[i] * conv.to_lattice_acceleration(1.0) * prm.gravity;
        }
        cpl.before_fluid(fl, unresolved::GrainsView{xl, vl, dl, ml, {}, other, {}, {}});
        auto t1 = clk::now();
        fl.step();
        auto t2 = clk::now();
        cpl.after_fluid(fl, f);
        for (std::size_t i = 0; i < N; ++i) {
            Vec3 F(conv.to_si_force(f[i][0]), conv.to_si_force(f[i][1]), conv.to_si_force(f[i][2]));
            p.f[i] += F - p.fext[i];
            p.fext[i] = F;
        }
        auto t3 = clk::now();
        sys.advance(nsub, dt_dem);
        auto t4 = clk::now();
        if (timed) {
            t_cpl += std::chrono::duration<double>(t1 - t0).count() + std::chrono::duration<double>(t3 - t2).count();
            t_fl += std::chrono::duration<double>(t2 - t1).count();
            t_dem += std::chrono::duration<double>(t4 - t3).count();
        }
    };
    run(false);  // warm-up (neighbour list, link tables)
    plain.initialise(1.0, {0, 0, 0});
    plain.step();
    double t_plain = 0;
    for (int k = 0; k < steps; ++k) {  // interleaved, so both see the same machine
        run(true);
        auto t0 = clk::now();
        plain.step();
        t_plain += std::chrono::duration<double>(clk::now() - t0).count();
    }
    const double porous_ratio = t_fl / t_plain;
    // The two fluid steps back to back, with the coupling's fields as the last coupled step
    // left them: the kernels' own ratio, without the cache and TLB state the coupling and the
    // DEM leave behind them in the coupled step.
    double t_porous_alone = 0, t_plain_alone = 0;
    for (int k = 0; k < steps; ++k) {
        auto t0 = clk::now();
        fl.step();
        auto t1 = clk::now();
        plain.step();
        auto t2 = clk::now();
        t_porous_alone += std::chrono::duration<double>(t1 - t0).count();
        t_plain_alone += std::chrono::duration<double>(t2 - t1).count();
    }
    const double alone_ratio = t_porous_alone / t_plain_alone;
    const double cells = double(n) * n * n;
    const double per_step = (t_cpl + t_fl + t_dem) / steps;
    const double mlups = cells * steps / t_fl / 1e6;
    const double bytes = 2.0 * lbm::d3q19::Q * sizeof(double);
    const double bw = std::max(bench::stream_copy_bandwidth(), bench::stream_update_bandwidth());  // see bench lbm
    const int threads = omp_get_max_threads();
    if (o.json) {
        nlohmann::json j{{"benchmark", "unresolved"}, {"n", n}, {"cells", cells}, {"grains", N},
                         {"threads", threads}, {"steps", steps}, {"dem_substeps", nsub},
                         {"step_s", per_step}, {"fluid_s", t_fl / steps}, {"coupling_s", t_cpl / steps},
                         {"dem_s", t_dem / steps}, {"fluid_mlups", mlups}, {"roofline_gbps", bw / 1e9},
                         {"fluid_roofline_ratio", mlups * 1e6 * bytes / bw}, {"pair_contacts", sys.pair_contacts()},
                         {"plain_fluid_s", t_plain / steps}, {"porous_over_plain", porous_ratio},
                         {"porous_alone_s", t_porous_alone / steps}, {"plain_alone_s", t_plain_alone / steps},
                         {"porous_over_plain_alone", alone_ratio}};
        std::cout << j.dump() << std::endl;
    } else {
        std::printf("unresolved %d^3 cells, %zu grains, %d threads, %d steps (%d DEM substeps each): %.1f ms/step = "
                    "fluid %.1f + coupling %.1f + DEM %.1f ms; fluid %.1f MLUPS, roofline ratio %.3f (faster of STREAM copy "
                    "and in-place update %.2f GB/s)\n",
                    n, N, threads, steps, nsub, 1e3 * per_step, 1e3 * t_fl / steps, 1e3 * t_cpl / steps,
                    1e3 * t_dem / steps, mlups, mlups * 1e6 * bytes / bw, bw / 1e9);
        std::printf("porous fluid step %.2f ms against the plain fluid step of the same box %.2f ms: ratio %.3f\n",
                    1e3 * t_fl / steps, 1e3 * t_plain / steps, porous_ratio);
        std::printf("the two fluid steps back to back (no coupling or DEM between them): porous %.2f ms, plain %.2f ms: "
                    "ratio %.3f\n",
                    1e3 * t_porous_alone / steps, 1e3 * t_plain_alone / steps, alone_ratio);
    }
    return 0;
}

BRIDGELB_BENCH("unresolved", "unresolved CFD-DEM step, 20k grains in 1M cells: fluid / coupling / DEM split",
               bench_unresolved);
}  // namespace
