#include "bridgelb/unresolved/porous_fluid.hpp"

#include <algorithm>

#include "bridgelb/lbm/collision.hpp"
#include "bridgelb/lbm/d3q19.hpp"
#include "bridgelb/unresolved/porous_kernel.hpp"

namespace bridgelb::unresolved {

using namespace lbm::d3q19;

PorousFluid::PorousFluid(int nx, int ny, int nz) : g_(nx, ny, nz) {
    a_.assign(std::size_t(Q * g_.cells), 0.0);
    b_.assign(std::size_t(Q * g_.cells), 0.0);
    src_ = a_.data(), dst_ = b_.data();
    const auto n = std::size_t(g_.interior_cells());
    solid_.assign(n, 0);
    eps_.assign(n, 1.0);
    K_.assign(n, 0.0);
    M_.assign(3 * n, 0.0);
    Fe_.assign(3 * n, 0.0);
    rho_.assign(n, 1.0);
    u_.assign(3 * n, 0.0);
    Fout_.assign(3 * n, 0.0);
}

void PorousFluid::initialise(double rho, const std::array<double, 3>& U) {
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const auto l = g_.linear(x, y, z);
                const auto i = g_.index(x, y, z);
                const double u[3] = {U[0], U[1], U[2]};
                for (int q = 0; q < Q; ++q) src_[q * g_.cells + i] = porous_feq(q, rho, u, eps_[l]);
                rho_[l] = rho;
                for (int a = 0; a < 3; ++a) u_[3 * l + a] = solid_[l] ? 0.0 : U[a];
            }
}

void PorousFluid::rebuild_links() {
    link_dst_.clear(), link_src_.clear();
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (solid_[g_.linear(x, y, z)]) continue;
                for (int q = 1; q < Q; ++q) {
                    int s[3] = {x - cx[q], y - cy[q], z - cz[q]};  // where x pulls f_q from
                    int w[3] = {s[0], s[1], s[2]};
                    bool wall = false;
                    for (int a = 0; a < 3; ++a) {
                        if (w[a] >= 0 && w[a] < n[a]) continue;
                        if (periodic_[a]) w[a] = (w[a] + n[a]) % n[a];
                        else wall = true;
                    }
                    const bool inside = !wall && w[0] == s[0] && w[1] == s[1] && w[2] == s[2];
                    if (inside && !solid_[g_.linear(s[0], s[1], s[2])]) continue;  // plain streaming
                    const std::int64_t dst = q * g_.cells + g_.index(s[0], s[1], s[2]);
                    std::int64_t src;
                    if (!wall && !solid_[g_.linear(w[0], w[1], w[2])])
                        src = q * g_.cells + g_.index(w[0], w[1], w[2]);      // periodic copy
                    else
                        src = opp[q] * g_.cells + g_.index(x, y, z);          // halfway bounce-back
                    link_dst_.push_back(dst), link_src_.push_back(src);
                }
            }
    dirty_ = false;
}

void PorousFluid::fill_boundaries() {
    const std::size_t n = link_dst_.size();
    double* s = src_;
    const std::int64_t* d = link_dst_.data();
    const std::int64_t* r = link_src_.data();
#pragma omp parallel for schedule(static) if (n > 20000)
    for (std::size_t k = 0; k < n; ++k) s[d[k]] = s[r[k]];
}

void PorousFluid::step() {
    if (dirty_) rebuild_links();
    fill_boundaries();
    PorousStepData d;
    d.grid = g_;
    d.src = src_, d.dst = dst_;
    d.solid = solid_.data();
    d.eps = eps_.data();
    d.K = K_.data(), d.M = M_.data(), d.Fe = Fe_.data();
    if (!nu_cell_.empty()) {
        omega_cell_.resize(nu_cell_.size());
        for (std::size_t l = 0; l < nu_cell_.size(); ++l) omega_cell_[l] = 1.0 / lbm::tau_from_nu(nu_cell_[l]);
        d.omega = omega_cell_.data();
    }
    d.omega0 = 1.0 / lbm::tau_from_nu(nu_);
    for (int a = 0; a < 3; ++a) d.body[a] = body_[a], d.body_eps[a] = body_eps_[a];
    d.rho_out = rho_.data(), d.u_out = u_.data(), d.force_out = Fout_.data();
    porous_stream_collide(d);
    std::swap(src_, dst_);
    ++steps_;
}

std::array<double, 3> PorousFluid::population_momentum() const {
    double m[3] = {0, 0, 0};
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (solid_[g_.linear(x, y, z)]) continue;
                const auto i = g_.index(x, y, z);
                for (int q = 1; q < Q; ++q) {
                    const double f = src_[q * g_.cells + i];
                    m[0] += cx[q] * f, m[1] += cy[q] * f, m[2] += cz[q] * f;
                }
            }
    return {m[0], m[1], m[2]};
}

double PorousFluid::total_mass() const {
    double m = 0;
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (solid_[g_.linear(x, y, z)]) continue;
                const auto i = g_.index(x, y, z);
                for (int q = 0; q < Q; ++q) m += src_[q * g_.cells + i];
            }
    return m;
}

}  // namespace bridgelb::unresolved
