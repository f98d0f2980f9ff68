// Benchmark of the fused stream–collide kernel: a periodic n³ box full of fluid (a decaying
// shear wave, so the populations are not trivial), timed over `steps` steps after warm-up.
// The figure of merit is the roofline ratio: MLUPS × bytes per update (two FP64 buffers:
// 19 reads + 19 writes of 8 B = 304 B) over the STREAM-copy bandwidth measured in this process.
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

namespace {
using namespace bridgelb;

template <class Visc>
double time_steps(lbm::Fluid<>& fl, int steps, const Visc& visc) {
    for (int k = 0; k < 3; ++k) fl.step(visc);  // warm-up, builds the link tables
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) fl.step(visc);
    auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count();
}

int bench_lbm(const bench::Options& o) {
    const int n = o.n > 0 ? o.n : 128;
    lbm::CollisionKind kind;
    if (o.collision == "trt") kind = lbm::CollisionKind::trt;
    else if (o.collision == "bgk") kind = lbm::CollisionKind::bgk;
    else throw InputError("bench lbm: --collision must be bgk or trt (got '" + o.collision + "')");
    const bool local = o.rheology == "local-constant";
    if (!local && o.rheology != "newtonian")
        throw InputError("bench lbm: --rheology must be newtonian or local-constant (the rheology laws "
                         "have their own benchmark); got '" + o.rheology + "'");
    const int threads = omp_get_max_threads();
    const std::int64_t cells = std::int64_t(n) * n * n;
    const int steps = o.steps > 0 ? o.steps : int(std::max<std::int64_t>(10, 400000000LL / cells));

    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(0.05);
    fl.set_collision(kind);
    const double k = 2 * std::numbers::pi / n;
    fl.initialise([&](int, int y, int, double& rho, std::array<double, 3>& u) {
        rho = 1.0;
        u = {0.01 * std::sin(k * y), 0.0, 0.0};
    });
    const double secs = local ? time_steps(fl, steps, lbm::LocalConstant{0.05})
                              : time_steps(fl, steps, lbm::Newtonian{});
    const double mlups = double(cells) * steps / secs / 1e6;
    const double bytes = 2.0 * lbm::d3q19::Q * sizeof(double);
    const double bw = bench::stream_copy_bandwidth();
    const double ratio = mlups * 1e6 * bytes / bw;
    if (o.json) {
        nlohmann::json j{{"benchmark", "lbm"},          {"n", n},
                         {"collision", o.collision},    {"rheology", o.rheology},
                         {"threads", threads},          {"steps", steps},
                         {"seconds", secs},             {"mlups", mlups},
                         {"bytes_per_update", bytes},   {"stream_copy_gbps", bw / 1e9},
                         {"roofline_ratio", ratio}};
        std::cout << j.dump() << std::endl;
    } else {
        std::printf("lbm %d^3 %s %s, %d threads, %d steps: %.1f MLUPS, %.0f B/update, STREAM copy "
                    "%.2f GB/s, roofline ratio %.3f\n",
                    n, o.collision.c_str(), o.rheology.c_str(), threads, steps, mlups, bytes, bw / 1e9, ratio);
    }
    return 0;
}

BRIDGELB_BENCH("lbm", "D3Q19 fused stream-collide throughput vs the STREAM-copy roofline", bench_lbm);
}  // namespace
