#include "bridgelb/coupling/decomposed_fluid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/digest.hpp"

namespace bridgelb::coupling {

double outflow_through(const FluidSetup& fs, const units::Converter& conv, int face) {
    const auto& fl = *fs.fluid;
    const auto& g = fs.decomposition.global();
    const auto& lo = fs.block.lo;
    const int axis = face / 2;
    const bool hi = face % 2;
    const int local =
        (hi ? g[std::size_t(axis)] - 1 : 0) - (decomposed(fs) ? lo[std::size_t(axis)] : 0);
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    double q = local >= 0 && local < n[axis] ? fl.volume_flux(axis, local) : 0.0;
    if (decomposed(fs)) q = parallel::sum(q);
    return conv.to_si_volume_flux(hi ? q : -q);
}

lbm::Health health_of(const FluidSetup& fs, double u_limit) {
    auto h = fs.fluid->check_health(u_limit);
    if (!decomposed(fs)) return h;
    static const char* kinds[] = {"non-finite density", "non-finite velocity", "|u| above limit"};
    double kind = 0;
    for (int k = 0; k < 3; ++k)
        if (!h.ok && h.what == kinds[k]) kind = k + 1;
    if (!h.ok && kind == 0) kind = 3;
    const auto& lo = fs.block.lo;
    const auto all = parallel::all_gather(
        std::vector<double>{kind, h.value, double(h.cell[0] + lo[0]), double(h.cell[1] + lo[1]),
                            double(h.cell[2] + lo[2])});
    for (std::size_t r = 0; r < all.size(); r += 5)
        if (all[r] > 0) {
            lbm::Health out;
            out.ok = false, out.what = kinds[int(all[r]) - 1], out.value = all[r + 1];
            out.cell = {int(all[r + 2]), int(all[r + 3]), int(all[r + 4])};
            return out;
        }
    return {};
}

void save_fluid_block(const FluidSetup& fs, io::h5::Location& g) {
    auto fluid = g.has("fluid") ? g.group("fluid") : g.create_group("fluid");
    if (decomposed(fs))
        io::save_fluid(fluid, *fs.fluid, fs.decomposition.global(), fs.block.lo);
    else
        io::save_fluid(fluid, *fs.fluid);
}

std::optional<std::array<int, 3>> fluid_cell_at(const FluidSetup& fs, const Vec3& origin, double dx,
                                                const Vec3& x) {
    const auto& fl = *fs.fluid;
    const Vec3 p = (x - origin) / dx;
    std::array<int, 3> c{int(std::floor(p[0])), int(std::floor(p[1])), int(std::floor(p[2]))};
    if (decomposed(fs))
        for (int a = 0; a < 3; ++a) c[std::size_t(a)] -= fs.block.lo[std::size_t(a)];
    if (!fl.grid().interior(c[0], c[1], c[2]) || !fl.is_fluid(c[0], c[1], c[2])) return {};
    return c;
}

std::vector<Vec3> velocities_at(const FluidSetup& fs, const Vec3& origin, double dx,
                                std::span<const Vec3> points,
                                const std::function<Vec3(const std::array<int, 3>&)>& velocity_of,
                                bool exchange) {
    std::vector<double> u(3 * points.size(), 0.0);
    for (std::size_t k = 0; k < points.size(); ++k) {
        const auto c = fluid_cell_at(fs, origin, dx, points[k]);
        if (!c) continue;
        const Vec3 v = velocity_of(*c);
        for (int a = 0; a < 3; ++a) u[3 * k + std::size_t(a)] = v[a];
    }
    if (exchange && decomposed(fs)) parallel::sum_disjoint(u);
    std::vector<Vec3> out(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
        out[k] = Vec3(u[3 * k], u[3 * k + 1], u[3 * k + 2]);
    return out;
}

void summarise_lattice(nlohmann::json& j, const FluidSetup& fs,
                       const parallel::HaloExchange<lbm::Fluid<double>>* halo, int per_step) {
    j["populations_digest"] =
        fmt::format("{:016x}", parallel::sum_wrapping(parallel::populations_digest(
                                   *fs.fluid, fs.block, fs.decomposition.global())));
    if (!decomposed(fs) || !halo) return;
    const auto& d = fs.decomposition;
    j["ranks"] = d.ranks();
    j["ranks_grid"] = {d.grid()[0], d.grid()[1], d.grid()[2]};
    const double steps = double(std::max<long long>(halo->exchanges() / per_step, 1));
    j["halo"] = {{"bytes_per_step", parallel::sum(double(per_step * halo->bytes_sent_per_step()))},
                 {"seconds_per_step", parallel::sum(halo->seconds()) / d.ranks() / steps}};
}

}  // namespace bridgelb::coupling
