#include "bridgelb/dem/insertion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "bridgelb/core/error.hpp"

namespace bridgelb::dem {
namespace {

double uni(std::mt19937_64& g) { return std::uniform_real_distribution<double>(0.0, 1.0)(g); }

// Uniform hash grid of particle indices for overlap checks during insertion.
struct Grid {
    Vec3 lo;
    double h = 1;
    int nx = 1, ny = 1, nz = 1;
    std::vector<std::vector<int>> cells;
    Grid(const Vec3& l, const Vec3& hi, double cell) : lo(l), h(cell) {
        const Vec3 e = hi - l;
        for (;;) {
            nx = std::max(1, int(e.x() / h) + 1), ny = std::max(1, int(e.y() / h) + 1), nz = std::max(1, int(e.z() / h) + 1);
            if (double(nx) * ny * nz < 2e7) break;
            h *= 1.5;
        }
        cells.resize(std::size_t(nx) * ny * nz);
    }
    int c(double v, double l, int n) const { return std::clamp(int(std::floor((v - l) / h)), 0, n - 1); }
    void add(const Vec3& x, int i) { cells[(std::size_t(c(x.z(), lo.z(), nz)) * ny + c(x.y(), lo.y(), ny)) * nx + c(x.x(), lo.x(), nx)].push_back(i); }
    template <class F>
    bool any(const Vec3& x, double reach, F&& f) const {
        const int x0 = c(x.x() - reach, lo.x(), nx), x1 = c(x.x() + reach, lo.x(), nx);
        const int y0 = c(x.y() - reach, lo.y(), ny), y1 = c(x.y() + reach, lo.y(), ny);
        const int z0 = c(x.z() - reach, lo.z(), nz), z1 = c(x.z() + reach, lo.z(), nz);
        for (int k = z0; k <= z1; ++k)
            for (int j = y0; j <= y1; ++j)
                for (int i = x0; i <= x1; ++i)
                    for (int q : cells[(std::size_t(k) * ny + j) * nx + i])
                        if (f(q)) return true;
        return false;
    }
};

bool clear_of_walls(const System& s, const Vec3& x, double r) {
    for (std::size_t w = 0; w < s.wall_count(); ++w)
        if (s.wall_enabled(w) && s.wall_shape(w).sdf(x) > -r) return false;  // conservative for set operations
    return true;
}

void check_mix(const std::vector<SpeciesShare>& mix, const System& s) {
    if (mix.empty()) throw InputError("insertion: no species to insert");
    double sum = 0;
    for (auto& m : mix) {
        if (m.species < 0 || m.species >= int(s.species().size())) throw InputError("insertion: unknown species");
        if (m.fraction < 0) throw InputError("insertion: species fractions must be >= 0");
        sum += m.fraction;
    }
    if (std::abs(sum - 1) > 1e-6)
        throw InputError(fmt::format("insertion: species volume fractions sum to {:.6g}, not 1", sum));
}

}  // namespace

std::size_t VolumeSplit::next(const std::vector<SpeciesShare>& mix) const {
    if (mix.size() != volume_.size())
        throw InputError(fmt::format("insertion: {} species shares for a split of {}", mix.size(),
                                     volume_.size()));
    std::size_t best = mix.size();
    double behind = 0;
    for (std::size_t q = 0; q < mix.size(); ++q) {
        if (!(mix[q].fraction > 0)) continue;  // a zero share never gets a grain
        const double d = mix[q].fraction * total_ - volume_[q];
        if (best == mix.size() || d > behind) best = q, behind = d;
    }
    if (best == mix.size()) throw InputError("insertion: no species with a share > 0");
    return best;
}

void VolumeSplit::add(std::size_t q, double volume) {
    volume_.at(q) += volume, total_ += volume;
}

void VolumeSplit::restore(std::vector<double> volumes) {
    if (volumes.size() != volume_.size())
        throw InputError(fmt::format("injection: the stored split has {} species, the case {}",
                                     volumes.size(), volume_.size()));
    volume_ = std::move(volumes);
    total_ = std::accumulate(volume_.begin(), volume_.end(), 0.0);
}

InsertReport insert_random(System& sys, const InsertRequest& req) {
    if (!req.region) throw InputError("insertion: no region");
    check_mix(req.mix, sys);
    Vec3 lo, hi;
    req.region->bounds(lo, hi);
    if (!lo.allFinite() || !hi.allFinite()) throw InputError("insertion: the region must be bounded");
    std::mt19937_64 rng(req.seed);
    // Region volume (∩ the open side of the walls) by Monte Carlo.
    InsertReport rep;
    {
        const int n = 200000;
        int in = 0;
        for (int k = 0; k < n; ++k) {
            Vec3 p(lo.x() + uni(rng) * (hi.x() - lo.x()), lo.y() + uni(rng) * (hi.y() - lo.y()),
                   lo.z() + uni(rng) * (hi.z() - lo.z()));
            in += req.region->sdf(p) < 0 && clear_of_walls(sys, p, 0.0);
        }
        rep.region_volume = (hi - lo).prod() * in / n;
    }
    if (rep.region_volume <= 0) throw InputError("insertion: the region has no volume inside the walls");
    // Draw the diameters first (per species), then insert largest first.
    struct Item {
        double d;
        int s;
    };
    std::vector<Item> items;
    double vol_target = 0;
    if (req.count > 0) {
        for (std::size_t k = 0; k < req.count; ++k) {
            double u = uni(rng) * std::accumulate(req.mix.begin(), req.mix.end(), 0.0,
                                                  [](double a, const SpeciesShare& m) { return a + m.fraction; });
            std::size_t q = 0;
            while (q + 1 < req.mix.size() && u >= req.mix[q].fraction) u -= req.mix[q].fraction, ++q;
            items.push_back({req.mix[q].psd.sample(rng), req.mix[q].species});
        }
        for (auto& it : items) vol_target += M_PI / 6 * it.d * it.d * it.d;
    } else {
        if (!(req.volume_fraction > 0 && req.volume_fraction < 1))
            throw InputError(fmt::format("insertion: volume fraction must be in (0, 1) (got {})", req.volume_fraction));
        vol_target = req.volume_fraction * rep.region_volume;
        VolumeSplit split(req.mix.size());
        while (split.total() < vol_target) {
            const std::size_t q = split.next(req.mix);
            const double d = req.mix[q].psd.sample(rng);
            items.push_back({d, req.mix[q].species});
            split.add(q, M_PI / 6 * d * d * d);
        }
    }
    std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.d > b.d; });
    double dmax = items.empty() ? 0 : items.front().d;
    const auto& P = sys.particles();
    const std::size_t n0 = P.size();
    for (std::size_t i = 0; i < n0; ++i) dmax = std::max(dmax, 2 * P.r[i]);
    Grid grid(lo - Vec3::Constant(dmax), hi + Vec3::Constant(dmax), std::max(dmax, 1e-12));
    const double rmax = dmax / 2;
    for (std::size_t i = 0; i < n0; ++i) grid.add(P.x[i], int(i));
    double placed_vol = 0;
    for (std::size_t k = 0; k < items.size(); ++k) {
        const double r = items[k].d / 2;
        bool ok = false;
        Vec3 x;
        // Whole grains inside: centres in the bounds shrunk by r; centres only: the bounds.
        const double m = req.whole_grain_inside ? r : 0.0;
        for (int a = 0; a < req.max_attempts && !ok; ++a) {
            x = Vec3(lo.x() + m + uni(rng) * (hi.x() - lo.x() - 2 * m),
                     lo.y() + m + uni(rng) * (hi.y() - lo.y() - 2 * m),
                     lo.z() + m + uni(rng) * (hi.z() - lo.z() - 2 * m));
            if (req.region->sdf(x) > -m || !clear_of_walls(sys, x, r)) continue;
            if (!req.whole_grain_inside && req.container && req.container->sdf(x) > -r) continue;
            ok = !grid.any(x, r + rmax, [&](int q) {
                const double c = r + P.r[q];
                return (P.x[q] - x).squaredNorm() < c * c;
            });
        }
        if (!ok) {
            const double frac = (placed_vol + 0.0) / rep.region_volume;
            throw InputError(fmt::format(
                "insertion stopped at volume fraction {:.4f} of the requested {:.4f} ({} of {} "
                "particles placed, "
                "{} attempts for the next one of diameter {:.4g} m): random insertion cannot pack "
                "this dense; "
                "lower the volume fraction, enlarge the region, or insert in stages and let the "
                "bed settle{}",
                frac, vol_target / rep.region_volume, k, items.size(), req.max_attempts, 2 * r,
                req.whole_grain_inside ? " (or let only the centres lie in the region: "
                                         "dem.insert.placement = \"centre\")"
                                       : ""));
        }
        const std::size_t id = sys.add_particle(x, r, items[k].s, req.velocity);
        grid.add(x, int(id));
        placed_vol += M_PI / 6 * items[k].d * items[k].d * items[k].d;
        ++rep.inserted;
    }
    rep.volume_fraction = placed_vol / rep.region_volume;
    return rep;
}

Injector::Injector(InjectRequest r) : r_(std::move(r)), rng_(r_.seed), split_(r_.mix.size()) {
    r_.direction.normalize();
    r_.axis_u = (r_.axis_u - r_.axis_u.dot(r_.direction) * r_.direction).normalized();
    if (!(r_.concentration > 0 && r_.concentration < 1))
        throw InputError(fmt::format("injection: concentration must be in (0, 1) (got {})", r_.concentration));
    if (!(r_.speed > 0)) throw InputError(fmt::format("injection: speed must be > 0 (got {})", r_.speed));
}

Injector::State Injector::state() const {
    std::ostringstream rng;
    rng << rng_;
    return {rng.str(), last_t_, debt_, pending_d_, pending_s_, injected_, split_.volumes()};
}

void Injector::restore(const State& s) {
    std::istringstream rng(s.rng);
    rng >> rng_;
    if (!rng) throw InputError("injection: the stored random-number state is damaged");
    last_t_ = s.last_t, debt_ = s.debt, pending_d_ = s.pending_d, pending_s_ = s.pending_s;
    injected_ = s.injected;
    if (!s.species_volume.empty()) split_.restore(s.species_volume);
}

std::vector<Vec3> Injector::inlet_points() const {
    const Vec3 n = r_.direction, u = r_.axis_u, v = n.cross(u);
    std::vector<Vec3> pts;
    if (r_.radius > 0) {
        constexpr int rings = 4, per_ring = 8;
        for (int k = 0; k < rings; ++k)
            for (int j = 0; j < per_ring; ++j) {
                const double rr = r_.radius * std::sqrt((k + 0.5) / rings), a = 2 * M_PI * (j + 0.5 * (k % 2)) / per_ring;
                pts.push_back(r_.centre + rr * (std::cos(a) * u + std::sin(a) * v));
            }
    } else {
        constexpr int m = 6;
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j)
                pts.push_back(r_.centre + r_.half_u * (2 * (i + 0.5) / m - 1) * u + r_.half_v * (2 * (j + 0.5) / m - 1) * v);
    }
    return pts;
}

double Injector::area() const { return r_.radius > 0 ? M_PI * r_.radius * r_.radius : 4 * r_.half_u * r_.half_v; }

std::size_t Injector::step(System& sys) {
    const double t = sys.time();
    if (last_t_ < 0) last_t_ = std::max(t, r_.start);
    const double t1 = std::min(t, r_.stop);
    if (t1 <= last_t_) return 0;
    if (r_.mix.empty()) throw InputError("injection: no species");
    const double dt = t1 - last_t_;
    last_t_ = t1;
    debt_ += r_.concentration * r_.speed * area() * dt;
    const Vec3 n = r_.direction, u = r_.axis_u, v = n.cross(u);
    double dmax = 0;
    for (auto& m : r_.mix) dmax = std::max(dmax, m.psd.max_diameter());
    // Fresh particles enter a slab just inside the inlet, as deep as the stream moved (at
    // least one largest diameter).
    const double depth = std::max(r_.speed * dt, dmax);
    // The grains already near the inlet: this rank's own on several ranks (ghosts are their
    // owners' to test).
    const auto& P = sys.particles();
    Exchange* ex = sys.exchange();
    std::vector<int> near;
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (ex && P.ghost[i]) continue;
        const double s = (P.x[i] - r_.centre).dot(n);
        if (s < depth + dmax + P.r[i] && s > -dmax) near.push_back(int(i));
    }
    auto hits_near = [&](const Vec3& x, double r) {
        for (int q : near) {
            const double c = r + P.r[q];
            if ((P.x[q] - x).squaredNorm() < c * c) return true;
        }
        return false;
    };
    struct Placed {
        Vec3 x;
        double r;
        int species;
    };
    // The draws of one step: each grain's tries until one is clear of the walls, of the grains
    // placed before it and of the grains already there (`blocked(k, x, r)`: the k-th try that
    // came that far overlaps one of those), as one rank draws them.
    auto draw = [&](const auto& blocked, std::vector<Placed>& placed) {
        std::size_t k = 0;
        for (;;) {
            if (pending_d_ <= 0) {
                // The split books the grain when it is drawn: it enters once the stream has
                // carried its volume, so the injected volume lags the booked one by at most
                // this grain.
                const std::size_t q = split_.next(r_.mix);
                // The uniform draw that picked the species by number before the split: still
                // taken, so that a one-species stream is bitwise the one of earlier versions.
                (void)uni(rng_);
                pending_s_ = r_.mix[q].species, pending_d_ = r_.mix[q].psd.sample(rng_);
                split_.add(q, M_PI / 6 * pending_d_ * pending_d_ * pending_d_);
            }
            const double vol = M_PI / 6 * pending_d_ * pending_d_ * pending_d_;
            if (debt_ < vol) break;
            const double r = pending_d_ / 2;
            bool ok = false;
            Vec3 x;
            for (int a = 0; a < 200 && !ok; ++a) {
                double a1, a2;
                if (r_.radius > 0) {
                    const double rr = (r_.radius - r) * std::sqrt(uni(rng_)),
                                 ph = 2 * M_PI * uni(rng_);
                    a1 = rr * std::cos(ph), a2 = rr * std::sin(ph);
                } else {
                    a1 = (2 * uni(rng_) - 1) * (r_.half_u - r),
                    a2 = (2 * uni(rng_) - 1) * (r_.half_v - r);
                }
                x = r_.centre + a1 * u + a2 * v +
                    (r + uni(rng_) * std::max(depth - 2 * r, 0.0)) * n;
                if (!clear_of_walls(sys, x, r)) continue;
                ok = true;
                for (const auto& p : placed) {
                    const double c = r + p.r;
                    if ((p.x - x).squaredNorm() < c * c) {
                        ok = false;
                        break;
                    }
                }
                if (ok) ok = !blocked(k++, x, r);
            }
            if (!ok) break;  // the inlet is crowded: keep the debt for the next call
            placed.push_back({x, r, pending_s_});
            debt_ -= vol;
            pending_d_ = 0;
        }
    };
    std::vector<Placed> placed;
    if (!ex) {
        draw([&](std::size_t, const Vec3& x, double r) { return hits_near(x, r); }, placed);
    } else {
        // Several ranks: every rank's grains near the inlet (each rank's own: ghosts are their
        // owners'), gathered on every rank in rank order (one collective a call), so that every
        // rank tests each try against all of them as one rank does and draws one rank's grains.
        std::vector<double> mine;
        mine.reserve(4 * near.size());
        for (int q : near)
            mine.insert(mine.end(), {P.x[std::size_t(q)].x(), P.x[std::size_t(q)].y(),
                                     P.x[std::size_t(q)].z(), P.r[std::size_t(q)]});
        const std::vector<double> all = ex->gather_all(mine);
        auto hits_any = [&](const Vec3& x, double r) {
            for (std::size_t k = 0; k + 3 < all.size(); k += 4) {
                const double c = r + all[k + 3];
                if ((Vec3(all[k], all[k + 1], all[k + 2]) - x).squaredNorm() < c * c) return true;
            }
            return false;
        };
        draw([&](std::size_t, const Vec3& x, double r) { return hits_any(x, r); }, placed);
    }
    // The grains in the order drawn (the ids one rank gives them); on several ranks the rank
    // whose block holds a grain's centre adds it.
    std::size_t added = 0;
    for (const auto& p : placed) {
        if (!ex || ex->owns(p.x))
            sys.add_particle(p.x, p.r, p.species, r_.speed * n);
        else
            sys.skip_id();
        ++added;
    }
    injected_ += added;
    return added;
}

}  // namespace bridgelb::dem
