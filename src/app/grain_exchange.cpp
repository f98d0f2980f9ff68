#include "bridgelb/app/grain_exchange.hpp"

#include <cmath>
#include <vector>

#include "bridgelb/parallel/comm.hpp"

namespace bridgelb::app {

GrainExchange::GrainExchange(const config::Case& c, const CoupledSetup& p, double dx,
                             CoupledState& st)
    : p_(p),
      st_(st),
      dx_(dx),
      inlet_fluid_(c.str("coupling.inlet_velocity") == "fluid"),
      rate_follows_fluid_(c.str("coupling.inject_rate") == "fluid") {
    for (const auto& inj : st_.injectors) inlet_points_.push_back(inj.inlet_points());
}

bool GrainExchange::remove_leaving(dem::System& dem) {
    auto& P = dem.particles();
    // Along a periodic axis the grains re-enter at the opposite face (coupling.periodic_grains);
    // a moved position needs no notice: the DEM rebuilds its lists after the jump.
    for (int a = 0; a < 3; ++a) {
        if (!p_.wrap[a]) continue;
        const double L = p_.box_hi[a] - p_.box_lo[a];
        for (auto& x : P.x) {
            double r = x[a] - p_.box_lo[a];
            r -= L * std::floor(r / L);
            x[a] = p_.box_lo[a] + r;
        }
    }
    std::vector<std::int64_t> gone;
    const std::size_t removed = dem.remove_particles([&](std::size_t i) {
        // A grain leaves once it touches an open face: the immersed boundary cannot
        // force the fluid beyond the box, so a grain cut by the face is not resolved.
        const Vec3& x = P.x[i];
        const double reach = P.r[i] + dx_;
        for (int a = 0; a < 3; ++a) {
            if (p_.wrap[a]) continue;
            int f = -1;
            // (only when moving outwards, so fresh grains at an inlet stay)
            const double v = P.v[i][a];
            if (x[a] < p_.box_lo[a] ||
                (open_face(p_.face_type[2 * a]) && x[a] < p_.box_lo[a] + reach && v < 0))
                f = 2 * a;
            else if (x[a] > p_.box_hi[a] ||
                     (open_face(p_.face_type[2 * a + 1]) && x[a] > p_.box_hi[a] - reach && v > 0))
                f = 2 * a + 1;
            if (f >= 0) {
                if (!P.ghost[i]) {  // a copy of another rank's grain is counted there
                    st_.left[f] += 1;
                    gone.push_back(P.id[i]);
                }
                return true;
            }
        }
        return false;
    });
    for (auto id : gone) st_.dv_prev.erase(id);
    return removed > 0;
}

bool GrainExchange::inject(dem::System& dem, const coupling::Coupler& coupler) {
    auto& P = dem.particles();
    bool changed = false;
    for (std::size_t k = 0; k < st_.injectors.size(); ++k) {
        auto& inj = st_.injectors[k];
        if (rate_follows_fluid_) {
            double un = 0;
            for (const Vec3& x : inlet_points_[k])
                un += coupler.fluid_velocity(x).dot(inj.direction());
            inj.set_speed(un / double(inlet_points_[k].size()));
        }
        const std::size_t before = P.size();
        const std::size_t added = inj.step(dem);  // on divided grains: every rank's count
        if (added > 0) {
            st_.injected += (long long)added;
            if (inlet_fluid_) {
                // One collective lookup of the new grains' fluid velocity (on ranks every rank
                // asks for the same points: those each rank added, in rank order).
                std::vector<Vec3> points(P.x.begin() + std::ptrdiff_t(before), P.x.end());
                std::size_t first = 0;  // where this rank's points start among every rank's
                if (dem::Exchange* ex = dem.exchange()) {
                    std::vector<double> mine;
                    for (const Vec3& x : points) mine.insert(mine.end(), {x.x(), x.y(), x.z()});
                    const auto before_me = ex->gather_all(std::vector<double>{double(mine.size())});
                    for (int r = 0; r < parallel::rank(); ++r)
                        first += std::size_t(before_me[std::size_t(r)]) / 3;
                    const auto all = ex->gather_all(mine);
                    points.clear();
                    for (std::size_t k = 0; k + 2 < all.size(); k += 3)
                        points.emplace_back(all[k], all[k + 1], all[k + 2]);
                }
                const std::vector<Vec3> u = coupler.fluid_velocities(points);
                for (std::size_t i = before; i < P.size(); ++i) P.v[i] = u[first + i - before];
            }
            changed = true;
        }
    }
    return changed;
}

}  // namespace bridgelb::app
