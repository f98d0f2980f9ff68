#include "bridgelb/parallel/dem_exchange.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "bridgelb/core/error.hpp"
#include "bridgelb/parallel/comm.hpp"

namespace bridgelb::parallel {
namespace {

// Plain values appended to / read from a byte list (same machine and build on every rank).
struct Packer {
    std::vector<std::byte>& b;
    template <class T>
    void put(const T& v) {
        const auto at = b.size();
        b.resize(at + sizeof(T));
        std::memcpy(b.data() + at, &v, sizeof(T));
    }
    void put(const Vec3& v) { put(v.x()), put(v.y()), put(v.z()); }
};
struct Unpacker {
    const std::vector<std::byte>& b;
    std::size_t at = 0;
    template <class T>
    T get() {
        T v;
        std::memcpy(&v, b.data() + at, sizeof(T));
        at += sizeof(T);
        return v;
    }
    Vec3 vec() {
        const double x = get<double>(), y = get<double>(), z = get<double>();
        return {x, y, z};
    }
    bool done() const { return at >= b.size(); }
};

void put_row(Packer& p, const dem::ParticleRow& q) {
    p.put(q.x), p.put(q.v), p.put(q.w), p.put(q.fext), p.put(q.text);
    p.put(q.r), p.put(q.m), p.put(q.r_prog), p.put(q.temperature), p.put(q.t_active);
    p.put(q.species), p.put(q.coordination), p.put(q.id), p.put(q.active), p.put(q.fixed);
}
dem::ParticleRow get_row(Unpacker& u) {
    dem::ParticleRow q;
    q.x = u.vec(), q.v = u.vec(), q.w = u.vec(), q.fext = u.vec(), q.text = u.vec();
    q.r = u.get<double>(), q.m = u.get<double>(), q.r_prog = u.get<double>();
    q.temperature = u.get<double>(), q.t_active = u.get<double>();
    q.species = u.get<int>(), q.coordination = u.get<int>(), q.id = u.get<std::int64_t>();
    q.active = u.get<std::uint8_t>(), q.fixed = u.get<std::uint8_t>();
    return q;
}
void put_history(Packer& p, const dem::ContactHistory& h) {
    p.put(h.a), p.put(h.b), p.put(h.slot), p.put(h.shear), p.put(h.roll);
}
dem::ContactHistory get_history(Unpacker& u) {
    dem::ContactHistory h;
    h.a = u.get<std::int64_t>(), h.b = u.get<std::int64_t>(), h.slot = u.get<int>();
    h.shear = u.vec(), h.roll = u.vec();
    return h;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// ---- blocks ------------------------------------------------------------------------------

DemBlocks DemBlocks::split(const Vec3& lo, const Vec3& hi, int ranks, std::array<int, 3> grid,
                           double range) {
    const Vec3 size = hi - lo;
    if (!(size.minCoeff() > 0))
        throw InputError("the DEM domain box is empty: it cannot be split over ranks");
    if (grid == std::array<int, 3>{0, 0, 0}) {
        // Least cut area: each cut across axis a costs the box's face area normal to a.
        double best = std::numeric_limits<double>::infinity();
        for (int a = 1; a <= ranks; ++a)
            for (int b = 1; a * b <= ranks; ++b) {
                if (ranks % (a * b)) continue;
                const int c = ranks / (a * b);
                const std::array<int, 3> g{a, b, c};
                bool fits = true;
                for (int k = 0; k < 3; ++k) fits = fits && (g[k] == 1 || size[k] / g[k] >= range);
                const double cut = (a - 1) * size.y() * size.z() + (b - 1) * size.x() * size.z() +
                                   (c - 1) * size.x() * size.y();
                if (fits && cut < best) best = cut, grid = g;
            }
        if (!std::isfinite(best))
            throw InputError(fmt::format(
                "{} ranks: no rank grid gives every block of the DEM domain ({:.4g} × {:.4g} × "
                "{:.4g} mm) a width of at least the contact range {:.4g} mm (largest grain "
                "diameter + skin); run on fewer ranks",
                ranks, 1e3 * size.x(), 1e3 * size.y(), 1e3 * size.z(), 1e3 * range));
    }
    if (grid[0] * grid[1] * grid[2] != ranks || std::min({grid[0], grid[1], grid[2]}) < 1)
        throw InputError(
            fmt::format("--ranks-grid {}x{}x{} has {} blocks for {} ranks: give a "
                        "grid whose product is the rank count",
                        grid[0], grid[1], grid[2], grid[0] * grid[1] * grid[2], ranks));
    static const char* axis = "xyz";
    for (int k = 0; k < 3; ++k)
        if (grid[k] > 1 && size[k] / grid[k] < range)
            throw InputError(fmt::format(
                "--ranks-grid {}x{}x{}: the DEM domain's {:.4g} mm along {} cut {} times gives "
                "blocks {:.4g} mm wide, less than the contact range {:.4g} mm (largest grain "
                "diameter + skin); use at most {} ranks along {}",
                grid[0], grid[1], grid[2], 1e3 * size[k], axis[k], grid[k], 1e3 * size[k] / grid[k],
                1e3 * range, std::max(1, int(size[k] / range)), axis[k]));
    DemBlocks d;
    d.lo_ = lo, d.grid_ = grid;
    for (int k = 0; k < 3; ++k) d.width_[k] = size[k] / grid[k];
    return d;
}

int DemBlocks::owner(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k)
        c[k] = std::clamp(int(std::floor((x[k] - lo_[k]) / width_[k])), 0, grid_[k] - 1);
    return c[0] + grid_[0] * (c[1] + grid_[1] * c[2]);
}

double DemBlocks::distance(int rank, const Vec3& x) const {
    const std::array<int, 3> c{rank % grid_[0], (rank / grid_[0]) % grid_[1],
                               rank / (grid_[0] * grid_[1])};
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        // The outer faces of the box extend to infinity: a grain beyond the box is in its block.
        const double b0 =
            c[k] == 0 ? -std::numeric_limits<double>::infinity() : lo_[k] + c[k] * width_[k];
        const double b1 = c[k] == grid_[k] - 1 ? std::numeric_limits<double>::infinity()
                                               : lo_[k] + (c[k] + 1) * width_[k];
        const double o = x[k] < b0 ? b0 - x[k] : (x[k] > b1 ? x[k] - b1 : 0.0);
        d2 += o * o;
    }
    return std::sqrt(d2);
}

std::string DemBlocks::describe() const {
    return fmt::format("{}×{}×{}, blocks {:.4g} × {:.4g} × {:.4g} mm", grid_[0], grid_[1], grid_[2],
                       1e3 * width_.x(), 1e3 * width_.y(), 1e3 * width_.z());
}

// ---- exchange ----------------------------------------------------------------------------

DemExchange::DemExchange(DemBlocks blocks) : blocks_(blocks), rank_(rank()) {
    if (blocks_.ranks() != size())
        throw InputError(
            fmt::format("the DEM blocks are {} for {} ranks", blocks_.ranks(), size()));
    const auto n = std::size_t(size());
    send_.assign(n, {}), ghost_begin_.assign(n, 0), ghost_count_.assign(n, 0);
}

bool DemExchange::any(bool local) {
    return sum(std::int64_t(local ? 1 : 0)) > 0;
}
double DemExchange::min(double local) {
    return parallel::min(local);
}
void DemExchange::max(std::span<double> values) {
    const std::vector<double> all = all_gather(std::vector<double>(values.begin(), values.end()));
    for (std::size_t r = 0; r < all.size() / std::max<std::size_t>(1, values.size()); ++r)
        for (std::size_t k = 0; k < values.size(); ++k)
            values[k] = std::max(values[k], all[r * values.size() + k]);
}

void DemExchange::migrate(dem::System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nr = size();
    const auto& P = s.particles();
    // The contact range is taken anew at each build (grains may have grown).
    const double range = 2 * parallel::max(s.largest_radius()) + s.skin();
    std::vector<dem::ContactHistory> hist = s.contact_history();
    // 1. Owned grains whose centre left the block go to the block's rank, with their history.
    std::unordered_map<std::int64_t, int> leaving;  // id → new owner
    std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(nr));
    std::vector<std::vector<int>> rows_to(static_cast<std::size_t>(nr));
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        const int o = blocks_.owner(P.x[i]);
        if (o != rank_) leaving[P.id[i]] = o, rows_to[std::size_t(o)].push_back(int(i));
    }
    std::vector<std::vector<const dem::ContactHistory*>> hist_to(static_cast<std::size_t>(nr));
    for (const auto& h : hist) {
        auto a = leaving.find(h.a);
        if (a != leaving.end()) hist_to[std::size_t(a->second)].push_back(&h);
        if (h.b >= 0)
            if (auto b = leaving.find(h.b);
                b != leaving.end() && (a == leaving.end() || a->second != b->second))
                hist_to[std::size_t(b->second)].push_back(&h);
    }
    for (int r = 0; r < nr; ++r) {
        Packer p{out[std::size_t(r)]};
        p.put(std::int64_t(rows_to[std::size_t(r)].size()));
        for (int i : rows_to[std::size_t(r)]) put_row(p, s.row(std::size_t(i)));
        p.put(std::int64_t(hist_to[std::size_t(r)].size()));
        for (auto* h : hist_to[std::size_t(r)]) put_history(p, *h);
        if (r != rank_) stats_.migrate_bytes += out[std::size_t(r)].size();
    }
    stats_.moved += std::int64_t(leaving.size());
    s.remove_particles([&](std::size_t i) { return P.ghost[i] || leaving.count(P.id[i]) > 0; });
    // 2. The grains that came here, in rank order.
    const auto in = all_to_all(out);
    for (int r = 0; r < nr; ++r) {
        if (r == rank_) continue;
        Unpacker u{in[std::size_t(r)]};
        const auto rows = u.get<std::int64_t>();
        for (std::int64_t k = 0; k < rows; ++k) s.add_row(get_row(u), false);
        const auto nh = u.get<std::int64_t>();
        for (std::int64_t k = 0; k < nh; ++k) hist.push_back(get_history(u));
    }
    // 3. Ghosts: a copy of every owned grain within the contact range of another block.
    const std::size_t owned = P.size();
    for (auto& l : send_) l.clear();
    std::vector<std::vector<std::byte>> gout(static_cast<std::size_t>(nr));
    for (std::size_t i = 0; i < owned; ++i)
        for (int r = 0; r < nr; ++r)
            if (r != rank_ && blocks_.distance(r, P.x[i]) < range)
                send_[std::size_t(r)].push_back(int(i));
    for (int r = 0; r < nr; ++r) {
        Packer p{gout[std::size_t(r)]};
        for (int i : send_[std::size_t(r)]) put_row(p, s.row(std::size_t(i)));
        stats_.migrate_bytes += gout[std::size_t(r)].size();
    }
    const auto gin = all_to_all(gout);
    for (int r = 0; r < nr; ++r) {
        ghost_begin_[std::size_t(r)] = P.size();
        Unpacker u{gin[std::size_t(r)]};
        while (!u.done()) s.add_row(get_row(u), true);
        ghost_count_[std::size_t(r)] = P.size() - ghost_begin_[std::size_t(r)];
    }
    stats_.ghosts = std::int64_t(P.size() - owned);
    // 4. The next list build takes the springs of its contacts from here (by ids).
    s.carry_history(std::move(hist));
    ++stats_.migrations;
    stats_.migrate_s += seconds_since(t0);
}

void DemExchange::refresh(dem::System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nr = size();
    auto& P = s.particles();
    std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(nr));
    for (int r = 0; r < nr; ++r) {
        auto& b = out[std::size_t(r)];
        b.reserve(send_[std::size_t(r)].size() * 9 * sizeof(double));
        Packer p{b};
        for (int i : send_[std::size_t(r)])
            p.put(P.x[std::size_t(i)]), p.put(P.v[std::size_t(i)]), p.put(P.w[std::size_t(i)]);
        stats_.ghost_bytes += b.size();
    }
    // The ghosts' count per rank is known since the migration: no count exchange.
    std::vector<std::size_t> sizes(ghost_count_.size());
    for (std::size_t r = 0; r < sizes.size(); ++r) sizes[r] = ghost_count_[r] * 9 * sizeof(double);
    const auto in = all_to_all(out, sizes);
    for (int r = 0; r < nr; ++r) {
        const auto& b = in[std::size_t(r)];
        if (b.size() != ghost_count_[std::size_t(r)] * 9 * sizeof(double))
            throw RunError(fmt::format("DEM ghost refresh: rank {} sent {} bytes for {} ghosts", r,
                                       b.size(), ghost_count_[std::size_t(r)]));
        Unpacker u{b};
        for (std::size_t k = 0; k < ghost_count_[std::size_t(r)]; ++k) {
            const std::size_t i = ghost_begin_[std::size_t(r)] + k;
            P.x[i] = u.vec(), P.v[i] = u.vec(), P.w[i] = u.vec();
        }
    }
    ++stats_.refreshes;
    stats_.refresh_s += seconds_since(t0);
}

// ---- gathering on rank 0 -----------------------------------------------------------------

dem::Particles gather_grains(const dem::System& s) {
    const auto& P = s.particles();
    std::vector<std::byte> mine;
    Packer p{mine};
    for (std::size_t i = 0; i < P.size(); ++i)
        if (!P.ghost[i]) put_row(p, s.row(i)), p.put(P.f[i]), p.put(P.t[i]);
    struct Grain {
        dem::ParticleRow row;
        Vec3 f, t;
    };
    std::vector<Grain> all;
    for (const auto& part : gather_to_root(mine)) {
        Unpacker u{part};
        while (!u.done()) {
            Grain g;
            g.row = get_row(u), g.f = u.vec(), g.t = u.vec();
            all.push_back(g);
        }
    }
    std::sort(all.begin(), all.end(),
              [](const Grain& a, const Grain& b) { return a.row.id < b.row.id; });
    dem::Particles g;
    for (const auto& [q, f, t] : all) {
        g.x.push_back(q.x), g.v.push_back(q.v), g.w.push_back(q.w), g.f.push_back(f),
            g.t.push_back(t);
        g.fext.push_back(q.fext), g.text.push_back(q.text);
        g.r.push_back(q.r), g.m.push_back(q.m), g.inv_m.push_back(1 / q.m);
        g.inv_i.push_back(1 / (0.4 * q.m * q.r * q.r)), g.r_prog.push_back(q.r_prog);
        g.temperature.push_back(q.temperature), g.t_active.push_back(q.t_active);
        g.species.push_back(q.species), g.id.push_back(q.id), g.active.push_back(q.active);
        g.fixed.push_back(q.fixed), g.ghost.push_back(0), g.coordination.push_back(q.coordination);
    }
    return g;
}

dem::SystemState gather_state(const dem::System& s) {
    const auto& P = s.particles();
    const dem::SystemState local = s.export_state();
    // Every rank has current forces or none has (they are evaluated together).
    const bool forces = parallel::min(local.forces_valid ? 1.0 : 0.0) > 0;
    const auto ids = all_gather(local.next_id);
    const std::int64_t next_id = *std::max_element(ids.begin(), ids.end());
    const double growth = parallel::max(local.growth);
    std::vector<std::byte> grains, springs;
    Packer g{grains}, h{springs};
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        put_row(g, s.row(i));
        for (const auto* a : {&local.contact_force, &local.contact_torque})
            for (int k = 0; k < 3; ++k) g.put(forces ? (*a)[3 * i + std::size_t(k)] : 0.0);
    }
    for (const auto& c : s.contact_history()) put_history(h, c);
    const auto grain_parts = gather_to_root(grains);
    const auto spring_parts = gather_to_root(springs);
    dem::SystemState st;
    if (rank() != 0) return st;
    st.time = local.time, st.steps = local.steps, st.next_id = next_id;
    st.skin = local.skin, st.growth = growth;
    st.lists_valid = 0, st.forces_valid = forces ? 1 : 0;
    st.wall_enabled = local.wall_enabled;
    struct Grain {
        dem::ParticleRow row;
        Vec3 fc, tc;
    };
    std::vector<Grain> all;
    for (const auto& part : grain_parts) {
        Unpacker u{part};
        while (!u.done()) {
            Grain q;
            q.row = get_row(u), q.fc = u.vec(), q.tc = u.vec();
            all.push_back(q);
        }
    }
    std::sort(all.begin(), all.end(),
              [](const Grain& a, const Grain& b) { return a.row.id < b.row.id; });
    std::unordered_map<std::int64_t, std::int64_t> index;  // id → position in the state
    auto put3 = [](std::vector<double>& a, const Vec3& v) {
        a.insert(a.end(), {v.x(), v.y(), v.z()});
    };
    for (const auto& [q, fc, tc] : all) {
        index[q.id] = std::int64_t(st.id.size());
        put3(st.x, q.x), put3(st.v, q.v), put3(st.w, q.w);
        if (forces) put3(st.contact_force, fc), put3(st.contact_torque, tc);
        put3(st.external_force, q.fext), put3(st.external_torque, q.text);
        st.radius.push_back(q.r), st.mass.push_back(q.m), st.radius_programmed.push_back(q.r_prog);
        st.temperature.push_back(q.temperature), st.t_active.push_back(q.t_active);
        st.species.push_back(q.species), st.id.push_back(q.id);
        st.coordination.push_back(q.coordination);
        st.active.push_back(q.active), st.fixed.push_back(q.fixed);
    }
    // The springs: an owned–ghost pair is held by both its ranks, from either side; each pair
    // is taken once, as seen from its smaller id (the history is antisymmetric), first rank first.
    std::vector<dem::ContactHistory> hist;
    for (const auto& part : spring_parts) {
        Unpacker u{part};
        while (!u.done()) {
            dem::ContactHistory c = get_history(u);
            if (c.b >= 0 && c.b < c.a) std::swap(c.a, c.b), c.shear = -c.shear, c.roll = -c.roll;
            hist.push_back(c);
        }
    }
    auto key = [](const dem::ContactHistory& c) { return std::tuple(c.a, c.b, c.slot); };
    std::stable_sort(hist.begin(), hist.end(),
                     [&](const auto& a, const auto& b) { return key(a) < key(b); });
    hist.erase(std::unique(hist.begin(), hist.end(),
                           [&](const auto& a, const auto& b) { return key(a) == key(b); }),
               hist.end());
    for (const auto& c : hist) {
        const auto a = index.find(c.a);
        if (a == index.end()) continue;
        if (c.b >= 0) {
            const auto b = index.find(c.b);
            if (b == index.end()) continue;
            st.pair_i.push_back(a->second), st.pair_j.push_back(b->second);
            put3(st.pair_shear, c.shear), put3(st.pair_roll, c.roll);
            st.pair_fn.push_back(0.0), st.pair_touch.push_back(1);
        } else {
            st.wall_particle.push_back(a->second), st.wall_index.push_back(-1 - c.b);
            st.wall_slot.push_back(c.slot);
            put3(st.wall_shear, c.shear), put3(st.wall_roll, c.roll),
                put3(st.wall_point, Vec3::Zero());
            st.wall_fn.push_back(0.0), st.wall_touch.push_back(1);
        }
    }
    return st;
}

std::vector<dem::ContactInfo> gather_contacts(const dem::System& s) {
    std::vector<std::byte> mine;
    Packer p{mine};
    for (const auto& c : s.contacts())
        p.put(c.j < 0 ? c.j : 0), p.put(c.xi), p.put(c.xj), p.put(c.fn), p.put(c.ft),
            p.put(std::uint8_t(c.cohesive));
    std::vector<dem::ContactInfo> all;
    for (const auto& part : gather_to_root(mine)) {
        Unpacker u{part};
        while (!u.done()) {
            dem::ContactInfo c{};
            c.i = 0, c.j = u.get<int>();
            c.xi = u.vec(), c.xj = u.vec(), c.fn = u.get<double>(), c.ft = u.vec();
            c.cohesive = u.get<std::uint8_t>() != 0;
            all.push_back(c);
        }
    }
    return all;
}

}  // namespace bridgelb::parallel
