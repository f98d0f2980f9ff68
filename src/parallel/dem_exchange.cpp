#include "bridgelb/parallel/dem_exchange.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "bridgelb/core/error.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/decomposition.hpp"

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
    d.grid_ = grid;
    for (int k = 0; k < 3; ++k) {
        const double width = size[k] / grid[k];
        auto& b = d.bounds_[std::size_t(k)];
        b.resize(std::size_t(grid[k]) + 1);
        for (int c = 0; c < grid[k]; ++c) b[std::size_t(c)] = lo[k] + c * width;
        b.back() = hi[k];
    }
    return d;
}

DemBlocks DemBlocks::lattice(const Decomposition& dec, const Vec3& origin, double dx) {
    if (!(dx > 0))
        throw InputError(fmt::format("DEM blocks of a lattice: dx = {:g} must be > 0", dx));
    DemBlocks d;
    d.grid_ = dec.grid();
    for (int k = 0; k < 3; ++k) {
        auto& b = d.bounds_[std::size_t(k)];
        b.clear();
        for (int c : dec.cuts(k)) b.push_back(origin[k] + c * dx);
    }
    d.periodic_ = dec.periodic();
    return d;
}

double DemBlocks::period(int k) const {
    const auto& b = bounds_[std::size_t(k)];
    return periodic_[std::size_t(k)] ? b.back() - b.front() : 0.0;
}

std::array<int, 3> DemBlocks::coords(int rank) const {
    return {rank % grid_[0], (rank / grid_[0]) % grid_[1], rank / (grid_[0] * grid_[1])};
}

std::pair<double, double> DemBlocks::extent(int rank, int k) const {
    const int c = coords(rank)[std::size_t(k)];
    const auto& b = bounds_[std::size_t(k)];
    constexpr double inf = std::numeric_limits<double>::infinity();
    if (periodic_[std::size_t(k)]) return {b[std::size_t(c)], b[std::size_t(c) + 1]};
    return {c == 0 ? -inf : b[std::size_t(c)], c == grid_[k] - 1 ? inf : b[std::size_t(c) + 1]};
}

int DemBlocks::owner(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k) {
        // The inner boundaries at or below x: the slab index (outside the box the outer slab).
        const auto& b = bounds_[std::size_t(k)];
        double at = x[k];
        if (const double L = period(k); L > 0) {  // its image in the box
            at -= L * std::floor((at - b.front()) / L);
            if (at >= b.back()) at = b.front();  // (round-off at the seam)
        }
        c[std::size_t(k)] = int(std::upper_bound(b.begin() + 1, b.end() - 1, at) - (b.begin() + 1));
    }
    return c[0] + grid_[0] * (c[1] + grid_[1] * c[2]);
}

double DemBlocks::distance(int rank, const Vec3& x) const {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        const auto [b0, b1] = extent(rank, k);
        auto off = [&](double at) { return at < b0 ? b0 - at : (at > b1 ? at - b1 : 0.0); };
        double o = off(x[k]);
        if (const double L = period(k); L > 0)  // the nearest image
            o = std::min({o, off(x[k] - L), off(x[k] + L)});
        d2 += o * o;
    }
    return std::sqrt(d2);
}

std::vector<int> DemBlocks::neighbours(int rank, double range) const {
    std::vector<int> out;
    for (int r = 0; r < ranks(); ++r) {
        if (r == rank) continue;
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
            const auto [a0, a1] = extent(rank, k);
            const auto [b0, b1] = extent(r, k);
            auto gap_to = [&](double shift) {
                return std::max({0.0, b0 + shift - a1, a0 - b1 - shift});
            };
            double gap = gap_to(0);
            if (const double L = period(k); L > 0) gap = std::min({gap, gap_to(-L), gap_to(L)});
            d2 += gap * gap;
        }
        if (std::sqrt(d2) < range) out.push_back(r);
    }
    return out;
}

std::string DemBlocks::describe() const {
    // Equal blocks by their widths; otherwise each cut axis's boundaries.
    std::string widths, cuts;
    bool equal = true;
    for (int k = 0; k < 3; ++k) {
        const auto& b = bounds_[std::size_t(k)];
        const double w = (b.back() - b.front()) / grid_[k];
        for (std::size_t c = 0; c + 1 < b.size(); ++c)
            equal = equal && std::abs(b[c + 1] - b[c] - w) <= 1e-9 * std::abs(w);
        widths += fmt::format("{}{:.4g}", k ? " × " : "", 1e3 * w);
        if (grid_[k] > 1) {
            cuts += fmt::format("{}{} ", cuts.empty() ? "" : ", ", "xyz"[k]);
            for (std::size_t c = 0; c < b.size(); ++c)
                cuts += fmt::format("{}{:.4g}", c ? "|" : "", 1e3 * b[c]);
        }
    }
    return fmt::format(
        "{}×{}×{}, {}", grid_[0], grid_[1], grid_[2],
        equal ? fmt::format("blocks {} mm", widths) : fmt::format("cut at {} mm", cuts));
}

// ---- exchange ----------------------------------------------------------------------------

DemExchange::DemExchange(DemBlocks blocks, double reach)
    : blocks_(blocks), reach_(reach), rank_(rank()) {
    if (!(reach >= 0))
        throw InputError(
            fmt::format("the DEM exchange's coupling reach {:g} m must be ≥ 0", reach));
    if (blocks_.ranks() != size())
        throw InputError(
            fmt::format("the DEM blocks are {} for {} ranks", blocks_.ranks(), size()));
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

std::vector<double> DemExchange::gather_all(std::span<const double> local) {
    // Counts first, then every rank's values padded to the longest (all_gather takes equal
    // lengths).
    const auto counts = all_gather(std::int64_t(local.size()));
    std::int64_t most = 0;
    for (auto n : counts) most = std::max(most, n);
    std::vector<double> mine(std::size_t(most), 0.0);
    std::copy(local.begin(), local.end(), mine.begin());
    const auto padded = all_gather(mine);
    std::vector<double> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
        out.insert(out.end(), padded.begin() + std::ptrdiff_t(r * std::size_t(most)),
                   padded.begin() + std::ptrdiff_t(r * std::size_t(most) + std::size_t(counts[r])));
    return out;
}

void DemExchange::migrate(dem::System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto& P = s.particles();
    // The contact range is taken anew at each build (grains may have grown), and with it the
    // neighbour blocks (the same relation on every rank: block distances are symmetric).
    // With a coupling reach, the ghosts also cover the blocks a grain's stencil reaches.
    const double rmax = parallel::max(s.largest_radius());
    const double range =
        std::max({2 * rmax + beyond_two_, reach_, rmax + beyond_one_}) + s.skin();
    peers_ = blocks_.neighbours(rank_, range);
    const std::size_t np = peers_.size();
    auto peer_of = [&](int r) {
        const auto it = std::lower_bound(peers_.begin(), peers_.end(), r);
        return it != peers_.end() && *it == r ? std::size_t(it - peers_.begin()) : np;
    };
    std::vector<dem::ContactHistory> hist = s.contact_history();
    // 1. Owned grains whose centre left the block go to the block's rank, with their history
    //    (a grain moves less than the skin between builds: into a neighbour block).
    std::unordered_map<std::int64_t, std::size_t> leaving;  // id → peer index of its new owner
    std::vector<std::vector<int>> rows_to(np);
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        const int o = blocks_.owner(P.x[i]);
        if (o == rank_) continue;
        const std::size_t k = peer_of(o);
        if (k == np)
            throw RunError(fmt::format(
                "DEM migration: grain {} at ({:.6g}, {:.6g}, {:.6g}) m moved from rank {}'s block "
                "to rank {}'s, which is not a neighbour (it moved more than the contact range "
                "{:.4g} mm since the last list build)",
                P.id[i], P.x[i].x(), P.x[i].y(), P.x[i].z(), rank_, o, 1e3 * range));
        leaving[P.id[i]] = k, rows_to[k].push_back(int(i));
    }
    std::vector<std::vector<const dem::ContactHistory*>> hist_to(np);
    for (const auto& h : hist) {
        auto a = leaving.find(h.a);
        if (a != leaving.end()) hist_to[a->second].push_back(&h);
        if (h.b >= 0)
            if (auto b = leaving.find(h.b);
                b != leaving.end() && (a == leaving.end() || a->second != b->second))
                hist_to[b->second].push_back(&h);
    }
    std::vector<std::vector<std::byte>> out(np);
    for (std::size_t k = 0; k < np; ++k) {
        Packer p{out[k]};
        p.put(std::int64_t(rows_to[k].size()));
        for (int i : rows_to[k]) put_row(p, s.row(std::size_t(i)));
        p.put(std::int64_t(hist_to[k].size()));
        for (auto* h : hist_to[k]) put_history(p, *h);
        stats_.migrate_bytes += out[k].size();
    }
    stats_.moved += std::int64_t(leaving.size());
    s.remove_particles([&](std::size_t i) { return P.ghost[i] || leaving.count(P.id[i]) > 0; });
    // 2. The grains that came here, in rank order.
    const auto in = exchange_with(peers_, out);
    for (std::size_t k = 0; k < np; ++k) {
        Unpacker u{in[k]};
        const auto rows = u.get<std::int64_t>();
        for (std::int64_t q = 0; q < rows; ++q) s.add_row(get_row(u), false);
        const auto nh = u.get<std::int64_t>();
        for (std::int64_t q = 0; q < nh; ++q) hist.push_back(get_history(u));
    }
    // 3. Ghosts: a copy of every owned grain within the contact range of a neighbour block.
    const std::size_t owned = P.size();
    send_.assign(np, {});
    std::vector<std::vector<std::byte>> gout(np);
    for (std::size_t i = 0; i < owned; ++i)
        for (std::size_t k = 0; k < np; ++k)
            if (blocks_.distance(peers_[k], P.x[i]) < range) send_[k].push_back(int(i));
    for (std::size_t k = 0; k < np; ++k) {
        Packer p{gout[k]};
        for (int i : send_[k]) put_row(p, s.row(std::size_t(i)));
        stats_.migrate_bytes += gout[k].size();
    }
    const auto gin = exchange_with(peers_, gout);
    ghost_begin_.assign(np, 0), ghost_count_.assign(np, 0);
    for (std::size_t k = 0; k < np; ++k) {
        ghost_begin_[k] = P.size();
        Unpacker u{gin[k]};
        while (!u.done()) s.add_row(get_row(u), true);
        ghost_count_[k] = P.size() - ghost_begin_[k];
    }
    stats_.ghosts = std::int64_t(P.size() - owned);
    // 4. The next list build takes the springs of its contacts from here (by ids).
    s.carry_history(std::move(hist));
    ++stats_.migrations;
    stats_.migrate_s += seconds_since(t0);
}

void DemExchange::refresh(dem::System& s) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t np = peers_.size();
    auto& P = s.particles();
    constexpr std::size_t kGhostBytes = 9 * sizeof(double);  // x, v, ω
    std::vector<std::vector<std::byte>> out(np);
    for (std::size_t k = 0; k < np; ++k) {
        auto& b = out[k];
        b.reserve(send_[k].size() * kGhostBytes);
        Packer p{b};
        for (int i : send_[k])
            p.put(P.x[std::size_t(i)]), p.put(P.v[std::size_t(i)]), p.put(P.w[std::size_t(i)]);
        stats_.ghost_bytes += b.size();
    }
    // The ghosts' count per neighbour is known since the migration: no count message.
    std::vector<std::size_t> sizes(np);
    for (std::size_t k = 0; k < np; ++k) sizes[k] = ghost_count_[k] * kGhostBytes;
    const auto in = exchange_with(peers_, out, sizes);
    for (std::size_t k = 0; k < np; ++k) {
        Unpacker u{in[k]};
        for (std::size_t q = 0; q < ghost_count_[k]; ++q) {
            const std::size_t i = ghost_begin_[k] + q;
            P.x[i] = u.vec(), P.v[i] = u.vec(), P.w[i] = u.vec();
        }
    }
    ++stats_.refreshes;
    stats_.refresh_s += seconds_since(t0);
}

void DemExchange::check_layout(const dem::System& s, std::span<double> values, int stride) const {
    const std::size_t n = s.particles().size();
    if (stride < 1 || values.size() != n * std::size_t(stride))
        throw std::logic_error(fmt::format(
            "DEM exchange: {} per-grain values with stride {} for {} grains (owned and ghosts)",
            values.size(), stride, n));
    std::size_t ghosts_end = s.owned_count();
    for (std::size_t k = 0; k < peers_.size(); ++k)
        ghosts_end = std::max(ghosts_end, ghost_begin_[k] + ghost_count_[k]);
    if (ghosts_end != n)
        throw std::logic_error("DEM exchange: the grains changed since the last migration");
}

void DemExchange::sum_to_owners(const dem::System& s, std::span<double> values, int stride) {
    check_layout(s, values, stride);
    const std::size_t np = peers_.size(), w = std::size_t(stride);
    // To each peer the values of its grains held here as ghosts; back, in send_ order, the
    // values of this rank's grains held there.
    std::vector<std::vector<std::byte>> out(np);
    std::vector<std::size_t> sizes(np);
    for (std::size_t k = 0; k < np; ++k) {
        const std::size_t n = ghost_count_[k] * w * sizeof(double);
        out[k].resize(n);
        if (n) std::memcpy(out[k].data(), values.data() + ghost_begin_[k] * w, n);
        sizes[k] = send_[k].size() * w * sizeof(double);
    }
    const auto in = exchange_with(peers_, out, sizes);
    for (std::size_t k = 0; k < np; ++k) {  // ascending ranks: a fixed order of the additions
        for (std::size_t q = 0; q < send_[k].size(); ++q)
            for (std::size_t j = 0; j < w; ++j) {
                double add;
                std::memcpy(&add, in[k].data() + (q * w + j) * sizeof(double), sizeof add);
                values[std::size_t(send_[k][q]) * w + j] += add;
            }
    }
}

void DemExchange::copy_to_ghosts(const dem::System& s, std::span<double> values, int stride) {
    check_layout(s, values, stride);
    const std::size_t np = peers_.size(), w = std::size_t(stride);
    std::vector<std::vector<std::byte>> out(np);
    std::vector<std::size_t> sizes(np);
    for (std::size_t k = 0; k < np; ++k) {
        out[k].resize(send_[k].size() * w * sizeof(double));
        for (std::size_t q = 0; q < send_[k].size(); ++q)
            std::memcpy(out[k].data() + q * w * sizeof(double),
                        values.data() + std::size_t(send_[k][q]) * w, w * sizeof(double));
        sizes[k] = ghost_count_[k] * w * sizeof(double);
    }
    const auto in = exchange_with(peers_, out, sizes);
    for (std::size_t k = 0; k < np; ++k)
        if (!in[k].empty())
            std::memcpy(values.data() + ghost_begin_[k] * w, in[k].data(), in[k].size());
}

void DemExchange::sum_over_holders(const dem::System& s, std::span<double> values,
                                   std::span<const std::int64_t> offsets) {
    const std::size_t n = s.particles().size();
    if (offsets.size() != n + 1 || offsets[0] != 0 ||
        std::size_t(offsets[n]) != values.size())
        throw std::logic_error(fmt::format(
            "DEM exchange: {} offsets over {} values for {} grains (owned and ghosts)",
            offsets.size(), values.size(), n));
    {
        std::vector<double> probe(n);  // the layout check of the fixed-stride exchanges
        check_layout(s, probe, 1);
    }
    const std::size_t np = peers_.size();
    auto seg = [&](std::size_t i) {
        return std::pair(offsets[i], offsets[i + 1] - offsets[i]);
    };
    auto bytes_of = [&](auto first, auto count, auto index) {
        std::size_t b = 0;
        for (std::size_t q = first; q < first + count; ++q) b += std::size_t(seg(index(q)).second);
        return b * sizeof(double);
    };
    // 1. Each ghost's segment to its owner, which adds them after its own.
    std::vector<std::vector<std::byte>> out(np);
    std::vector<std::size_t> sizes(np);
    for (std::size_t k = 0; k < np; ++k) {
        const auto gi = [&](std::size_t q) { return q; };
        const auto si = [&](std::size_t q) { return std::size_t(send_[k][q]); };
        out[k].resize(bytes_of(ghost_begin_[k], ghost_count_[k], gi));
        std::size_t at = 0;
        for (std::size_t i = ghost_begin_[k]; i < ghost_begin_[k] + ghost_count_[k]; ++i) {
            const auto [o, len] = seg(i);
            std::memcpy(out[k].data() + at, values.data() + o, std::size_t(len) * sizeof(double));
            at += std::size_t(len) * sizeof(double);
        }
        sizes[k] = bytes_of(0, send_[k].size(), si);
    }
    auto in = exchange_with(peers_, out, sizes);
    for (std::size_t k = 0; k < np; ++k) {  // ascending ranks: a fixed order of the additions
        std::size_t at = 0;
        for (int i : send_[k]) {
            const auto [o, len] = seg(std::size_t(i));
            for (std::int64_t j = 0; j < len; ++j, at += sizeof(double)) {
                double add;
                std::memcpy(&add, in[k].data() + at, sizeof add);
                values[std::size_t(o + j)] += add;
            }
        }
    }
    // 2. The totals back to every rank holding a copy.
    for (std::size_t k = 0; k < np; ++k) {
        out[k].assign(sizes[k], std::byte{0});
        std::size_t at = 0;
        for (int i : send_[k]) {
            const auto [o, len] = seg(std::size_t(i));
            std::memcpy(out[k].data() + at, values.data() + o, std::size_t(len) * sizeof(double));
            at += std::size_t(len) * sizeof(double);
        }
        sizes[k] = bytes_of(ghost_begin_[k], ghost_count_[k], [](std::size_t q) { return q; });
    }
    in = exchange_with(peers_, out, sizes);
    for (std::size_t k = 0; k < np; ++k) {
        std::size_t at = 0;
        for (std::size_t i = ghost_begin_[k]; i < ghost_begin_[k] + ghost_count_[k]; ++i) {
            const auto [o, len] = seg(i);
            std::memcpy(values.data() + o, in[k].data() + at, std::size_t(len) * sizeof(double));
            at += std::size_t(len) * sizeof(double);
        }
    }
}

// ---- gathering on rank 0 -----------------------------------------------------------------

namespace {
// A grain as output reads it: its row, total force and torque.
void append_grain(dem::Particles& g, const dem::ParticleRow& q, const Vec3& f, const Vec3& t) {
    g.x.push_back(q.x), g.v.push_back(q.v), g.w.push_back(q.w), g.f.push_back(f), g.t.push_back(t);
    g.fext.push_back(q.fext), g.text.push_back(q.text);
    g.r.push_back(q.r), g.m.push_back(q.m), g.inv_m.push_back(1 / q.m);
    g.inv_i.push_back(1 / (0.4 * q.m * q.r * q.r)), g.r_prog.push_back(q.r_prog);
    g.temperature.push_back(q.temperature), g.t_active.push_back(q.t_active);
    g.species.push_back(q.species), g.id.push_back(q.id), g.active.push_back(q.active);
    g.fixed.push_back(q.fixed), g.ghost.push_back(0), g.coordination.push_back(q.coordination);
}
}  // namespace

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
    for (const auto& [q, f, t] : all) append_grain(g, q, f, t);
    return g;
}

dem::Particles owned_grains(const dem::System& s) {
    const auto& P = s.particles();
    dem::Particles g;
    for (std::size_t i = 0; i < P.size(); ++i)
        if (!P.ghost[i]) append_grain(g, s.row(i), P.f[i], P.t[i]);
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
    // (springs: a checkpoint right after a migration, before the next list build, holds the
    // migrated contacts' springs among the carried ones)
    for (const auto& c : s.springs()) put_history(h, c);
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

std::vector<double> gather_by_id(const dem::System& s, std::span<const double> values, int stride) {
    const auto& P = s.particles();
    const std::size_t w = std::size_t(stride);
    std::vector<double> mine;  // id, then the grain's values
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        mine.push_back(double(P.id[i]));
        mine.insert(mine.end(), values.begin() + std::ptrdiff_t(i * w),
                    values.begin() + std::ptrdiff_t((i + 1) * w));
    }
    std::vector<std::vector<double>> rows;
    for (const auto& part : gather_to_root(std::as_bytes(std::span<const double>(mine)))) {
        const auto* d = reinterpret_cast<const double*>(part.data());
        const std::size_t n = part.size() / sizeof(double);
        for (std::size_t k = 0; k + w + 1 <= n; k += w + 1) rows.emplace_back(d + k, d + k + w + 1);
    }
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
    std::vector<double> out;
    out.reserve(rows.size() * w);
    for (const auto& r : rows) out.insert(out.end(), r.begin() + 1, r.end());
    return out;
}

std::vector<dem::ContactInfo> gather_contacts(const dem::System& s) {
    std::vector<std::byte> mine;
    Packer p{mine};
    const auto& P = s.particles();
    for (const auto& c : s.contacts()) {
        // the grains by id (a pair's second grain may be a ghost here), a wall by −1 − index
        p.put(P.id[std::size_t(c.i)]), p.put(c.j < 0 ? std::int64_t(c.j) : P.id[std::size_t(c.j)]);
        p.put(std::uint8_t(c.j < 0)), p.put(c.xi), p.put(c.xj), p.put(c.fn), p.put(c.ft),
            p.put(std::uint8_t(c.cohesive));
    }
    const auto parts = gather_to_root(mine);
    // The owned grains of every rank, in id order: gather_grains' order, which the contacts index.
    std::vector<std::int64_t> ids;
    {
        std::vector<std::byte> own;
        Packer q{own};
        for (std::size_t i = 0; i < P.size(); ++i)
            if (!P.ghost[i]) q.put(P.id[i]);
        for (const auto& part : gather_to_root(own)) {
            Unpacker u{part};
            while (!u.done()) ids.push_back(u.get<std::int64_t>());
        }
        std::sort(ids.begin(), ids.end());
    }
    auto index_of = [&](std::int64_t id) {
        const auto it = std::lower_bound(ids.begin(), ids.end(), id);
        return it != ids.end() && *it == id ? int(it - ids.begin()) : -1;
    };
    std::vector<dem::ContactInfo> all;
    for (const auto& part : parts) {
        Unpacker u{part};
        while (!u.done()) {
            dem::ContactInfo c{};
            const auto a = u.get<std::int64_t>(), b = u.get<std::int64_t>();
            const bool wall = u.get<std::uint8_t>() != 0;
            c.i = index_of(a), c.j = wall ? int(b) : index_of(b);
            c.xi = u.vec(), c.xj = u.vec(), c.fn = u.get<double>(), c.ft = u.vec();
            c.cohesive = u.get<std::uint8_t>() != 0;
            all.push_back(c);
        }
    }
    return all;
}

}  // namespace bridgelb::parallel
