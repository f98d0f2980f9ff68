#include "bridgelb/unresolved/smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bridgelb::unresolved {

int kernel_weights(const KernelDomain& dom, const std::array<double, 3>& p, double width,
                   std::vector<Weight>& out) {
    const double h = 0.5 * width;
    const int n[3] = {dom.nx, dom.ny, dom.nz};
    int lo[3], hi[3];
    double wt[3][64];
    for (int a = 0; a < 3; ++a) {
        // cells whose centre c + ½ lies within (p − h, p + h)
        lo[a] = int(std::ceil(p[a] - 0.5 - h));
        hi[a] = int(std::floor(p[a] - 0.5 + h));
        if (hi[a] - lo[a] + 1 > 64) hi[a] = lo[a] + 63;  // width ≤ 64 cells
        for (int c = lo[a]; c <= hi[a]; ++c) {
            const double r = (c + 0.5 - p[a]) / h;
            wt[a][c - lo[a]] = std::abs(r) < 1 ? 1.0 + std::cos(std::numbers::pi * r) : 0.0;
        }
    }
    const std::size_t start = out.size();
    const bool wider_than_box = width > std::min({n[0], n[1], n[2]});
    double sum = 0;
    auto wrap = [&](int c, int a, bool& ok) {
        if (c >= 0 && c < n[a]) return c;
        if (!dom.periodic[a]) { ok = false; return c; }
        c %= n[a];
        return c < 0 ? c + n[a] : c;
    };
    for (int k = lo[2]; k <= hi[2]; ++k) {
        bool okz = true;
        const int z = wrap(k, 2, okz);
        if (!okz) continue;
        for (int j = lo[1]; j <= hi[1]; ++j) {
            bool oky = true;
            const int y = wrap(j, 1, oky);
            if (!oky) continue;
            const double wyz = wt[2][k - lo[2]] * wt[1][j - lo[1]];
            if (wyz == 0) continue;
            for (int i = lo[0]; i <= hi[0]; ++i) {
                bool okx = true;
                const int x = wrap(i, 0, okx);
                if (!okx) continue;
                const double w = wyz * wt[0][i - lo[0]];
                if (w == 0) continue;
                const std::int64_t cell = (std::int64_t(z) * dom.ny + y) * dom.nx + x;
                if (!dom.solid.empty() && dom.solid[cell]) continue;
                // a kernel wider than a periodic box would visit a cell twice: merge (only then
                // is the search over this grain's entries needed)
                bool merged = false;
                for (std::size_t q = start; wider_than_box && q < out.size(); ++q)
                    if (out[q].cell == cell) {
                        out[q].w += w, merged = true;
                        break;
                    }
                if (!merged) out.push_back({cell, w});
                sum += w;
            }
        }
    }
    if (sum <= 0) {
        out.resize(start);
        int c[3];
        for (int a = 0; a < 3; ++a) {
            bool ok = true;
            c[a] = std::clamp(wrap(int(std::floor(p[a])), a, ok), 0, n[a] - 1);
        }
        out.push_back({(std::int64_t(c[2]) * dom.ny + c[1]) * dom.nx + c[0], 1.0});
        return 1;
    }
    const double inv = 1.0 / sum;
    for (std::size_t q = start; q < out.size(); ++q) out[q].w *= inv;
    return int(out.size() - start);
}

}  // namespace bridgelb::unresolved
