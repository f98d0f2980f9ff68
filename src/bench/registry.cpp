#include "bridgelb/bench/registry.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>

namespace bridgelb::bench {
namespace {
std::map<std::string, Bench>& table() {
    static std::map<std::string, Bench> b;
    return b;
}
}  // namespace

bool add_bench(Bench b) {
    auto name = b.name;
    table()[name] = std::move(b);
    return true;
}

std::vector<Bench> all_benches() {
    std::vector<Bench> out;
    for (auto& [n, b] : table()) out.push_back(b);
    return out;
}

const Bench* find_bench(const std::string& name) {
    auto it = table().find(name);
    return it == table().end() ? nullptr : &it->second;
}

double stream_copy_bandwidth(std::size_t bytes_per_array, int repeats) {
    const std::size_t n = bytes_per_array / sizeof(double);
    std::unique_ptr<double[]> a(new double[n]), b(new double[n]);
    // First touch in parallel so pages land where the threads run.
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = 1.0 + double(i % 7), b[i] = 0.0;
    double best = 0;
    for (int r = 0; r < repeats; ++r) {
        auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) b[i] = a[i];
        auto t1 = std::chrono::steady_clock::now();
        double s = std::chrono::duration<double>(t1 - t0).count();
        best = std::max(best, 2.0 * double(n) * sizeof(double) / s);
        std::swap(a, b);
    }
    return best;
}

double stream_update_bandwidth(std::size_t bytes, int repeats) {
    const std::size_t n = bytes / sizeof(double);
    std::unique_ptr<double[]> a(new double[n]);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = 1.0 + double(i % 7);
    double best = 0;
    for (int r = 0; r < repeats; ++r) {
        // Alternate the factor so the values stay bounded over any number of repeats.
        const double s = r % 2 == 0 ? 1.0000001 : 1.0 / 1.0000001;
        auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) a[i] *= s;
        auto t1 = std::chrono::steady_clock::now();
        double secs = std::chrono::duration<double>(t1 - t0).count();
        best = std::max(best, 2.0 * double(n) * sizeof(double) / secs);
    }
    return best;
}

RoundsResult time_against_copy(int rounds, const std::vector<std::function<double()>>& kernels,
                               std::size_t update_bytes) {
    RoundsResult r;
    r.best_seconds.assign(kernels.size(), 1e300);
    r.seconds_rounds.resize(kernels.size());
    for (int k = 0; k < rounds; ++k) {
        for (std::size_t j = 0; j < kernels.size(); ++j) {
            const double s = kernels[j]();
            r.best_seconds[j] = std::min(r.best_seconds[j], s);
            r.seconds_rounds[j].push_back(s);
        }
        const double b = stream_copy_bandwidth(std::size_t(1) << 28, 3);
        r.copy_bandwidth = std::max(r.copy_bandwidth, b);
        r.copy_rounds.push_back(b);
        const double u = stream_update_bandwidth(update_bytes, 3);
        r.update_bandwidth = std::max(r.update_bandwidth, u);
        r.update_rounds.push_back(u);
    }
    return r;
}

}  // namespace bridgelb::bench
