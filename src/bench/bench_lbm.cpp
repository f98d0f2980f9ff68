// Benchmark of the fused stream–collide kernel: a periodic n³ box full of fluid (a decaying
// shear wave, so the populations are not trivial), timed over `steps` steps after warm-up.
// Rheology `local-constant` runs the same Newtonian fluid through the local-viscosity path
// (strain rate, per-cell ω) to show its cost. The figure of merit is the roofline ratio: MLUPS × bytes per update (two FP64 buffers:
// 19 reads + 19 writes of 8 B = 304 B) over the STREAM-copy bandwidth measured in this process.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "bridgelb/bench/registry.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace {
using namespace bridgelb;

template <class Visc>
double time_steps(lbm::Fluid<>& fl, int steps, const Visc& visc) {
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
    const int steps = o.steps > 0 ? o.steps : int(std::max<std::int64_t>(5, 100000000LL / cells));

    lbm::Fluid<> fl(n, n, n);
    fl.set_viscosity(0.05);
    fl.set_collision(kind);
    const double k = 2 * std::numbers::pi / n;
    fl.initialise([&](int, int y, int, double& rho, std::array<double, 3>& u) {
        rho = 1.0;
        u = {0.01 * std::sin(k * y), 0.0, 0.0};
    });
    // Kernel and STREAM copy are measured in alternation and the best of each is kept, so a
    // burst of load from other processes on a shared machine hits both figures alike.
    const int rounds = 4;
    for (int k = 0; k < 3; ++k) local ? (void)fl.step(lbm::LocalConstant{0.05}) : (void)fl.step();  // warm-up
    double secs = 1e300, secs_other = 1e300, bw = 0;
    const bool nt = fl.streaming_stores();
    std::vector<double> all_mlups, all_bw;
    for (int r = 0; r < rounds; ++r) {
        const double s = local ? time_steps(fl, steps, lbm::LocalConstant{0.05})
                               : time_steps(fl, steps, lbm::Newtonian{});
        const double b = bench::stream_copy_bandwidth(std::size_t(1) << 28, 3);
        secs = std::min(secs, s);
        bw = std::max(bw, b);
        all_mlups.push_back(double(cells) * steps / s / 1e6);
        all_bw.push_back(b / 1e9);
        if (!local) {  // the other store flavour, for the record
            fl.set_streaming_stores(!nt);
            secs_other = std::min(secs_other, time_steps(fl, steps, lbm::Newtonian{}));
            fl.set_streaming_stores(nt);
        }
    }
    const double mlups = double(cells) * steps / secs / 1e6;
    const double bytes = 2.0 * lbm::d3q19::Q * sizeof(double);
    const double ratio = mlups * 1e6 * bytes / bw;
    if (o.json) {
        nlohmann::json j{{"benchmark", "lbm"},          {"n", n},
                         {"collision", o.collision},    {"rheology", o.rheology},
                         {"threads", threads},          {"steps", steps},
                         {"seconds", secs},             {"mlups", mlups},
                         {"bytes_per_update", bytes},   {"stream_copy_gbps", bw / 1e9},
                         {"roofline_ratio", ratio},      {"rounds", rounds},
                         {"mlups_rounds", all_mlups},   {"stream_copy_gbps_rounds", all_bw},
                         {"streaming_stores", nt}};
        if (!local) j[nt ? "mlups_plain_stores" : "mlups_streaming_stores"] = double(cells) * steps / secs_other / 1e6;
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
