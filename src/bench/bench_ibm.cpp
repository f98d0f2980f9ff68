// Benchmark "ibm": cost of the resolved-particle coupling on top of the fluid step.
// 128³ periodic box, 50 grains of d = 12 dx (random, non-overlapping, moving), TRT, power-law
// mud (n = 0.7) through the local-viscosity path (the default; --rheology newtonian for the
// constant-ω path). Prints the fluid-only MLUPS, the coupled MLUPS (forcing + fluid step +
// hydrodynamic loads + particle update) and their step-time ratio, best of 4 rounds run in
// alternation. The ratio's fluid-only step is the coupled fluid's own step (the kernel that
// reads the force field, as in the coupled step); a twin fluid without the field (the kernel of
// `bench lbm`) is timed in the same rounds and reported beside it. Figures only; nothing is
// asserted.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "bridgelb/bench/registry.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/motion.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/rheology/lattice.hpp"

namespace {
using namespace bridgelb;
using namespace bridgelb::ibm;

template <class Visc>
int run(const bench::Options& o, const Visc& visc, const char* rheo) {
    const int n = o.n > 0 ? o.n : 128;
    const int steps = o.steps > 0 ? o.steps : 20;
    const int rounds = 4;
    const int grains = 50;
    const double R = 6.0;
    const std::int64_t cells = std::int64_t(n) * n * n;
    const auto kind = o.collision == "bgk" ? lbm::CollisionKind::bgk : lbm::CollisionKind::trt;
    const double k = 2 * std::numbers::pi / n;
    auto make = [&](lbm::Fluid<>& f) {
        f.set_viscosity(0.1);
        f.set_collision(kind);
        f.initialise([&](int, int y, int, double& rho, std::array<double, 3>& u) {
            rho = 1.0;
            u = {0.01 * std::sin(k * y), 0.0, 0.0};
        });
    };
    // fl: the coupled fluid; its fluid-only steps run the same kernel as its coupled steps
    // (the one that reads the per-cell force field). plain: a twin without the field, the
    // kernel of a fluid-only run (`bench lbm`).
    lbm::Fluid<> fl(n, n, n), plain(n, n, n);
    make(fl), make(plain);
    fl.enable_force_field();

    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U01(0, 1);
    std::vector<ibm::Sphere> sp;
    while (int(sp.size()) < grains) {
        ibm::Sphere s;
        s.x = {n * U01(rng), n * U01(rng), n * U01(rng)}, s.radius = R, s.density = 2.0;
        s.v = {0.01 * (U01(rng) - 0.5), 0.01 * (U01(rng) - 0.5), 0.01 * (U01(rng) - 0.5)};
        bool ok = true;
        for (const auto& q : sp) {
            ibm::V3 d = s.x - q.x;
            for (int a = 0; a < 3; ++a) d[a] -= n * std::round(d[a] / n);
            ok = ok && ibm::norm(d) > 2 * R + 2;
        }
        if (ok) sp.push_back(s);
    }
    std::vector<ibm::Body> bodies(sp.size());
    auto sync = [&] {
        for (std::size_t i = 0; i < sp.size(); ++i) bodies[i] = {sp[i].x, sp[i].v, sp[i].w, sp[i].radius};
    };
    sync();
    ibm::ResolvedCoupling cp;
    cp.initialise(fl, std::span<const ibm::Body>(bodies));
    std::vector<ibm::V3> F(sp.size()), T(sp.size());
    using clock = std::chrono::steady_clock;
    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    double t_force = 0, t_loads = 0;
    auto coupled_step = [&] {
        const auto a = clock::now();
        cp.before_fluid(fl, std::span<const ibm::Body>(bodies));
        const auto b = clock::now();
        fl.step(visc);
        const auto c = clock::now();
        cp.after_fluid(fl, std::span<const ibm::Body>(bodies), F, T);
        for (std::size_t i = 0; i < sp.size(); ++i) ibm::advance(sp[i], F[i], T[i]);
        sync();
        const auto d = clock::now();
        t_force += sec(a, b), t_loads += sec(c, d);
    };
    for (int s = 0; s < 2; ++s) plain.step(visc), coupled_step();  // warm-up

    // Rounds in alternation (plain fluid, the coupled fluid's own fluid-only steps, coupled
    // steps), the best of each kept, so a burst of load from other processes on a shared
    // machine hits all three alike. The fluid-only steps of fl keep the last IB force in the
    // field (same kernel, same work; the grains wait).
    struct Best {
        double coupled = 1e300, fluid = 1e300, plain = 1e300, force = 0, loads = 0;
        ibm::ForcingTimings ft;
    } best;
    std::vector<double> ratio_rounds;
    for (int r = 0; r < rounds; ++r) {
        const double tp = bench::time_steps(steps, [&] { plain.step(visc); }) / steps;
        const double tf = bench::time_steps(steps, [&] { fl.step(visc); }) / steps;
        // The enclosed fluid moved during those steps: restart the momentum difference here
        // rather than charge it to the next coupled step's load (not timed).
        cp.initialise(fl, std::span<const ibm::Body>(bodies));
        t_force = t_loads = 0;
        cp.forcing().reset_timings();
        const double tc = bench::time_steps(steps, coupled_step) / steps;
        ratio_rounds.push_back(tc / tf);
        best.plain = std::min(best.plain, tp), best.fluid = std::min(best.fluid, tf);
        if (tc < best.coupled)
            best.coupled = tc, best.force = t_force / steps, best.loads = t_loads / steps,
            best.ft = cp.forcing().timings();
    }
    auto mlups = [&](double s) { return double(cells) / s / 1e6; };
    const double ratio = best.coupled / best.fluid;
    const int threads = omp_get_max_threads();
    const auto& ft = best.ft;
    if (o.json) {
        nlohmann::json j{{"benchmark", "ibm"},
                         {"n", n},
                         {"grains", grains},
                         {"d", 2 * R},
                         {"markers", cp.forcing().markers()},
                         {"stencil_cells", cp.forcing().stencil_cells()},
                         {"collision", o.collision},
                         {"rheology", rheo},
                         {"threads", threads},
                         {"steps", steps},
                         {"rounds", rounds},
                         {"fluid_mlups", mlups(best.fluid)},
                         {"fluid_no_field_mlups", mlups(best.plain)},
                         {"coupled_mlups", mlups(best.coupled)},
                         {"coupled_over_fluid_step", ratio},
                         {"coupled_over_fluid_step_rounds", ratio_rounds},
                         {"coupled_over_no_field_step", best.coupled / best.plain},
                         {"fluid_step_s", best.fluid},
                         {"coupled_step_s", best.coupled},
                         {"forcing_s_per_step", best.force},
                         {"loads_and_motion_s_per_step", best.loads},
                         {"forcing_breakdown_s_per_step",
                          {{"stencil", ft.stencil / steps},
                           {"predict", ft.predict / steps},
                           {"markers", ft.markers / steps},
                           {"sweeps", ft.sweeps / steps}}},
                         {"target_ratio", 1.3}};
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("ibm %d^3, %d grains d=%.0f, %s %s, %d threads, %d steps x %d rounds (best): "
                    "fluid %.1f MLUPS (%.1f without the force field), coupled %.1f MLUPS, "
                    "coupled/fluid step %.3f (target <= 1.3); forcing %.4f s/step, loads+motion "
                    "%.4f s/step, %zu markers, %zu stencil cells\n",
                    n, grains, 2 * R, o.collision.c_str(), rheo, threads, steps, rounds,
                    mlups(best.fluid), mlups(best.plain), mlups(best.coupled), ratio, best.force,
                    best.loads, cp.forcing().markers(), cp.forcing().stencil_cells());
    }
    return 0;
}

int bench_ibm(const bench::Options& o) {
    if (o.threads > 0) omp_set_num_threads(o.threads);
    if (o.collision != "trt" && o.collision != "bgk")
        throw InputError("bench ibm: --collision must be bgk or trt (got '" + o.collision + "')");
    // Default: power-law mud, the case of the target (the registry's default is empty).
    const std::string rh = o.rheology.empty() ? "power-law" : o.rheology;
    if (rh == "newtonian") return run(o, lbm::Newtonian{}, "newtonian");
    if (rh != "power-law")
        throw InputError("bench ibm: --rheology must be power-law (default) or newtonian (got '" +
                         rh + "')");
    // Power-law mud, lattice units: n = 0.7, ν = 0.1 at γ̇ = 1e-3; clamp keeps τ in [0.515, 3.5].
    rheology::LatticeViscosity<rheology::PowerLaw> pl;
    pl.law.n = 0.7, pl.law.K = 0.1 * std::pow(1e-3, 0.3);
    pl.nu_min = 0.005, pl.nu_max = 1.0, pl.shear_rate_floor = 1e-7;
    return run(o, pl, "power-law n=0.7");
}

BRIDGELB_BENCH("ibm", "resolved-particle coupling: fluid-only vs coupled MLUPS, 50 grains d=12 in 128^3", bench_ibm);
}  // namespace
