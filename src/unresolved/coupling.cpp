#include "bridgelb/unresolved/coupling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "bridgelb/core/error.hpp"

namespace bridgelb::unresolved {

void validate(const CouplingOptions& o) {
    if (!(o.kernel_width >= 1.0))
        throw InputError(fmt::format(
            "unresolved.kernel_width is {:g} cells, below one lattice spacing dx: the smoothing kernel "
            "must span at least one cell (use >= dx, default max(3 dx, 2 d))",
            o.kernel_width));
    if (!(o.eps_min > 0 && o.eps_min <= 1) || !(o.eps_max > 0 && o.eps_max <= 1))
        throw InputError(fmt::format(
            "unresolved void-fraction clamp [{:g}, {:g}] is outside (0, 1]: both bounds must lie in (0, 1]",
            o.eps_min, o.eps_max));
    if (!(o.wall.amplitude >= 0) || !(o.wall.range > 0))
        throw InputError(
            fmt::format("unresolved wall correction: amplitude {:g} (must be >= 0) and range {:g} "
                        "d (must be > 0)",
                        o.wall.amplitude, o.wall.range));
    if (o.eps_min > o.eps_max)
        throw InputError(fmt::format("unresolved void-fraction clamp: min {:g} > max {:g}", o.eps_min, o.eps_max));
}

Coupling::Coupling(CouplingOptions o) : o_(o) { validate(o_); }

void Coupling::set_block(BlockPlace place) {
    place_ = std::move(place);
    decomposed_ = true;
    ghost_flags_ = false;  // exchanged at the first step (the flags do not change)
}

namespace {
// Central difference along axis a with periodic wrap, or one-sided at walls, solids and open
// (velocity/pressure) faces. On a block of a decomposed lattice a neighbour behind a halo face
// is a ghost: index C + (its face's offset) + its place in the plane.
constexpr std::int64_t kNoSlip = -1, kOpen = -2;
struct Stencil {
    int n[3];
    std::array<bool, 3> per;
    std::array<bool, 6> open;
    std::span<const std::uint8_t> solid;
    std::array<bool, 6> halo{};
    std::array<std::int64_t, 7> ghost_at{};            // C + the planes before face f
    const std::vector<double>* ghost_solid = nullptr;  // [6]
    std::int64_t lin(int x, int y, int z) const { return (std::int64_t(z) * n[1] + y) * n[0] + x; }
    // neighbour index along axis a, direction s; kNoSlip beyond a wall or in a solid, kOpen
    // beyond an open face
    std::int64_t nb(int x, int y, int z, int a, int s) const {
        int c[3] = {x, y, z};
        c[a] += s;
        if (c[a] < 0 || c[a] >= n[a]) {
            const int f = 2 * a + (s > 0 ? 1 : 0);
            if (halo[std::size_t(f)]) {
                const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
                const std::int64_t k = std::int64_t(c[v]) * n[u] + c[u];
                return ghost_solid[f][std::size_t(k)] != 0 ? kNoSlip : ghost_at[std::size_t(f)] + k;
            }
            if (open[std::size_t(f)]) return kOpen;
            if (!per[a]) return kNoSlip;
            c[a] = (c[a] + n[a]) % n[a];
        }
        const auto l = lin(c[0], c[1], c[2]);
        return solid.empty() || !solid[l] ? l : kNoSlip;
    }
};
// The field values the per-grain arithmetic reads at each kernel cell: ε, ν, U (3), ∇ρ (3),
// ∇²U (3); after the fluid step, U again (3).
constexpr int kSamples = 11, kSamplesAfter = 3;
}  // namespace

void Coupling::sort_grains(std::size_t N) {
    // Which rank sums each grain: the one whose block holds all its cells, or none (it
    // straddles blocks: sampled). Every rank finds the same answer from the cuts.
    home_.assign(N, kMine);
    sample_at_.assign(N + 1, 0);
    if (!decomposed_ || place_.to_owners) return;  // divided grains: partial sums, no samples
    const auto& g = place_.global;
    const auto& cuts = place_.cuts;
    const int A = int(cuts[0].size()) - 1, B = int(cuts[1].size()) - 1;  // grid A×B×C
    auto slab = [&](int axis, int x) {
        const auto& c = cuts[std::size_t(axis)];
        return int(std::upper_bound(c.begin() + 1, c.end() - 1, x) - (c.begin() + 1));
    };
#pragma omp parallel for schedule(static) if (N > 256)
    for (std::size_t i = 0; i < N; ++i) {
        int home = -1;
        for (auto k = start_[i]; k < start_[i + 1]; ++k) {
            const std::int64_t c = w_[std::size_t(k)].cell;
            const int x = int(c % g[0]), y = int((c / g[0]) % g[1]),
                      z = int(c / (std::int64_t(g[0]) * g[1]));
            const int r = slab(0, x) + A * (slab(1, y) + B * slab(2, z));
            if (k == start_[i])
                home = r;
            else if (r != home) {
                home = -1;
                break;
            }
        }
        home_[i] = home < 0 ? kStraddles : home == place_.rank ? kMine : kOther;
    }
    for (std::size_t i = 0; i < N; ++i)
        sample_at_[i + 1] =
            sample_at_[i] + (home_[i] == kStraddles ? start_[i + 1] - start_[i] : 0);
}

std::array<bool, 3> periodic_axes(const lbm::Fluid<double>& fl) {
    std::array<bool, 3> per{};
    for (int a = 0; a < 3; ++a) per[a] = fl.face(lbm::Face(2 * a)).type == lbm::FaceType::periodic;
    return per;
}

void Coupling::before_fluid(lbm::Fluid<double>& fl, const GrainsView& g, const Vec3& grad_p_mean,
                            const Vec3& force_eps) {
    if (!fl.porous()) fl.enable_porous();
    const std::size_t N = g.x.size();
    const std::int64_t C = fl.grid().interior_cells();
    const int nl[3] = {fl.nx(), fl.ny(), fl.nz()};
    // The whole lattice: the weights, their cells and the slabs are one rank's on every rank.
    const std::array<int, 3> ng =
        decomposed_ ? place_.global : std::array<int, 3>{nl[0], nl[1], nl[2]};
    const std::array<int, 3> lo = decomposed_ ? place_.lo : std::array<int, 3>{0, 0, 0};
    const auto per = decomposed_ ? place_.periodic : periodic_axes(fl);
    KernelDomain dom{ng[0], ng[1], ng[2], per,
                     decomposed_ ? std::span<const std::uint8_t>(place_.global_flags) : fl.flags()};
    if (decomposed_ && !ghost_flags_) {
        const auto flags = fl.flags();
        std::vector<double> mine(flags.begin(), flags.end());
        auto planes = place_.ghosts(mine, 1);
        for (int f = 0; f < 6; ++f) ghost_solid_[f] = std::move(planes[std::size_t(f)]);
        ghost_flags_ = true;
    }
    // 1. weights: each grain's into its own slot (in parallel), then packed in grain order
    const int span_cells = int(std::ceil(o_.kernel_width)) + 2;
    const std::int64_t cap = std::int64_t(span_cells) * span_cells * span_cells;
    start_.assign(N + 1, 0);
    if (cap <= 4096) {
        slot_.resize(std::size_t(N * cap));
        count_.assign(N, 0);
#pragma omp parallel
        {
            std::vector<Weight> tmp;
            tmp.reserve(std::size_t(cap));
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < N; ++i) {
                tmp.clear();
                kernel_weights(dom, {g.x[i][0], g.x[i][1], g.x[i][2]}, o_.kernel_width, tmp);
                count_[i] = int(tmp.size());
                std::copy(tmp.begin(), tmp.end(), slot_.begin() + std::int64_t(i) * cap);
            }
        }
        for (std::size_t i = 0; i < N; ++i) start_[i + 1] = start_[i] + count_[i];
        w_.resize(std::size_t(start_[N]));
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < N; ++i)
            std::copy_n(slot_.begin() + std::int64_t(i) * cap, count_[i], w_.begin() + start_[i]);
    } else {  // very wide kernels: serial
        w_.clear();
        for (std::size_t i = 0; i < N; ++i) {
            start_[i] = std::int64_t(w_.size());
            kernel_weights(dom, {g.x[i][0], g.x[i][1], g.x[i][2]}, o_.kernel_width, w_);
        }
        start_[N] = std::int64_t(w_.size());
    }
    // Each entry's cell in this block (−1: another rank's); one rank: the cell itself.
    const std::int64_t E = start_[N];
    local_.resize(std::size_t(E));
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < E; ++k) {
        std::int64_t c = w_[std::size_t(k)].cell;
        if (decomposed_) {
            const int x = int(c % ng[0]) - lo[0], y = int((c / ng[0]) % ng[1]) - lo[1],
                      z = int(c / (std::int64_t(ng[0]) * ng[1])) - lo[2];
            c = x >= 0 && x < nl[0] && y >= 0 && y < nl[1] && z >= 0 && z < nl[2]
                    ? (std::int64_t(z) * nl[1] + y) * nl[0] + x
                    : -1;
        }
        local_[std::size_t(k)] = c;
    }
    // Scatters to cells run in parallel over z-slabs at least one kernel span thick: even slabs,
    // then odd ones, grains of a slab in index order. Slabs two apart touch disjoint cells, and
    // every cell's sum order is fixed (not the thread count's, nor the rank count's: the slabs
    // are the whole lattice's), so results are deterministic.
    {
        const int nz = ng[2];
        int nslab = nz / span_cells;
        if (nslab % 2) --nslab;  // even, so a periodic wrap never joins two slabs of one phase
        slab_start_.assign(std::size_t(std::max(nslab, 1)) + 1, 0);
        slab_of_.resize(N);
        for (std::size_t i = 0; i < N; ++i) {
            double z = g.x[i][2];
            if (per[2]) z -= nz * std::floor(z / nz);
            const int sl = nslab >= 2 ? std::clamp(int(z / (double(nz) / nslab)), 0, nslab - 1) : 0;
            slab_of_[i] = sl, ++slab_start_[sl + 1];
        }
        for (std::size_t k = 1; k < slab_start_.size(); ++k) slab_start_[k] += slab_start_[k - 1];
        slab_grains_.resize(N);
        std::vector<std::int64_t> fill(slab_start_.begin(), slab_start_.end() - 1);
        for (std::size_t i = 0; i < N; ++i) slab_grains_[fill[slab_of_[i]]++] = i;
        nslab_ = std::max(nslab, 1);
    }
    auto by_slab = [&](auto&& scatter) {
        if (nslab_ < 2) {
            for (std::size_t i = 0; i < N; ++i) scatter(i);
            return;
        }
        for (int phase = 0; phase < 2; ++phase) {
#pragma omp parallel for schedule(dynamic, 1)
            for (int sl = phase; sl < nslab_; sl += 2)
                for (auto k = slab_start_[sl]; k < slab_start_[sl + 1]; ++k) scatter(slab_grains_[k]);
        }
    };
    // void fraction
    solid_frac_.assign(std::size_t(C), 0.0);
    by_slab([&](std::size_t i) {
        const double vp = std::numbers::pi / 6.0 * g.d[i] * g.d[i] * g.d[i];
        for (auto k = start_[i]; k < start_[i + 1]; ++k)
            if (const auto c = local_[std::size_t(k)]; c >= 0) solid_frac_[c] += vp * w_[k].w;
    });
    auto eps = fl.void_fraction();
#pragma omp parallel for schedule(static)
    for (std::int64_t c = 0; c < C; ++c) eps[c] = std::clamp(1.0 - solid_frac_[c], o_.eps_min, o_.eps_max);

    // 2. fields of the last fluid step, ∇ρ and ∇²U, at the cells under a kernel only (marked
    //    first, then computed once each in a streaming pass; unmarked entries are never read)
    const auto U = fl.porous_velocity();
    std::array<bool, 6> open{};
    for (int f = 0; f < 6; ++f) {
        const auto t = fl.face(lbm::Face(f)).type;
        open[f] = t == lbm::FaceType::velocity || t == lbm::FaceType::pressure;
    }
    Stencil st{{nl[0], nl[1], nl[2]}, per, open, fl.flags()};
    const bool need_p = o_.pressure_force, need_v = o_.viscous_force;
    touched_.assign(std::size_t(C), 0);
    for (const auto c : local_)
        if (c >= 0) touched_[std::size_t(c)] = 1;
    gradrho_.resize(3 * std::size_t(C)), lapu_.resize(3 * std::size_t(C));
    // ρ of the last step in one streaming pass (the stencil reads each cell up to seven times)
    if (need_p) rho_.resize(std::size_t(C)), fl.fill_density(rho_);
    // Behind a halo face: the neighbour's plane of ρ and U (ghost index C + offset + place).
    std::array<std::vector<double>, 6> ghost;
    if (decomposed_ && (need_p || need_v)) {
        field_.resize(4 * std::size_t(C));
#pragma omp parallel for schedule(static)
        for (std::int64_t c = 0; c < C; ++c) {
            field_[4 * std::size_t(c)] = need_p ? rho_[std::size_t(c)] : 0.0;
            for (int b = 0; b < 3; ++b) field_[4 * std::size_t(c) + 1 + b] = U[3 * c + b];
        }
        ghost = place_.ghosts(field_, 4);
        st.halo = place_.halo;
        st.ghost_solid = ghost_solid_;
        std::int64_t at = C;
        for (int f = 0; f < 6; ++f)
            st.ghost_at[std::size_t(f)] = at, at += std::int64_t(ghost_solid_[f].size());
    }
    // ρ and U of a cell of the block or of a ghost
    auto ghost_value = [&](std::int64_t k, int q) {
        int f = 0;
        while (k >= st.ghost_at[std::size_t(f) + 1] && f < 5) ++f;
        return ghost[std::size_t(f)]
                    [4 * std::size_t(k - st.ghost_at[std::size_t(f)]) + std::size_t(q)];
    };
    if (decomposed_) st.ghost_at[6] = std::numeric_limits<std::int64_t>::max();
    if (need_p || need_v) {
        // Cells away from the block's faces with fluid all round take the neighbours at fixed
        // offsets (the same arithmetic as the general path, so the same bits).
        const bool any_solid = fl.fluid_cells() != C;
        const std::uint8_t* flags = fl.flags().data();
        const std::int64_t sx = 1, sy = fl.nx(), sz = std::int64_t(fl.nx()) * fl.ny();
        const std::int64_t step[3] = {sx, sy, sz};
#pragma omp parallel for collapse(2) schedule(static)
        for (int z = 0; z < fl.nz(); ++z)
            for (int y = 0; y < fl.ny(); ++y)
                for (int x = 0; x < fl.nx(); ++x) {
                    const auto l = st.lin(x, y, z);
                    if (!touched_[l]) continue;
                    double gr[3] = {0, 0, 0}, lap[3] = {0, 0, 0};
                    const bool inner =
                        x > 0 && x < fl.nx() - 1 && y > 0 && y < fl.ny() - 1 && z > 0 &&
                        z < fl.nz() - 1 &&
                        (!any_solid || (!flags[l - sx] && !flags[l + sx] && !flags[l - sy] &&
                                        !flags[l + sy] && !flags[l - sz] && !flags[l + sz]));
                    if (inner) {
                        for (int a = 0; a < 3; ++a) {
                            const auto p = l + step[a], m = l - step[a];
                            if (need_p) gr[a] = 0.5 * (rho_[std::size_t(p)] - rho_[std::size_t(m)]);
                            if (need_v)
                                for (int b = 0; b < 3; ++b)
                                    lap[b] += U[3 * p + b] + U[3 * m + b] - 2.0 * U[3 * l + b];
                        }
                        for (int a = 0; a < 3; ++a)
                            gradrho_[3 * l + a] = gr[a], lapu_[3 * l + a] = lap[a];
                        continue;
                    }
                    for (int a = 0; a < 3; ++a) {
                        const auto p = st.nb(x, y, z, a, +1), m = st.nb(x, y, z, a, -1);
                        if (need_p) {
                            auto rho = [&](std::int64_t k) {
                                return k < C ? rho_[std::size_t(k)] : ghost_value(k, 0);
                            };
                            if (p >= 0 && m >= 0) gr[a] = 0.5 * (rho(p) - rho(m));
                            else if (p >= 0) gr[a] = rho(p) - rho(l);
                            else if (m >= 0) gr[a] = rho(l) - rho(m);
                        }
                        if (need_v)
                            for (int b = 0; b < 3; ++b) {
                                // a wall/solid neighbour has U = 0 (no slip); an open face zero
                                // normal gradient
                                auto at = [&](std::int64_t k) {
                                    return k >= C       ? ghost_value(k, 1 + b)
                                           : k >= 0     ? U[3 * k + b]
                                           : k == kOpen ? U[3 * l + b]
                                                        : 0.0;
                                };
                                lap[b] += at(p) + at(m) - 2.0 * U[3 * l + b];
                            }
                    }
                    for (int a = 0; a < 3; ++a) gradrho_[3 * l + a] = gr[a], lapu_[3 * l + a] = lap[a];
                }
    } else {
        std::fill(gradrho_.begin(), gradrho_.end(), 0.0), std::fill(lapu_.begin(), lapu_.end(), 0.0);
    }
    // The per-grain sums over the kernel cells (ε, ν, u = Σ W U/ε, ∇ρ, ∇²U). A grain whose
    // cells lie in one block is summed by that block's rank from its fields; a grain straddling
    // blocks from samples of the fields at its cells, each taken by the rank holding the cell.
    // Both go to the other ranks in one exact sum (each value nonzero on one rank), so every
    // rank holds every grain's sums, in one rank's order and bits.
    const bool divided = decomposed_ && bool(place_.to_owners);
    const bool have_ghosts = divided && g.ghost.size() == N;
    ghost_.assign(N, 0);
    if (have_ghosts) std::copy(g.ghost.begin(), g.ghost.end(), ghost_.begin());
    auto is_ghost = [&](std::size_t i) { return ghost_[i] != 0; };
    sort_grains(N);
    const std::size_t S = std::size_t(sample_at_[N]);
    sums_.assign((N + S) * kSamples, 0.0);
    auto fields_at = [&](std::int64_t c, double* v) {
        v[0] = eps[c], v[1] = fl.viscosity_at(c);
        for (int a = 0; a < 3; ++a)
            v[2 + a] = U[3 * c + a], v[5 + a] = gradrho_[3 * c + a], v[8 + a] = lapu_[3 * c + a];
    };
    // the sums of grain i, entry k's fields from at(k, v) (an `at` returning false skips the
    // entry: divided grains, another rank's cell)
    auto sum_grain = [&](std::size_t i, auto&& at, double* out) {
        double e = 0, nu = 0, v[kSamples];
        Vec3 u = Vec3::Zero(), gp = Vec3::Zero(), lu = Vec3::Zero();
        for (auto k = start_[i]; k < start_[i + 1]; ++k) {
            if constexpr (std::is_same_v<decltype(at(k, v)), bool>) {
                if (!at(k, v)) continue;
            } else {
                at(k, v);
            }
            const double wt = w_[k].w;
            e += wt * v[0];
            nu += wt * v[1];
            const double we = wt / v[0];  // one division per entry, not one per component
            for (int a = 0; a < 3; ++a) {
                u[a] += we * v[2 + a];
                gp[a] += wt * v[5 + a];
                lu[a] += wt * v[8 + a];
            }
        }
        out[0] = e, out[1] = nu;
        for (int a = 0; a < 3; ++a) out[2 + a] = u[a], out[5 + a] = gp[a], out[8 + a] = lu[a];
    };
    double* const samples = sums_.data() + N * kSamples;
    if (divided) {
        // Each holder sums the grain's cells of its block (entries in order); the owner adds
        // the others' (one exchange between the holders), then runs the arithmetic below.
#pragma omp parallel for schedule(static) if (N > 256)
        for (std::size_t i = 0; i < N; ++i)
            sum_grain(
                i,
                [&](std::int64_t k, double* v) {
                    const auto c = local_[std::size_t(k)];
                    if (c >= 0) fields_at(c, v);
                    return c >= 0;
                },
                &sums_[i * kSamples]);
        place_.to_owners(std::span<double>(sums_.data(), N * kSamples), kSamples);
    } else {
#pragma omp parallel for schedule(static) if (N > 256)
        for (std::size_t i = 0; i < N; ++i) {
            if (home_[i] == kMine)
                sum_grain(
                    i, [&](std::int64_t k, double* v) { fields_at(local_[std::size_t(k)], v); },
                    &sums_[i * kSamples]);
            else if (home_[i] == kStraddles)
                for (auto k = start_[i]; k < start_[i + 1]; ++k)
                    if (const auto c = local_[std::size_t(k)]; c >= 0)
                        fields_at(c, samples + (sample_at_[i] + k - start_[i]) * kSamples);
        }
    }
    if (decomposed_ && !divided) place_.complete(sums_);
#pragma omp parallel for schedule(static) if (N > 256)
    for (std::size_t i = 0; i < N; ++i)
        if (!divided && home_[i] == kStraddles)
            sum_grain(
                i,
                [&](std::int64_t k, double* v) {
                    std::copy_n(samples + (sample_at_[i] + k - start_[i]) * kSamples, kSamples, v);
                },
                &sums_[i * kSamples]);

    // 3–4. per grain
    beta_.assign(N, 0.0), eps_i_.assign(N, 1.0), re_i_.assign(N, 0.0), wall_c_.assign(N, 1.0);
    const bool wall = o_.wall.enabled && g.wall_gap.size() == N;
    vt_.assign(N, Vec3::Zero()), fexp_.assign(N, Vec3::Zero());
    ub_i_.assign(N, Vec3::Zero()), fd_i_.assign(N, Vec3::Zero());
    const double cs2 = 1.0 / 3.0;
#pragma omp parallel for schedule(static) if (N > 256)
    for (std::size_t i = 0; i < N; ++i) {
        if (is_ghost(i)) continue;  // its owner's arithmetic, below
        const double* v = &sums_[i * kSamples];
        const double e = v[0], nu = v[1];
        const Vec3 u(v[2], v[3], v[4]), gp(v[5], v[6], v[7]), lu(v[8], v[9], v[10]);
        const double d = g.d[i], vp = std::numbers::pi / 6.0 * d * d * d;
        Vec3 f = Vec3::Zero();
        if (o_.pressure_force) f -= vp * (cs2 * gp + grad_p_mean);
        if (o_.viscous_force) f += vp * nu * lu;  // ρ = 1 (lattice reference density)
        fexp_[i] = f;
        const double slip = (u - g.v[i]).norm();
        double b = drag_coefficient(o_.law, d, e, slip, 1.0, nu);
        if (wall) b *= (wall_c_[i] = o_.wall.factor(g.wall_gap[i]));
        eps_i_[i] = e;
        re_i_[i] = d * e * slip / nu;
        const bool fixed = !g.fixed.empty() && g.fixed[i];
        if (fixed) {
            beta_[i] = b, vt_[i] = g.v[i];
        } else {
            const double m = g.m[i];
            beta_[i] = b / (1.0 + b / m);
            Vec3 G = f;
            if (!g.other.empty()) G += g.other[i];
            vt_[i] = g.v[i] + G / m;
        }
    }
    if (divided) {
        // The copies spread their owner's drag: β', ṽ and f_exp from the owner.
        std::vector<double> drag(7 * N);
        for (std::size_t i = 0; i < N; ++i) {
            drag[7 * i] = beta_[i];
            for (int a = 0; a < 3; ++a)
                drag[7 * i + 1 + std::size_t(a)] = vt_[i][a],
                                 drag[7 * i + 4 + std::size_t(a)] = fexp_[i][a];
        }
        place_.to_ghosts(drag, 7);
        for (std::size_t i = 0; i < N; ++i)
            if (is_ghost(i)) {
                beta_[i] = drag[7 * i];
                for (int a = 0; a < 3; ++a)
                    vt_[i][a] = drag[7 * i + 1 + std::size_t(a)],
                    fexp_[i][a] = drag[7 * i + 4 + std::size_t(a)];
            }
    }
    // 5. spread, into the fluid's own fields: its per-cell force F is the force density that
    //    scales with ε (ρ_f ε g), then the explicit exchange −Σ W f_exp and the drag's known part
    //    Σ W β' ṽ (its −K U/ε is implicit in the kernel); no per-cell copy of either part.
    auto K = fl.drag_coefficient();
    auto F = fl.force_field();
    force_eps_ = force_eps;
#pragma omp parallel for schedule(static)
    for (std::int64_t c = 0; c < C; ++c) {
        K[c] = 0;
        for (int a = 0; a < 3; ++a) F[3 * c + a] = eps[c] * force_eps[a];
    }
    by_slab([&](std::size_t i) {
        for (auto k = start_[i]; k < start_[i + 1]; ++k) {
            const auto c = local_[std::size_t(k)];
            if (c < 0) continue;  // another rank's cell
            const double wt = w_[k].w, wb = wt * beta_[i];
            K[c] += wb;
            for (int a = 0; a < 3; ++a) F[3 * c + a] += wb * vt_[i][a] - wt * fexp_[i][a];
        }
    });
}

Vec3 Coupling::fluid_exchange(const lbm::Fluid<double>& fl) const {
    // Σ_c (F − ε ρ_f g − K U/ε): the coupling part of the force the fluid received in the last
    // step (before_fluid's fields, the U that step solved for). Fixed order: reproducible.
    const auto U = fl.porous_velocity();
    const auto eps = fl.void_fraction();
    const auto K = fl.drag_coefficient();
    const auto F = fl.force_field();
    Vec3 fx = Vec3::Zero();
    for (std::int64_t c = 0; c < fl.grid().interior_cells(); ++c)
        for (int a = 0; a < 3; ++a)
            fx[a] += F[3 * c + a] - eps[c] * force_eps_[a] - K[c] * U[3 * c + a] / eps[c];
    return fx;
}

void Coupling::after_fluid(const lbm::Fluid<double>& fl, std::span<Vec3> force) {
    const std::size_t N = force.size();
    const auto U = fl.porous_velocity();
    // u = Σ W U/ε of the step just made, per grain, summed and completed as before it
    const std::size_t S = std::size_t(sample_at_[N]);
    after_.assign((N + S) * kSamplesAfter, 0.0);
    double* const samples = after_.data() + N * kSamplesAfter;
    const double* const eps_samples = sums_.data() + N * kSamples;  // ε before the step
    auto sum_grain = [&](std::size_t i, auto&& at) {
        Vec3 u = Vec3::Zero();
        for (auto k = start_[i]; k < start_[i + 1]; ++k) {
            double e, v[3];
            at(k, e, v);
            const double we = w_[k].w / e;
            for (int a = 0; a < 3; ++a) u[a] += we * v[a];
        }
        return u;
    };
    const auto eps = fl.void_fraction();
    const bool divided = decomposed_ && bool(place_.to_owners);
    if (divided) {
        // Each holder's share over its cells, added on the owner (as before the step).
#pragma omp parallel for schedule(static) if (N > 256)
        for (std::size_t i = 0; i < N; ++i) {
            Vec3 u = Vec3::Zero();
            for (auto k = start_[i]; k < start_[i + 1]; ++k) {
                const auto c = local_[std::size_t(k)];
                if (c < 0) continue;
                const double we = w_[k].w / eps[c];
                for (int a = 0; a < 3; ++a) u[a] += we * U[3 * c + a];
            }
            for (int a = 0; a < 3; ++a) after_[i * kSamplesAfter + std::size_t(a)] = u[a];
        }
        place_.to_owners(std::span<double>(after_.data(), N * kSamplesAfter), kSamplesAfter);
    }
#pragma omp parallel for schedule(static) if (N > 256)
    for (std::size_t i = 0; i < N; ++i) {
        if (divided) continue;
        if (home_[i] == kMine) {
            const Vec3 u = sum_grain(i, [&](std::int64_t k, double& e, double* v) {
                const auto c = local_[std::size_t(k)];
                e = eps[c];
                for (int a = 0; a < 3; ++a) v[a] = U[3 * c + a];
            });
            for (int a = 0; a < 3; ++a) after_[i * kSamplesAfter + std::size_t(a)] = u[a];
        } else if (home_[i] == kStraddles) {
            for (auto k = start_[i]; k < start_[i + 1]; ++k)
                if (const auto c = local_[std::size_t(k)]; c >= 0)
                    for (int a = 0; a < 3; ++a)
                        samples[(sample_at_[i] + k - start_[i]) * kSamplesAfter + a] = U[3 * c + a];
        }
    }
    if (decomposed_ && !divided) place_.complete(after_);
#pragma omp parallel for schedule(static) if (N > 256)
    for (std::size_t i = 0; i < N; ++i) {
        Vec3 u(after_[i * kSamplesAfter], after_[i * kSamplesAfter + 1],
               after_[i * kSamplesAfter + 2]);
        if (!divided && home_[i] == kStraddles)
            u = sum_grain(i, [&](std::int64_t k, double& e, double* v) {
                const std::size_t at = std::size_t(sample_at_[i] + k - start_[i]);
                e = eps_samples[at * kSamples];
                for (int a = 0; a < 3; ++a) v[a] = samples[at * kSamplesAfter + std::size_t(a)];
            });
        if (divided && ghost_[i]) {  // its owner's load
            ub_i_[i] = Vec3::Zero(), fd_i_[i] = Vec3::Zero(), force[i] = Vec3::Zero();
            continue;
        }
        ub_i_[i] = u;
        fd_i_[i] = beta_[i] * (u - vt_[i]);
        force[i] = fd_i_[i] + fexp_[i];
    }
    Vec3 gx = Vec3::Zero();  // divided grains: this rank's own grains
    for (std::size_t i = 0; i < N; ++i) gx += force[i];
    grain_ex_ = gx;
#ifndef NDEBUG
    if (!decomposed_) {  // a block's fluid holds its cells' share only
        const Vec3 fx = fluid_exchange(fl);
        double scale = 0;
        for (std::size_t i = 0; i < N; ++i) scale += force[i].norm();
        assert((fx + gx).norm() <= 1e-9 * std::max(scale, 1e-300) + 1e-300 &&
               "unresolved coupling: grains and fluid exchange unequal momentum");
    }
#endif
}

}  // namespace bridgelb::unresolved
