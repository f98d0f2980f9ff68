#include "bridgelb/ibm/coupling.hpp"

#include <algorithm>
#include <cmath>

// Compiled with -ffp-contract=off (CMakeLists.txt): internal_momentum's sums and the per-cell
// terms completed on ranks (enclosed_terms, ResolvedCoupling::enclosed) are the same source
// expressions, and so the same bits, only when no multiply-add is fused but those written as
// std::fma.

namespace bridgelb::ibm {

namespace {
// A fluid's place in the global lattice (BlockFrame): cells per axis, periodic axes, first cell.
struct Place {
    int N[3], off[3];
    bool periodic[3];
    template <class Real>
    Place(const lbm::Fluid<Real>& fl, const BlockFrame& f) {
        const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
        for (int a = 0; a < 3; ++a) {
            const bool given = f.global[std::size_t(a)] > 0;
            N[a] = given ? f.global[std::size_t(a)] : n[a];
            periodic[a] = given ? f.periodic[std::size_t(a)]
                                : fl.face(lbm::Face(2 * a)).type == lbm::FaceType::periodic;
            off[a] = f.lo[std::size_t(a)];
        }
    }
    /// The fluid's cell of global coordinate c on axis a (wrapped on a periodic axis); may lie
    /// outside the fluid.
    int local(int c, int a) const { return wrapped(c, a) - off[a]; }
    int wrapped(int c, int a) const { return periodic[a] ? ((c % N[a]) + N[a]) % N[a] : c; }
};

// The cells internal_momentum can add for a body (φ > 0, inside the whole lattice), in the
// order it adds them (z, y, x ascending), in unwrapped global coordinates.
std::vector<std::array<int, 3>> enclosed_cells(const Body& b, const Place& place) {
    std::vector<std::array<int, 3>> out;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
        lo[a] = int(std::floor(b.x[a] - b.radius - 1)),
        hi[a] = int(std::ceil(b.x[a] + b.radius + 1));
    auto inside = [&](int c, int a) { return place.periodic[a] || (c >= 0 && c < place.N[a]); };
    for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y) {
            if (!inside(y, 1) || !inside(z, 2)) continue;
            for (int x = lo[0]; x <= hi[0]; ++x) {
                if (!inside(x, 0)) continue;
                const V3 r{x - b.x[0], y - b.x[1], z - b.x[2]};
                if (cell_solid_fraction(norm(r), b.radius) > 0) out.push_back({x, y, z});
            }
        }
    return out;
}

// Whether those cells lie on more than one block of the frame.
bool straddles(const std::vector<std::array<int, 3>>& cells, const Place& place,
               const BlockFrame& f) {
    int first[3] = {-1, -1, -1};
    for (const auto& c : cells)
        for (int a = 0; a < 3; ++a) {
            const int s = f.slab(a, place.wrapped(c[std::size_t(a)], a));
            if (first[a] < 0) first[a] = s;
            if (s != first[a]) return true;
        }
    return false;
}

// Per cell of enclosed_cells, φ (ρu) of the cell where it is a fluid cell of this fluid, else
// zero: 3 values a cell, the arithmetic of internal_momentum's.
template <class Real>
void enclosed_terms(const lbm::Fluid<Real>& fl, const Body& b, const Place& place,
                    const std::vector<std::array<int, 3>>& cells, double* out) {
    using namespace lbm::d3q19;
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    const Real* pop = fl.raw_populations().data();
    const auto body = fl.body_force();
    const std::span<const double> field = fl.force_field();
    const std::span<const double> momentum = fl.momentum_field();
    const bool has_field = !field.empty();
    for (std::size_t k = 0; k < cells.size(); ++k) {
        int c[3];
        bool mine = true;
        for (int a = 0; a < 3; ++a) {
            c[a] = place.local(cells[k][std::size_t(a)], a);
            mine = mine && c[a] >= 0 && c[a] < n[a];
        }
        for (int a = 0; a < 3; ++a) out[3 * k + std::size_t(a)] = 0;
        if (!mine || !fl.is_fluid(c[0], c[1], c[2])) continue;
        const std::int64_t idx = fl.grid().index(c[0], c[1], c[2]);
        const std::size_t lin = std::size_t(fl.grid().linear(c[0], c[1], c[2]));
        const V3 r{cells[k][0] - b.x[0], cells[k][1] - b.x[1], cells[k][2] - b.x[2]};
        const double phi = cell_solid_fraction(norm(r), b.radius);
        if (!momentum.empty()) {  // as internal_momentum
            for (int a = 0; a < 3; ++a)
                out[3 * k + std::size_t(a)] = phi * momentum[3 * lin + std::size_t(a)];
            continue;
        }
        double j[3] = {0, 0, 0};
        for (int q = 1; q < Q; ++q) {
            const double f = lbm::Fluid<Real>::value_of(pop[fl.slot(q, idx)], q);
            j[0] = std::fma(cx[q], f, j[0]), j[1] = std::fma(cy[q], f, j[1]),
            j[2] = std::fma(cz[q], f, j[2]);  // as internal_momentum
        }
        for (int a = 0; a < 3; ++a)
            out[3 * k + std::size_t(a)] =
                phi *
                (j[a] - 0.5 * (body[a] + (has_field ? field[3 * lin + std::size_t(a)] : 0.0)));
    }
}
}  // namespace

template <class Real>
void internal_momentum(const lbm::Fluid<Real>& fl, const Body& b, V3& linear, V3& angular,
                       const BlockFrame& frame) {
    using namespace lbm::d3q19;
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    const Place place(fl, frame);
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = int(std::floor(b.x[a] - b.radius - 1)), hi[a] = int(std::ceil(b.x[a] + b.radius + 1));
    // Post-collision populations: Σ cᵢ fᵢ = ρu + F/2 (Guo), so ρu = Σ cᵢ fᵢ − F/2, F the force of
    // the step just taken (body force + field). Or, when the fluid keeps it, the momentum field
    // the step's kernel wrote (j + F/2 of the velocity it collided with: the same in exact
    // arithmetic), 3 values a cell instead of 18 populations.
    const Real* pop = fl.raw_populations().data();
    const std::span<const double> momentum = fl.momentum_field();
    const double* const mom = momentum.empty() ? nullptr : momentum.data();
    const lbm::Grid& g = fl.grid();
    const auto body = fl.body_force();
    const std::span<const double> field = fl.force_field();
    // Summed in locals: the callers' outputs are neighbouring elements of one vector, and
    // threads adding into one cache line per cell took turns holding it.
    V3 sum_linear{0, 0, 0}, sum_angular{0, 0, 0};
    const bool any_solid = fl.fluid_cells() != g.interior_cells();
    // A global coordinate's cell on this fluid (clamped into it: prefetches only).
    auto wrap = [&](int c, int a) { return std::clamp(place.local(c, a), 0, n[a] - 1); };
    // Only cells with φ > 0, i.e. |x − x_c| < R + ½, contribute: per row the x range that can
    // hold them (a superset; φ is still tested per cell, in the same ascending order as a walk
    // of the whole box, so the sums are unchanged).
    const double reach2 = (b.radius + 0.5) * (b.radius + 0.5);
    auto row_range = [&](int y, int z, int& xa, int& xb) {
        const double dy = y - b.x[1], dz = z - b.x[2], h2 = reach2 - dy * dy - dz * dz;
        if (!(h2 > 0)) return false;
        const double h = std::sqrt(h2);
        xa = std::max(lo[0], int(std::floor(b.x[0] - h)) - 1),
        xb = std::min(hi[0], int(std::ceil(b.x[0] + h)) + 1);
        return xa <= xb;
    };
    // The loads are latency-bound (18 arrays, rows of ≈ 12 cells): the lines of the row after
    // next are requested while this row is summed.
    auto prefetch_row = [&](int y, int z) {
        int xa, xb;
        if (z > hi[2] || !row_range(y, z, xa, xb)) return;
        const int yw = wrap(y, 1), zw = wrap(z, 2);
        if (mom) {  // the row's 3 values a cell, a line (8 values) at a time
            const std::int64_t l0 = 3 * g.linear(wrap(xa, 0), yw, zw),
                               l1 = 3 * g.linear(wrap(xb, 0), yw, zw) + 2;
            for (std::int64_t l = l0; l <= l1 + 7; l += 8)
                __builtin_prefetch(mom + std::min(l, l1));
            return;
        }
        for (int x = xa; x <= xb + 7; x += 8) {
            const std::int64_t in = g.index(wrap(std::min(x, xb), 0), yw, zw);
            for (int q = 1; q < Q; ++q) __builtin_prefetch(pop + fl.slot(q, in));
        }
    };
    auto next_row = [&](int& y, int& z) {
        if (++y > hi[1]) y = lo[1], ++z;
    };
    // Each row is summed in segments of contiguous cells (split where a periodic x face wraps):
    // one population array at a time over the segment (unit stride, vector loads), then the
    // cells weighted in ascending x. Every cell's Σ_q runs over q in the same order as a
    // cell-by-cell walk and the cells are added in the same order, so the sums are bitwise
    // those of that walk.
    constexpr int kSeg = 64;
    alignas(64) double jx[kSeg], jy[kSeg], jz[kSeg];
    const bool has_field = !field.empty();
    int py = lo[1], pz = lo[2];
    for (int k = 0; k < 2; ++k) prefetch_row(py, pz), next_row(py, pz);
    for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y) {
            prefetch_row(py, pz), next_row(py, pz);
            int xa, xb;
            if (!row_range(y, z, xa, xb)) continue;
            const int yw = place.local(y, 1), zw = place.local(z, 2);
            if (yw < 0 || yw >= n[1] || zw < 0 || zw >= n[2]) continue;  // not this fluid's row
            for (int x0 = xa; x0 <= xb;) {
                const int c0 = place.local(x0, 0);
                if (c0 < 0 || c0 >= n[0]) {  // outside the box, or another block's cell
                    ++x0;
                    continue;
                }
                const int len = std::min({xb - x0 + 1, n[0] - c0, kSeg});
                const std::int64_t idx0 = g.index(c0, yw, zw), lin0 = g.linear(c0, yw, zw);
                if (mom) {
                    for (int k = 0; k < len; ++k) {
                        const V3 r{x0 + k - b.x[0], y - b.x[1], z - b.x[2]};
                        const double phi = cell_solid_fraction(norm(r), b.radius);
                        if (phi <= 0 || (any_solid && !fl.is_fluid(c0 + k, yw, zw))) continue;
                        const double* m = mom + 3 * (lin0 + k);
                        const V3 pm{phi * m[0], phi * m[1], phi * m[2]};
                        sum_linear += pm;
                        sum_angular += cross(r, pm);
                    }
                    x0 += len;
                    continue;
                }
                for (int k = 0; k < len; ++k) jx[k] = 0, jy[k] = 0, jz[k] = 0;
                for (int q = 1; q < Q; ++q) {
                    const Real* __restrict p = pop + fl.slot(q, idx0);
                    const double ex = cx[q], ey = cy[q], ez = cz[q];
#pragma omp simd
                    for (int k = 0; k < len; ++k) {
                        const double f = lbm::Fluid<Real>::value_of(p[k], q);
                        // fused explicitly (this file contracts nothing), as enclosed_terms
                        jx[k] = std::fma(ex, f, jx[k]), jy[k] = std::fma(ey, f, jy[k]),
                        jz[k] = std::fma(ez, f, jz[k]);
                    }
                }
                for (int k = 0; k < len; ++k) {
                    const V3 r{x0 + k - b.x[0], y - b.x[1], z - b.x[2]};
                    const double phi = cell_solid_fraction(norm(r), b.radius);
                    if (phi <= 0 || (any_solid && !fl.is_fluid(c0 + k, yw, zw))) continue;
                    const std::size_t lin = std::size_t(lin0 + k);
                    const double j[3] = {jx[k], jy[k], jz[k]};
                    V3 pm;
                    for (int a = 0; a < 3; ++a)
                        pm[a] =
                            phi *
                            (j[a] -
                             0.5 * (body[a] + (has_field ? field[3 * lin + std::size_t(a)] : 0.0)));
                    sum_linear += pm;
                    sum_angular += cross(r, pm);
                }
                x0 += len;
            }
        }
    linear = sum_linear, angular = sum_angular;
}

template <class Real>
void fill_solid_fraction(const lbm::Fluid<Real>& fl, std::span<const Body> bodies,
                         std::span<double> out, const BlockFrame& frame) {
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    const Place place(fl, frame);
    std::fill(out.begin(), out.end(), 0.0);
    for (const Body& b : bodies) {
        for (int z = int(std::floor(b.x[2] - b.radius - 1)); z <= int(std::ceil(b.x[2] + b.radius + 1)); ++z)
            for (int y = int(std::floor(b.x[1] - b.radius - 1)); y <= int(std::ceil(b.x[1] + b.radius + 1)); ++y)
                for (int x = int(std::floor(b.x[0] - b.radius - 1)); x <= int(std::ceil(b.x[0] + b.radius + 1)); ++x) {
                    const double phi = cell_solid_fraction(norm(V3{x - b.x[0], y - b.x[1], z - b.x[2]}), b.radius);
                    if (phi <= 0) continue;
                    int c[3] = {x, y, z};
                    bool inside = true;
                    for (int a = 0; a < 3; ++a) {
                        c[a] = place.local(c[a], a);
                        inside = inside && c[a] >= 0 && c[a] < n[a];
                    }
                    if (!inside) continue;
                    double& o = out[std::size_t(fl.grid().linear(c[0], c[1], c[2]))];
                    o = std::min(1.0, o + phi);
                }
    }
}

template <class Real>
void ResolvedCoupling::enclosed(const lbm::Fluid<Real>& fl, std::span<const Body> bodies,
                                std::vector<V3>& lin, std::vector<V3>& ang) const {
    lin.assign(bodies.size(), V3{0, 0, 0});
    ang.assign(bodies.size(), V3{0, 0, 0});
    const std::int64_t nb = std::int64_t(bodies.size());
    const BlockFrame& frame = forcing_.frame();
    // Largest first (the work of a body grows as R³), so that no large one is left to the end.
    std::vector<std::size_t> order(bodies.size());
    for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
    std::ranges::stable_sort(
        order, [&](std::size_t a, std::size_t b) { return bodies[a].radius > bodies[b].radius; });
#pragma omp parallel for schedule(dynamic)
    for (std::int64_t k = 0; k < nb; ++k) {
        const std::size_t b = order[std::size_t(k)];
        internal_momentum(fl, bodies[b], lin[b], ang[b], frame);
    }
    if (!frame.decomposed()) return;
    // On a block: a body whose cells lie in one block has its sums from that block (the others
    // give zero); a body straddling a cut gets each cell's term from the rank holding it, added
    // by every rank in internal_momentum's order. One exact sum over the blocks.
    const Place place(fl, frame);
    const std::size_t n = bodies.size();
    std::vector<std::vector<std::array<int, 3>>> cells(n);
    std::vector<std::size_t> at(n + 1, 0);
    for (std::size_t b = 0; b < n; ++b) {
        auto c = enclosed_cells(bodies[b], place);
        if (straddles(c, place, frame)) cells[b] = std::move(c);
        at[b + 1] = at[b] + (cells[b].empty() ? 6 : 3 * cells[b].size());
    }
    std::vector<double> flat(at[n], 0.0);
#pragma omp parallel for schedule(dynamic)
    for (std::int64_t bi = 0; bi < std::int64_t(n); ++bi) {
        const std::size_t b = std::size_t(bi);
        if (!cells[b].empty()) {
            enclosed_terms(fl, bodies[b], place, cells[b], flat.data() + at[b]);
            continue;
        }
        for (int a = 0; a < 3; ++a)
            flat[at[b] + std::size_t(a)] = lin[b][a], flat[at[b] + 3 + std::size_t(a)] = ang[b][a];
    }
    frame.complete(flat, std::vector<std::int64_t>(at.begin(), at.end()));
    for (std::size_t b = 0; b < n; ++b) {
        const double* t = flat.data() + at[b];
        if (cells[b].empty()) {
            lin[b] = {t[0], t[1], t[2]}, ang[b] = {t[3], t[4], t[5]};
            continue;
        }
        V3 L{0, 0, 0}, A{0, 0, 0};
        for (std::size_t k = 0; k < cells[b].size(); ++k) {
            const V3 pm{t[3 * k], t[3 * k + 1], t[3 * k + 2]};
            const V3 r{cells[b][k][0] - bodies[b].x[0], cells[b][k][1] - bodies[b].x[1],
                       cells[b][k][2] - bodies[b].x[2]};
            L += pm;
            A += cross(r, pm);
        }
        lin[b] = L, ang[b] = A;
    }
}

template <class Real>
void ResolvedCoupling::initialise(const lbm::Fluid<Real>& fl, std::span<const Body> bodies) {
    enclosed(fl, bodies, lin_prev_, ang_prev_);
}

template <class Real>
void ResolvedCoupling::after_fluid(const lbm::Fluid<Real>& fl, std::span<const Body> bodies, std::span<V3> force,
                                   std::span<V3> torque, bool internal) {
    if (lin_prev_.size() != bodies.size()) initialise(fl, bodies);
    const auto& F = forcing_.force_on_fluid();
    const auto& T = forcing_.torque_on_fluid();
    if (internal) enclosed(fl, bodies, lin_now_, ang_now_);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
        V3 f = b < F.size() ? -1.0 * F[b] : V3{0, 0, 0};
        V3 t = b < T.size() ? -1.0 * T[b] : V3{0, 0, 0};
        if (internal) {
            f += lin_now_[b] - lin_prev_[b];
            t += ang_now_[b] - ang_prev_[b];
            lin_prev_[b] = lin_now_[b], ang_prev_[b] = ang_now_[b];
        }
        force[b] = f, torque[b] = t;
    }
}

#define BRIDGELB_IBM_INST(R)                                                                    \
    template void internal_momentum<R>(const lbm::Fluid<R>&, const Body&, V3&, V3&,             \
                                       const BlockFrame&);                                      \
    template void fill_solid_fraction<R>(const lbm::Fluid<R>&, std::span<const Body>,           \
                                         std::span<double>, const BlockFrame&);                 \
    template void ResolvedCoupling::enclosed<R>(const lbm::Fluid<R>&, std::span<const Body>,    \
                                                std::vector<V3>&, std::vector<V3>&) const;      \
    template void ResolvedCoupling::initialise<R>(const lbm::Fluid<R>&, std::span<const Body>); \
    template void ResolvedCoupling::after_fluid<R>(const lbm::Fluid<R>&, std::span<const Body>, \
                                                   std::span<V3>, std::span<V3>, bool);
BRIDGELB_IBM_INST(double)
BRIDGELB_IBM_INST(float)
#undef BRIDGELB_IBM_INST

}  // namespace bridgelb::ibm
