// Benchmark of the stream–collide kernel with a rheology law's local viscosity
// (`bridgelb bench lbm-rheology [--rheology power-law|bingham|herschel-bulkley|carreau|newtonian]`).
// A periodic n³ box with a decaying shear wave (so the shear rate, hence ν, varies per cell
// and some cells are clamped), timed after warm-up; the Newtonian kernel is timed in the same
// process for comparison. Roofline: MLUPS × bytes per update / STREAM-copy bandwidth measured
// here. The local path moves 304 B of populations plus the per-cell ω (read + write), ν and
// γ̇ (written): 336 B per update; the ratio is given for both 336 B and the 304 B convention of
// the Newtonian figure.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "bridgelb/bench/registry.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/rheology/lattice.hpp"

namespace {
using namespace bridgelb;

template <class Visc>
double time_steps(lbm::Fluid<>& fl, int steps, const Visc& visc, long long& clamped) {
    for (int k = 0; k < 3; ++k) fl.step(visc);  // warm-up, builds the link tables
    clamped = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) {
        auto st = fl.step(visc);
        clamped += st.clamped_low + st.clamped_high;
    }
    auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count();
}

// Lattice-unit laws whose viscosity spans roughly tau 0.55–5 over the shear wave's rates
// (γ̇ up to 2π·0.01/n ≈ 5e-4 at n = 128).
rheology::Law bench_law(const std::string& name) {
    if (name == "power-law") return rheology::PowerLaw{5e-4, 0.5};
    if (name == "bingham") return rheology::Bingham{0.02, 5e-6, 1e5};
    if (name == "herschel-bulkley") return rheology::HerschelBulkley{5e-6, 5e-4, 0.5, 1e5};
    if (name == "carreau") return rheology::Carreau{1.0, 0.02, 1e4, 0.5};
    if (name == "newtonian") return rheology::Newtonian{0.05};
    throw InputError("bench lbm-rheology: --rheology must be one of newtonian-local, power-law, bingham, "
                     "herschel-bulkley, carreau (got '" + name + "')");
}

lbm::Fluid<> make_fluid(int n, lbm::CollisionKind kind) {
    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(0.05);
    fl.set_collision(kind);
    const double k = 2 * std::numbers::pi / n;
    fl.initialise([&](int, int y, int, double& rho, std::array<double, 3>& u) {
        rho = 1.0;
        u = {0.01 * std::sin(k * y), 0.0, 0.0};
    });
    return fl;
}

int bench_rheology(const bench::Options& o) {
    const int n = o.n > 0 ? o.n : 128;
    lbm::CollisionKind kind;
    if (o.collision == "trt") kind = lbm::CollisionKind::trt;
    else if (o.collision == "bgk") kind = lbm::CollisionKind::bgk;
    else throw InputError("bench lbm-rheology: --collision must be bgk or trt (got '" + o.collision + "')");
    // The registry's default --rheology is "newtonian"; this benchmark is about the laws, so the
    // default means power-law, "newtonian-local" the Newtonian law through the local path; the
    // plain Newtonian kernel is always timed beside it.
    const std::string law_name = o.rheology.empty() || o.rheology == "newtonian" ? "power-law"
                                 : o.rheology == "newtonian-local"             ? "newtonian"
                                                                               : o.rheology;
    const rheology::Law law = bench_law(law_name);
    const int threads = omp_get_max_threads();
    const std::int64_t cells = std::int64_t(n) * n * n;
    const int steps = o.steps > 0 ? o.steps : int(std::max<std::int64_t>(10, 100000000LL / cells));

    const auto policy = rheology::make_policy(law, rheology::nu_of_tau(0.51), rheology::nu_of_tau(5.0), 1e-12);
    long long clamped = 0, dummy = 0;
    double secs = 0;
    {
        auto fl = make_fluid(n, kind);
        fl.reset_local_viscosity(0.05);
        rheology::visit(policy, [&](const auto& visc) { secs = time_steps(fl, steps, visc, clamped); });
    }
    double secs_newt = 0;
    {
        auto fl = make_fluid(n, kind);
        secs_newt = time_steps(fl, steps, lbm::Newtonian{}, dummy);
    }
    const double mlups = double(cells) * steps / secs / 1e6;
    const double mlups_newt = double(cells) * steps / secs_newt / 1e6;
    const double bytes_pop = 2.0 * lbm::d3q19::Q * sizeof(double);
    const double bytes = bytes_pop + 4.0 * sizeof(double);
    const double bw = bench::stream_copy_bandwidth();
    const double ratio = mlups * 1e6 * bytes / bw;
    const double ratio_304 = mlups * 1e6 * bytes_pop / bw;
    const double ratio_newt = mlups_newt * 1e6 * bytes_pop / bw;
    const double clamped_frac = double(clamped) / (double(cells) * steps);
    const std::string lname = rheology::law_name(law);
    if (o.json) {
        nlohmann::json j{{"benchmark", "lbm-rheology"},
                         {"n", n},
                         {"collision", o.collision},
                         {"rheology", lname},
                         {"threads", threads},
                         {"steps", steps},
                         {"seconds", secs},
                         {"mlups", mlups},
                         {"bytes_per_update", bytes},
                         {"stream_copy_gbps", bw / 1e9},
                         {"roofline_ratio", ratio},
                         {"roofline_ratio_304B", ratio_304},
                         {"clamped_fraction", clamped_frac},
                         {"newtonian_mlups", mlups_newt},
                         {"newtonian_roofline_ratio", ratio_newt},
                         {"slowdown_vs_newtonian", mlups_newt / mlups}};
        std::cout << j.dump() << std::endl;
    } else {
        std::printf("lbm-rheology %d^3 %s %s, %d threads, %d steps: %.1f MLUPS, %.0f B/update, STREAM copy "
                    "%.2f GB/s, roofline ratio %.3f (%.3f at 304 B); clamped %.1f%% of updates; Newtonian "
                    "kernel %.1f MLUPS, ratio %.3f\n",
                    n, o.collision.c_str(), lname.c_str(), threads, steps, mlups, bytes, bw / 1e9, ratio, ratio_304,
                    100 * clamped_frac, mlups_newt, ratio_newt);
    }
    return 0;
}

BRIDGELB_BENCH("lbm-rheology", "stream-collide throughput with a rheology law's local viscosity vs the roofline",
               bench_rheology);
}  // namespace
