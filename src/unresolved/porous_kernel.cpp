#include "bridgelb/unresolved/porous_kernel.hpp"

#include <omp.h>

namespace bridgelb::unresolved {

void porous_stream_collide(const PorousStepData& s) {
    using namespace lbm::d3q19;
    const lbm::Grid& g = s.grid;
    const std::int64_t C = g.cells;
    std::int64_t off[Q];
    for (int q = 0; q < Q; ++q) off[q] = q * C - g.offset(cx[q], cy[q], cz[q]);
    const int nx = g.nx, ny = g.ny, nz = g.nz;
#pragma omp parallel for collapse(2) schedule(static)
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y) {
            const std::int64_t base = g.index(0, y, z);
            const std::int64_t lbase = g.linear(0, y, z);
            for (int x = 0; x < nx; ++x) {
                const std::int64_t i = base + x, l = lbase + x;
                if (s.solid[l]) continue;
                double f[Q];
                for (int q = 0; q < Q; ++q) f[q] = s.src[i + off[q]];  // pull from x − c_q
                double rho = 0, j[3] = {0, 0, 0};
                for (int q = 0; q < Q; ++q) {
                    rho += f[q];
                    j[0] += cx[q] * f[q], j[1] += cy[q] * f[q], j[2] += cz[q] * f[q];
                }
                const double eps = s.eps[l], ie = 1.0 / eps;
                const double K = s.K ? s.K[l] : 0.0;
                double F0[3], U[3], F[3];
                for (int a = 0; a < 3; ++a) {
                    F0[a] = s.body[a] + eps * s.body_eps[a] + (s.Fe ? s.Fe[3 * l + a] : 0.0) +
                            (s.M ? s.M[3 * l + a] : 0.0);
                    // implicit drag: ρU = j + (F0 − K U/ε)/2
                    U[a] = (j[a] + 0.5 * F0[a]) / (rho + 0.5 * K * ie);
                    F[a] = F0[a] - K * U[a] * ie;
                }
                const double om = s.omega ? s.omega[l] : s.omega0;
                const double gf = 1.0 - 0.5 * om;
                const double uu = U[0] * U[0] + U[1] * U[1] + U[2] * U[2];
                const double uF = U[0] * F[0] + U[1] * F[1] + U[2] * F[2];
                for (int q = 0; q < Q; ++q) {
                    const double cu = cx[q] * U[0] + cy[q] * U[1] + cz[q] * U[2];
                    const double cF = cx[q] * F[0] + cy[q] * F[1] + cz[q] * F[2];
                    const double feq = w[q] * rho * (1.0 + 3.0 * cu + (4.5 * cu * cu - 1.5 * uu) * ie);
                    const double S = w[q] * gf * (3.0 * cF + (9.0 * cu * cF - 3.0 * uF) * ie);
                    s.dst[q * C + i] = f[q] - om * (f[q] - feq) + S;
                }
                s.rho_out[l] = rho;
                for (int a = 0; a < 3; ++a) s.u_out[3 * l + a] = U[a];
                if (s.force_out)
                    for (int a = 0; a < 3; ++a) s.force_out[3 * l + a] = F[a];
            }
        }
}

}  // namespace bridgelb::unresolved
