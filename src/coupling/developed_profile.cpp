#include "bridgelb/coupling/developed_profile.hpp"

#include <algorithm>
#include <cmath>

namespace bridgelb::coupling {

std::vector<double> developed_profile(std::span<const std::uint8_t> fluid, int na, int nb,
                                      double mean) {
    std::vector<double> u(std::size_t(na) * nb, 0.0);
    auto at = [&](int a, int b) -> double {
        if (a < 0 || b < 0 || a >= na || b >= nb || !fluid[a + std::size_t(na) * b]) return 0.0;
        return u[a + std::size_t(na) * b];
    };
    // Successive over-relaxation of the 5-point Laplacian; the wall (u = 0) sits half a cell
    // outside the last fluid cell, as with halfway bounce-back, via a ghost value −u.
    const double w = 2.0 / (1.0 + std::sin(M_PI / std::max(na, nb)));
    for (int it = 0; it < 20000; ++it) {
        double change = 0, scale = 0;
        for (int b = 0; b < nb; ++b)
            for (int a = 0; a < na; ++a) {
                std::size_t i = a + std::size_t(na) * b;
                if (!fluid[i]) continue;
                double sum = 0;
                const int da[4] = {1, -1, 0, 0}, db[4] = {0, 0, 1, -1};
                for (int k = 0; k < 4; ++k) {
                    int a2 = a + da[k], b2 = b + db[k];
                    bool inside = a2 >= 0 && b2 >= 0 && a2 < na && b2 < nb &&
                                  fluid[a2 + std::size_t(na) * b2];
                    sum += inside ? at(a2, b2) : -u[i];
                }
                // Solve the stencil for u_i, counting the ghost terms −u_i on the left side.
                int walls = 0;
                for (int k = 0; k < 4; ++k) {
                    int a2 = a + da[k], b2 = b + db[k];
                    walls += !(a2 >= 0 && b2 >= 0 && a2 < na && b2 < nb &&
                               fluid[a2 + std::size_t(na) * b2]);
                }
                double sum_inside = sum + walls * u[i];
                double target = (sum_inside + 1.0) / (4.0 + walls);
                double nu = u[i] + w * (target - u[i]);
                change = std::max(change, std::abs(nu - u[i]));
                scale = std::max(scale, std::abs(nu));
                u[i] = nu;
            }
        if (scale > 0 && change < 1e-12 * scale) break;
    }
    double sum = 0;
    long long n = 0;
    for (std::size_t i = 0; i < u.size(); ++i)
        if (fluid[i]) sum += u[i], ++n;
    if (n == 0 || sum <= 0) return u;
    const double f = mean * double(n) / sum;
    for (auto& v : u) v *= f;
    return u;
}

}  // namespace bridgelb::coupling
