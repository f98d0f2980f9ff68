#include "bridgelb/ibm/coupling.hpp"

#include <algorithm>
#include <cmath>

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
    int local(int c, int a) const {
        if (periodic[a]) c = ((c % N[a]) + N[a]) % N[a];
        return c - off[a];
    }
};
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
    // the step just taken (body force + field).
    const Real* pop = fl.raw_populations().data();
    const lbm::Grid& g = fl.grid();
    const auto body = fl.body_force();
    const std::span<const double> field = fl.force_field();
    linear = {0, 0, 0}, angular = {0, 0, 0};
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
                for (int k = 0; k < len; ++k) jx[k] = 0, jy[k] = 0, jz[k] = 0;
                for (int q = 1; q < Q; ++q) {
                    const Real* __restrict p = pop + fl.slot(q, idx0);
                    const double ex = cx[q], ey = cy[q], ez = cz[q];
#pragma omp simd
                    for (int k = 0; k < len; ++k) {
                        const double f = lbm::Fluid<Real>::value_of(p[k], q);
                        jx[k] += ex * f, jy[k] += ey * f, jz[k] += ez * f;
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
                    linear += pm;
                    angular += cross(r, pm);
                }
                x0 += len;
            }
        }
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
#pragma omp parallel for schedule(dynamic)
    for (std::int64_t b = 0; b < nb; ++b)
        internal_momentum(fl, bodies[std::size_t(b)], lin[std::size_t(b)], ang[std::size_t(b)],
                          frame);
    if (!frame.decomposed()) return;
    // On a block: each block's part of every body, completed over the blocks.
    std::vector<double> flat(6 * bodies.size());
    for (std::size_t b = 0; b < bodies.size(); ++b)
        for (int a = 0; a < 3; ++a) flat[6 * b + a] = lin[b][a], flat[6 * b + 3 + a] = ang[b][a];
    frame.sum(flat);
    for (std::size_t b = 0; b < bodies.size(); ++b)
        for (int a = 0; a < 3; ++a) lin[b][a] = flat[6 * b + a], ang[b][a] = flat[6 * b + 3 + a];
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
