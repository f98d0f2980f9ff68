#include "bridgelb/ibm/forcing.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "bridgelb/core/error.hpp"

namespace bridgelb::ibm {

MultiDirectForcing::MultiDirectForcing(ForcingParams p) : p_(p) {
    if (p_.sweeps < 1) throw InputError("ibm: forcing sweeps must be ≥ 1");
}

namespace {
// Grow-only resize: the buffers keep their largest size, so a step allocates nothing.
template <class T>
void grow(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
}
}  // namespace

void MultiDirectForcing::prepare(std::int64_t cells, int threads) {
    const std::size_t nb = shells_.size(), nm = body_first_[nb];
    const std::size_t ne = nm * std::size_t(stride_);
    for (auto* v : {&mx_, &mub_, &mf_, &dfm_}) v->resize(nm);
    mdv_.resize(nm), mrho_.resize(nm);
    if (frame_.decomposed()) straddles_.resize(nm), at_.resize(nm + 1);
    // Each entry's cell (phase 1) and then its slot (phase 4) share one 32-bit array: the entry
    // arrays are the forcing's memory traffic.
    if (cells > std::numeric_limits<int>::max() ||
        ne + 1 > std::size_t(std::numeric_limits<int>::max()))
        throw InputError("ibm: " + std::to_string(cells) + " lattice cells and " +
                         std::to_string(ne) +
                         " marker stencil entries; the immersed boundary indexes both with 32 "
                         "bits (at most 2^31 − 1 each): use a smaller lattice or fewer grains");
    m_w_.resize(ne), m_slot_.resize(ne);
    // Slot buffers: at most one slot per stencil entry, and one more: the dummy slot (ρ = 1,
    // u = 0, weight 0) that dropped entries point at.
    const std::size_t ms = ne + 1;  // + the dummy slot of dropped entries
    grow(cell_, ms), grow(crho_, ms), grow(cu_, ms), grow(cf_, ms), grow(fs_, ms), grow(plain_, ms),
        grow(cidx_, ms);
    bz_.resize(2 * nb);
    largest_first_.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) largest_first_[b] = b;
    std::ranges::stable_sort(largest_first_, [&](std::size_t a, std::size_t b) {
        return body_first_[a + 1] - body_first_[a] > body_first_[b + 1] - body_first_[b];
    });
    if (tbuf_.size() < std::size_t(threads)) tbuf_.resize(std::size_t(threads));
    // One mark count per thread, 64 bytes apart (no shared cache line).
    tstride_ = 8;
    tcount_.assign(std::size_t(threads) * tstride_, 0),
        slip_part_.assign(2 * std::size_t(threads), 0.0);
    if (std::int64_t(slot_of_.size()) != cells) slot_of_.assign(std::size_t(cells), -1);
    // The threads' own maps hold marks of earlier epochs only, unless the epoch restarts: then
    // they are cleared with mark_.
    if (threads > 1 && tmark_.size() < std::size_t(threads)) tmark_.resize(std::size_t(threads));
    bool restart = false;
    if (std::int64_t(mark_.size()) != cells)
        mark_.assign(std::size_t(cells), 0), epoch_ = 0, restart = true;
    if (++epoch_ == 0) std::ranges::fill(mark_, std::uint8_t(0)), epoch_ = 1, restart = true;
    for (auto& own : tmark_)
        if (restart || std::int64_t(own.size()) != cells) own.assign(std::size_t(cells), 0);
}

MultiDirectForcing::Gain MultiDirectForcing::gain() const {
    const std::size_t nm = mx_.size(), W3 = std::size_t(stride_);
    // S_c = Σ_m w_mc ΔV_m per stencil slot, then the row sums Σ_c w_mc S_c per marker. On a
    // block each slot is an own cell, whose S_c is whole; the rows are completed over the blocks
    // (a straddling marker's row has parts on several: a diagnosis, not bitwise one rank's).
    std::vector<double> sc(std::size_t(ns_) + 1, 0.0);
    for (std::size_t m = 0; m < nm; ++m)
        for (std::size_t k = m * W3; k < (m + 1) * W3; ++k) sc[std::size_t(m_slot_[k])] += m_w_[k] * mdv_[m];
    std::vector<double> rows(nm, 0.0);
    for (std::size_t m = 0; m < nm; ++m)
        for (std::size_t k = m * W3; k < (m + 1) * W3; ++k)
            rows[m] += m_w_[k] * sc[std::size_t(m_slot_[k])];
    if (frame_.decomposed()) {
        std::vector<std::int64_t> seg(body_first_.begin(), body_first_.end());
        frame_.complete(rows, seg);
    }
    Gain g;
    std::size_t b = 0;
    for (std::size_t m = 0; m < nm; ++m) {
        while (b + 1 < body_first_.size() && body_first_[b + 1] <= m) ++b;
        if (rows[m] > g.value) g.value = rows[m], g.body = int(b);
    }
    return g;
}

template <class Real>
void MultiDirectForcing::apply(lbm::Fluid<Real>& fl, std::span<const Body> bodies) {
    using namespace lbm;
    using namespace lbm::d3q19;
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    if (!fl.has_force_field()) fl.enable_force_field();
    // The field is zero outside the cells of the last call when the support declared in force
    // is still the one that call declared (nobody has taken write access since): then
    // clearing those cells (phase 0) leaves it zero outside this call's cells.
    const bool clean = fl.force_support_declared() &&
                       declared_on_ == static_cast<const void*>(&fl) &&
                       fl.force_support_version() == declared_version_;
    const std::span<double> field = fl.force_field();  // write access: dense until declared
    any_solid_ = fl.fluid_cells() != fl.grid().interior_cells();
    // Marker shells (rebuilt only when a radius changes) and the marker numbering.
    shells_.resize(bodies.size());
    body_first_.assign(bodies.size() + 1, 0);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
        if (shells_[b].dir.empty() ||
            std::abs(shells_[b].radius + p_.retraction - bodies[b].radius) > 1e-12)
            shells_[b] = sphere_markers(bodies[b].radius, p_.retraction, p_.spacing);
        body_first_[b + 1] = body_first_[b] + shells_[b].dir.size();
    }
    const int W = stencil_width(p_.kernel), W3 = W * W * W;
    stride_ = W3;
    const int nt = omp_get_max_threads();
    const Grid& g = fl.grid();
    const std::int64_t cells = g.interior_cells();
    prepare(cells, nt);
    std::swap(cell_, written_), std::swap(ns_, nw_);  // last call's cells are cleared below
    grow(cell_, written_.size());

    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    FaceType lo[3], hi[3];
    bool periodic[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = fl.face(Face(2 * a)).type, hi[a] = fl.face(Face(2 * a + 1)).type;
        periodic[a] = lo[a] == FaceType::periodic;
    }
    // The global lattice (a block's: cells N, periodic axes, this block's first cell blo);
    // stencils are placed there and wrapped on its periodic axes, then taken on this block.
    const bool dec = frame_.decomposed();
    if (dec && p_.measure_slip)
        throw InputError(
            "ibm: the marker slip is measured on one lattice only, not on a decomposed one (run "
            "the validation on one rank)");
    int N[3], blo[3];
    bool gper[3];
    for (int a = 0; a < 3; ++a) {
        const bool given = frame_.global[std::size_t(a)] > 0;
        N[a] = given ? frame_.global[std::size_t(a)] : n[a];
        gper[a] = given ? frame_.periodic[std::size_t(a)] : periodic[a];
        blo[a] = frame_.lo[std::size_t(a)];
    }
    const auto body = fl.body_force();
    const Real* pop = fl.raw_populations().data();  // f*_q(x) at fl.slot(q, grid.index(x, y, z))
    std::int64_t off[Q], loff[Q];  // the cell x − c_q: padded index, interior linear index
    for (int q = 0; q < Q; ++q)
        off[q] = g.offset(-cx[q], -cy[q], -cz[q]),
        loff[q] = -(cx[q] + std::int64_t(n[0]) * (cy[q] + std::int64_t(n[1]) * cz[q]));
    const std::uint8_t* flags = fl.flags().data();
    const bool any_solid = any_solid_, slip = p_.measure_slip;
    const std::uint8_t epoch = epoch_;
    const std::int64_t nb = std::int64_t(bodies.size()), nm = std::int64_t(mx_.size()), nw = nw_;
    const int sweeps = p_.sweeps;
    if (slip)
        slip_.rms.assign(std::size_t(sweeps) + 1, 0.0), slip_.max = slip_.rms;
    else
        slip_.rms.clear(), slip_.max.clear();
    body_force_.resize(bodies.size()), body_torque_.resize(bodies.size());
    clock::time_point t1, t2, t3;

    // Σ w u over a stencil, fused multiply-adds in the stencil's order: written out, so that
    // a straddling marker completed on a block (from the entries' weights and velocities) gets
    // the bits one lattice gets, whatever the compiler would contract.
    auto interpolate = [&](std::int64_t m) {
        V3 u{0, 0, 0};
        const std::size_t k0 = std::size_t(m * W3);
        for (std::size_t k = k0; k < k0 + std::size_t(W3); ++k) {
            const double w = m_w_[k];
            const V3& c = cu_[std::size_t(m_slot_[k])];
            for (int a = 0; a < 3; ++a) u[a] = std::fma(w, c[a], u[a]);
        }
        return u;
    };
    auto force_marker = [&](std::int64_t m, const V3& u) {  // one sweep's marker force
        const V3 df = (2.0 * mrho_[std::size_t(m)]) * (mub_[std::size_t(m)] - u);
        mf_[std::size_t(m)] += df;
        dfm_[std::size_t(m)] = mdv_[std::size_t(m)] * df;
    };
    auto update_marker = [&](std::int64_t m) { force_marker(m, interpolate(m)); };
    // Slip after `at` sweeps; called by every thread of the team after a barrier. Per-thread
    // partial sums, combined in thread order.
    auto measure = [&](int at, int T, int t) {
        double a2 = 0, amax = 0;
#pragma omp for schedule(static) nowait
        for (std::int64_t m = 0; m < nm; ++m) {
            const double e = norm(interpolate(m) - mub_[std::size_t(m)]);
            a2 += e * e, amax = std::max(amax, e);
        }
        slip_part_[2 * std::size_t(t)] = a2, slip_part_[2 * std::size_t(t) + 1] = amax;
#pragma omp barrier
#pragma omp single nowait
        {
            double s2 = 0, smax = 0;
            for (int k = 0; k < T; ++k)
                s2 += slip_part_[2 * std::size_t(k)],
                    smax = std::max(smax, slip_part_[2 * std::size_t(k) + 1]);
            slip_.rms[std::size_t(at)] = nm ? std::sqrt(s2 / double(nm)) : 0.0,
            slip_.max[std::size_t(at)] = smax;
        }
    };

    // One parallel region: under a loaded machine every fork/join or barrier waits for a
    // descheduled partner, so the phases below share the region and synchronise only where a
    // phase reads what another thread wrote (6 barriers for 2 sweeps).
#pragma omp parallel num_threads(nt)
    {
        const int T = omp_get_num_threads(), t = omp_get_thread_num();
        // Thread k numbers the cells [k·chunk, (k+1)·chunk) of the map; tcount_[k·stride]: the
        // marks in block k.
        const std::int64_t chunk = (cells + T - 1) / T;
        // 0. Clear the field where the last call wrote (nothing below reads or writes it
        //    before the final phase, which is several barriers away).
#pragma omp for schedule(static) nowait
        for (std::int64_t k = 0; k < nw; ++k)
            for (int a = 0; a < 3; ++a) field[std::size_t(3 * written_[std::size_t(k)] + a)] = 0.0;

        // 1. Per body, per marker: position, rigid-body velocity, its W³ stencil cells and
        //    normalised weights (a dropped cell — outside, wall ghost, solid — keeps weight
        //    0 and cell −1), and a mark on each cell used, in this thread's own map: one
        //    shared map made the threads take turns holding its lines (a line is 64 cells of
        //    a row, and grains in contact share rows), 0.25 of the phase at 2 threads.
        std::uint8_t* const own_mark = T > 1 ? tmark_[std::size_t(t)].data() : mark_.data();
        std::int64_t mark_lo = cells, mark_hi = -1;  // the range of this thread's marks
        //    The bodies are taken largest first, so that no large one is left to the end.
#pragma omp for schedule(dynamic) nowait
        for (std::int64_t oi = 0; oi < nb; ++oi) {
            const std::int64_t bi = std::int64_t(largest_first_[std::size_t(oi)]);
            const Body& B = bodies[std::size_t(bi)];
            const MarkerShell& sh = shells_[std::size_t(bi)];
            std::size_t m = body_first_[std::size_t(bi)];
            int zlo = 1 << 30, zhi = -(1 << 30);  // unwrapped z range of the body's stencils
            for (const V3& d : sh.dir) {
                const V3 r = sh.radius * d, X = B.x + r;
                mx_[m] = X, mub_[m] = B.v + cross(B.w, r), mdv_[m] = sh.volume,
                mf_[m] = V3{0, 0, 0};
                int c0[3][4];
                double phi[3][4];
                bool ok[3][4];
                bool straddles = false;  // on a block: the stencil's cells lie on several blocks
                for (int a = 0; a < 3; ++a) {
                    const int s0 = stencil_start(p_.kernel, X[a]);
                    if (a == 2) zlo = std::min(zlo, s0), zhi = std::max(zhi, s0 + W - 1);
                    int slab0 = -1;
                    for (int k = 0; k < W; ++k) {
                        int c = s0 + k;
                        phi[a][k] = delta1d(p_.kernel, X[a] - c);
                        if (gper[a]) c = ((c % N[a]) + N[a]) % N[a];
                        const bool used = c >= 0 && c < N[a] && phi[a][k] > 0;
                        if (dec && used) {
                            const int sl = frame_.slab(a, c);
                            straddles = straddles || (slab0 >= 0 && sl != slab0);
                            slab0 = sl;
                        }
                        c -= blo[a];  // on this block's cells (a block: others are elsewhere)
                        ok[a][k] = used && c >= 0 && c < n[a];
                        c0[a][k] = c;
                    }
                }
                const std::size_t first = m * std::size_t(W3);
                double wsum = 0;
                int e = 0;
                for (int kz = 0; kz < W; ++kz)
                    for (int ky = 0; ky < W; ++ky) {
                        // Grid::linear by parts: the row's start once, x added per entry.
                        const std::int64_t row =
                            (std::int64_t(c0[2][kz]) * n[1] + c0[1][ky]) * n[0];
                        for (int kx = 0; kx < W; ++kx, ++e) {
                            std::int64_t lin = -1;
                            double w = 0;
                            if (ok[0][kx] && ok[1][ky] && ok[2][kz] &&
                                (!any_solid ||
                                 flags[std::size_t(row + c0[0][kx])] == lbm::kFluid)) {
                                lin = row + c0[0][kx];
                                w = phi[0][kx] * phi[1][ky] * phi[2][kz];
                                own_mark[std::size_t(lin)] = epoch;
                                mark_lo = std::min(mark_lo, lin), mark_hi = std::max(mark_hi, lin);
                            }
                            m_slot_[first + std::size_t(e)] = int(lin),
                                            m_w_[first + std::size_t(e)] = w;
                            wsum += w;
                        }
                    }
                if (dec) straddles_[m] = straddles;
                // A straddling marker's weights: normalised once their total is complete.
                if (wsum > 0 && !straddles)
                    for (int k = 0; k < W3; ++k) m_w_[first + std::size_t(k)] /= wsum;
                ++m;
            }
            bz_[2 * std::size_t(bi)] = zlo, bz_[2 * std::size_t(bi) + 1] = zhi;
        }
        tbuf_[std::size_t(t)].mark_lo = mark_lo, tbuf_[std::size_t(t)].mark_hi = mark_hi;
#pragma omp barrier
#pragma omp master
        t1 = clock::now();

        // 2. Number the marked cells in ascending linear index (the predictor then walks the
        //    population arrays in memory order): each thread counts the marks of its block of
        //    the map (8 at a time), then numbers them after those of the blocks before it.
        //    First the threads' maps are merged into mark_ on this block of it, where any
        //    thread marked (elsewhere mark_ holds earlier epochs only).
        constexpr std::uint64_t kOnes = 0x0101010101010101ull;
        const std::int64_t clo = std::min(cells, t * chunk), chi = std::min(cells, clo + chunk);
        if (T > 1) {
            std::int64_t lo = cells, hi = -1;
            for (int k = 0; k < T; ++k)
                lo = std::min(lo, tbuf_[std::size_t(k)].mark_lo),
                hi = std::max(hi, tbuf_[std::size_t(k)].mark_hi);
            lo = std::max(lo, clo), hi = std::min(hi + 1, chi);
            std::uint8_t* const merged = mark_.data();
            const std::uint8_t* const first = tmark_[0].data();
            for (std::int64_t i = lo; i < hi; ++i)
                merged[i] = first[i] == epoch ? epoch : std::uint8_t(0);
            for (int k = 1; k < T; ++k) {
                const std::uint8_t* const other = tmark_[std::size_t(k)].data();
                for (std::int64_t i = lo; i < hi; ++i)
                    merged[i] = other[i] == epoch ? epoch : merged[i];
            }
        }
        {
            std::int64_t c = 0, i = clo;
            for (; i < chi && (i & 7); ++i) c += mark_[std::size_t(i)] == epoch;
            constexpr std::uint64_t kLow7 = 0x7f7f7f7f7f7f7f7full;
            for (; i + 8 <= chi; i += 8) {
                std::uint64_t v;
                std::memcpy(&v, mark_.data() + i, 8);
                v ^= kOnes * epoch;  // a zero byte: a mark of this call
                // high bit of each byte set where the byte is not zero (exact, no borrow)
                const std::uint64_t nonzero = (((v & kLow7) + kLow7) | v) & ~kLow7;
                c += 8 - std::popcount(nonzero);
            }
            for (; i < chi; ++i) c += mark_[std::size_t(i)] == epoch;
            tcount_[std::size_t(t) * tstride_] = c;
        }
#pragma omp barrier
        std::int64_t slo = 0, shi = 0, total = 0;
        for (int k = 0; k < T; ++k) {
            const std::int64_t c = tcount_[std::size_t(k) * tstride_];
            if (k == t) slo = total, shi = total + c;
            total += c;
        }
        {
#pragma omp master
            {
                ns_ = total;
                crho_[std::size_t(total)] = 1.0,
                cu_[std::size_t(total)] = V3{0, 0, 0};  // dummy slot
            }
            // The block's cells row by row (x, y, z carried along: no division per cell); the
            // cells with fluid all round gathered into runs of consecutive padded indices.
            constexpr std::int64_t kBlock = 256;
            std::vector<std::int64_t>& runs = tbuf_[std::size_t(t)].run;  // (first slot, length)
            runs.clear();
            std::int64_t at = slo;
            {
                const std::int64_t plane = std::int64_t(n[0]) * n[1];
                int x0 = int(clo % n[0]), y = int((clo / n[0]) % n[1]), z = int(clo / plane);
                for (std::int64_t r0 = clo; r0 < chi;) {
                    const std::int64_t r1 = std::min(chi, r0 + (n[0] - x0));
                    const std::int64_t row_idx = g.index(0, y, z);
                    const bool row_inner = y > 0 && y < n[1] - 1 && z > 0 && z < n[2] - 1;
                    for (std::int64_t i = r0; i < r1; ++i) {
                        // Most of the box is unmarked: 8 marks at a time until one is this call's.
                        while (i + 8 <= r1) {
                            std::uint64_t v;
                            std::memcpy(&v, mark_.data() + i, 8);
                            v ^= kOnes * epoch;  // a zero byte: a mark of this call
                            if ((v - kOnes) & ~v & (kOnes << 7)) break;
                            i += 8;
                        }
                        if (i >= r1) break;
                        if (mark_[std::size_t(i)] != epoch) continue;
                        const int x = x0 + int(i - r0);
                        slot_of_[std::size_t(i)] = int(at);
                        cell_[std::size_t(at)] = i;
                        const std::int64_t idx = row_idx + x;
                        cidx_[std::size_t(at)] = idx;
                        bool plain = row_inner && x > 0 && x < n[0] - 1;
                        for (int q = 1; any_solid && plain && q < Q; ++q)
                            plain = flags[std::size_t(i + loff[q])] == lbm::kFluid;
                        plain_[std::size_t(at)] = plain;
                        crho_[std::size_t(at)] = 0, cu_[std::size_t(at)] = V3{0, 0, 0},
                        cf_[std::size_t(at)] = V3{0, 0, 0};
                        if (plain) {
                            const std::size_t nr = runs.size();
                            if (nr && runs[nr - 2] + runs[nr - 1] == at && runs[nr - 1] < kBlock &&
                                cidx_[std::size_t(at - 1)] + 1 == idx)
                                ++runs[nr - 1];
                            else
                                runs.push_back(at), runs.push_back(1);
                        }
                        ++at;
                    }
                    r0 = r1, x0 = 0;
                    if (++y == n[1]) y = 0, ++z;
                }
            }
            // 3. Predictor on this thread's own slots (no barrier: nobody else touches them).
            //    Cells with fluid all round: groups of runs of about kBlock cells; within a
            //    group one population array at a time, each run a unit-stride (vector) loop,
            //    the group's moments in L1. The loads are latency-bound: each pass prefetches its
            //    array for the next group, a whole group (19 passes) ahead of use. Each cell sums
            //    q in ascending order from 0, as before, so the moments are bitwise the same.
            {
                alignas(64) double lr[kBlock], ljx[kBlock], ljy[kBlock], ljz[kBlock];
                const std::size_t nr = runs.size();
                auto group_end = [&](std::size_t g0) {
                    std::int64_t cnt = 0;
                    std::size_t g1 = g0;
                    while (g1 < nr && cnt + runs[g1 + 1] <= kBlock) cnt += runs[g1 + 1], g1 += 2;
                    return g1;
                };
                std::size_t g0 = 0, g1 = group_end(0);
                while (g0 < nr) {
                    const std::size_t g2 = group_end(g1);
                    std::int64_t cnt = 0;
                    for (std::size_t r = g0; r < g1; r += 2) cnt += runs[r + 1];
                    for (std::int64_t k = 0; k < cnt; ++k)
                        lr[k] = 0, ljx[k] = 0, ljy[k] = 0, ljz[k] = 0;
                    for (int q = 0; q < Q; ++q) {
                        const Real* pq =
                            pop + fl.slot(q, 0) + off[q];  // slot(q, i) = slot(q, 0) + i
                        for (std::size_t r = g1; r < g2; r += 2) {
                            const Real* p = pq + cidx_[std::size_t(runs[r])];
                            for (std::int64_t k = 0; k < runs[r + 1]; k += 8)
                                __builtin_prefetch(p + k);
                            __builtin_prefetch(p + runs[r + 1] - 1);
                        }
                        const double ex = cx[q], ey = cy[q], ez = cz[q];
                        std::int64_t l = 0;
                        for (std::size_t r = g0; r < g1; r += 2) {
                            const Real* __restrict p = pq + cidx_[std::size_t(runs[r])];
                            const std::int64_t len = runs[r + 1];
#pragma omp simd
                            for (std::int64_t k = 0; k < len; ++k) {
                                const double f = lbm::Fluid<Real>::value_of(p[k], q);
                                lr[l + k] += f;
                                ljx[l + k] += ex * f, ljy[l + k] += ey * f, ljz[l + k] += ez * f;
                            }
                            l += len;
                        }
                    }
                    std::int64_t l = 0;
                    for (std::size_t r = g0; r < g1; r += 2)
                        for (std::int64_t k = 0; k < runs[r + 1]; ++k, ++l) {
                            const std::size_t sl = std::size_t(runs[r] + k);
                            crho_[sl] = lr[l], cu_[sl] = V3{ljx[l], ljy[l], ljz[l]};
                        }
                    g0 = g1, g1 = g2;
                }
            }
            //    The rest through the boundary rules: periodic wrap, halfway bounce-back at walls
            //    and solid cells, zero-gradient at open faces. First the place of each of the 19
            //    populations (flag look-ups only), then the loads, prefetched a few cells ahead
            //    (these cells are scattered over the box faces and solid surfaces).
            std::vector<std::int64_t>& src = tbuf_[std::size_t(t)].src;
            std::vector<std::int64_t>& nps = tbuf_[std::size_t(t)].slot;
            src.clear(), nps.clear();  // capacity kept: no allocation once grown
            for (std::int64_t s = slo; s < shi; ++s) {
                if (plain_[std::size_t(s)]) continue;
                nps.push_back(s);
                const std::int64_t idx = cidx_[std::size_t(s)], lin = cell_[std::size_t(s)];
                const int x = int(lin % n[0]), y = int((lin / n[0]) % n[1]),
                          z = int(lin / (std::int64_t(n[0]) * n[1]));
                for (int q = 0; q < Q; ++q) {
                    const int u[3] = {x - cx[q], y - cy[q], z - cz[q]};
                    int c[3] = {u[0], u[1], u[2]};
                    bool wall = false, open = false, across = false;
                    for (int a = 0; a < 3; ++a) {
                        if (c[a] >= 0 && c[a] < n[a]) continue;
                        const FaceType ft = c[a] < 0 ? lo[a] : hi[a];
                        if (ft == FaceType::periodic)
                            c[a] = (c[a] + n[a]) % n[a];
                        else if (ft == FaceType::wall)
                            wall = true;
                        else if (ft == FaceType::halo)
                            across = true;
                        else
                            open = true;
                    }
                    if (across && !wall && !open) {
                        // A neighbouring block's cell: its f*_q is in the ghost slot at the
                        // unwrapped place (the halo exchange before apply() filled it), unless
                        // that cell is solid (lbm::Fluid::halo_flags, at the wrapped place).
                        if (fl.halo_flags()[std::size_t(g.index(c[0], c[1], c[2]))] != lbm::kFluid)
                            src.push_back(fl.slot(opp[q], idx));
                        else
                            src.push_back(fl.slot(q, g.index(u[0], u[1], u[2])));
                    } else if (wall || (!open && any_solid && !fl.is_fluid(c[0], c[1], c[2])))
                        src.push_back(fl.slot(opp[q], idx));  // halfway bounce-back (resting wall)
                    else if (open)
                        src.push_back(fl.slot(q, idx));  // open face: zero-gradient estimate
                    else
                        src.push_back(fl.slot(q, g.index(c[0], c[1], c[2])));
                }
            }
            constexpr std::size_t kAhead = 4;
            for (std::size_t k = 0; k < nps.size(); ++k) {
                if (k + kAhead < nps.size())
                    for (int q = 0; q < Q; ++q)
                        __builtin_prefetch(pop + src[(k + kAhead) * Q + std::size_t(q)]);
                const std::size_t s = std::size_t(nps[k]);
                double rho = crho_[s], j[3] = {cu_[s][0], cu_[s][1], cu_[s][2]};
                for (int q = 0; q < Q; ++q) {
                    const double f =
                        lbm::Fluid<Real>::value_of(pop[src[k * Q + std::size_t(q)]], q);
                    rho += f;
                    j[0] += cx[q] * f, j[1] += cy[q] * f, j[2] += cz[q] * f;
                }
                crho_[s] = rho, cu_[s] = V3{j[0], j[1], j[2]};
            }
            for (std::int64_t s = slo; s < shi; ++s) {
                const double rho = crho_[std::size_t(s)];
                for (int a = 0; a < 3; ++a)
                    cu_[std::size_t(s)][a] = (cu_[std::size_t(s)][a] + 0.5 * body[a]) / rho;
            }
        }
#pragma omp barrier
#pragma omp master
        t2 = clock::now();

        // On a block: where each marker's terms go, then the straddling markers' raw weights
        //    completed over the blocks (each entry from the rank holding its cell) and
        //    normalised by their total, added in the stencil's order as one lattice adds it.
        if (dec) {
#pragma omp master
            {
                at_[0] = 0;
                for (std::int64_t m = 0; m < nm; ++m)
                    at_[std::size_t(m) + 1] =
                        at_[std::size_t(m)] + (straddles_[std::size_t(m)] ? W3 : 1);
                grow(exact_, 3 * std::size_t(at_[std::size_t(nm)]));
                grow(whole_w_, std::size_t(at_[std::size_t(nm)]));
                // each body's segment of the completed arrays (one and three values a term)
                seg1_.resize(std::size_t(nb) + 1), seg3_.resize(std::size_t(nb) + 1);
                for (std::int64_t b = 0; b <= nb; ++b)
                    seg1_[std::size_t(b)] = at_[body_first_[std::size_t(b)]],
                    seg3_[std::size_t(b)] = 3 * seg1_[std::size_t(b)];
            }
#pragma omp barrier
            double* ex = exact_.data();
#pragma omp for schedule(static)
            for (std::int64_t m = 0; m < nm; ++m) {
                const std::int64_t a = at_[std::size_t(m)];
                if (!straddles_[std::size_t(m)]) {
                    ex[a] = 0;
                    continue;
                }
                for (int k = 0; k < W3; ++k) ex[a + k] = m_w_[std::size_t(m * W3 + k)];
            }
#pragma omp master
            frame_.complete(std::span<double>(ex, std::size_t(at_[std::size_t(nm)])), seg1_);
#pragma omp barrier
            // every entry's normalised weight kept (whole_w_: the completions below need them
            // all), this block's entries normalised in place
#pragma omp for schedule(static)
            for (std::int64_t m = 0; m < nm; ++m) {
                if (!straddles_[std::size_t(m)]) continue;
                const std::int64_t a = at_[std::size_t(m)];
                double wsum = 0;
                for (int k = 0; k < W3; ++k) wsum += ex[a + k];
                for (int k = 0; k < W3; ++k) {
                    double& w = m_w_[std::size_t(m * W3 + k)];
                    if (wsum > 0) w /= wsum;
                    whole_w_[std::size_t(a + k)] = wsum > 0 ? ex[a + k] / wsum : ex[a + k];
                }
            }
        }

        // 4. Per marker (static blocks): slot of each stencil entry (dropped: the dummy slot),
        //    ρ at the marker and, when the slip is not measured, the first sweep's marker force.
        //    On a block: this block's terms of ρ (a straddling marker's per entry), completed
        //    below.
#pragma omp for schedule(static)
        for (std::int64_t m = 0; m < nm; ++m) {
            const std::size_t k0 = std::size_t(m * W3);
            const bool per_entry = dec && straddles_[std::size_t(m)];
            double* term = dec ? exact_.data() + at_[std::size_t(m)] : nullptr;
            double r = 0;
            for (std::size_t k = k0; k < k0 + std::size_t(W3); ++k) {
                const int lin = m_slot_[k];  // phase 1's cell, replaced by its slot
                const int sl = lin >= 0 ? slot_of_[std::size_t(lin)] : int(total);
                m_slot_[k] = sl;
                r = std::fma(m_w_[k], crho_[std::size_t(sl)], r);  // as interpolate()
                if (per_entry) term[k - k0] = lin >= 0 ? crho_[std::size_t(sl)] : 0.0;
            }
            if (dec) {
                if (!per_entry) term[0] = r;
                continue;
            }
            mrho_[std::size_t(m)] = r > 0 ? r : 1.0;
            if (!slip) update_marker(m);
        }
        if (dec) {
#pragma omp master
            frame_.complete(std::span<double>(exact_.data(), std::size_t(at_[std::size_t(nm)])),
                            seg1_);
#pragma omp barrier
#pragma omp for schedule(static)
            for (std::int64_t m = 0; m < nm; ++m) {
                const std::int64_t a = at_[std::size_t(m)];
                const double* term = exact_.data() + a;
                double r = term[0];
                if (straddles_[std::size_t(m)]) {  // each entry's ρ from its rank (0: dropped)
                    r = 0;
                    for (int k = 0; k < W3; ++k)
                        r = std::fma(whole_w_[std::size_t(a + k)], term[k], r);
                }
                mrho_[std::size_t(m)] = r > 0 ? r : 1.0;
            }
        }
#pragma omp master
        t3 = clock::now();

        // The spread, onto this thread's own slots: every body whose stencils reach the planes
        //    of those slots, markers ascending, so each cell sums its markers in ascending order
        //    whatever the thread count (race-free, no transpose). f(x) = Σ ΔF_m ΔV_m δ,
        //    u* += f/(2ρ*), and after the last sweep the cell's total force into the field.
        const std::int64_t plane = std::int64_t(n[0]) * n[1];
        const int pz_lo = int(clo / plane), pz_hi = chi > clo ? int((chi - 1) / plane) : -1;
        auto reaches = [&](std::int64_t b) {
            for (int z = bz_[2 * std::size_t(b)]; z <= bz_[2 * std::size_t(b) + 1]; ++z) {
                const int zw = (gper[2] ? ((z % N[2]) + N[2]) % N[2] : z) - blo[2];
                if (zw >= pz_lo && zw <= pz_hi) return true;
            }
            return false;
        };
        const auto own = std::uint64_t(shi - slo);
        auto spread = [&](bool last) {
            for (std::int64_t sl = slo; sl < shi; ++sl) fs_[std::size_t(sl)] = V3{0, 0, 0};
            for (std::int64_t b = 0; b < nb; ++b) {
                if (own == 0 || !reaches(b)) continue;
                for (std::size_t m = body_first_[std::size_t(b)];
                     m < body_first_[std::size_t(b) + 1]; ++m) {
                    const V3 d = dfm_[m];
                    for (std::size_t k = m * std::size_t(W3); k < (m + 1) * std::size_t(W3); ++k) {
                        const std::int64_t sl = m_slot_[k];
                        if (std::uint64_t(sl - slo) < own) fs_[std::size_t(sl)] += m_w_[k] * d;
                    }
                }
            }
            for (std::int64_t sl = slo; sl < shi; ++sl) {
                const V3 f = fs_[std::size_t(sl)];
                cf_[std::size_t(sl)] += f;
                cu_[std::size_t(sl)] += (0.5 / crho_[std::size_t(sl)]) * f;
                if (last)  // (its clear was phase 0)
                    for (int a = 0; a < 3; ++a)
                        field[std::size_t(3 * cell_[std::size_t(sl)] + a)] +=
                            cf_[std::size_t(sl)][a];
            }
        };

        // 5. Sweeps: marker forces (the first already done in 4 unless the slip is measured),
        //    then the spread.
        for (int sweep = 0; sweep < sweeps; ++sweep) {
            if (slip) measure(sweep, T, t);
            if (dec) {  // the interpolated velocities completed over the blocks, as ρ above
                double* ex = exact_.data();
#pragma omp for schedule(static)
                for (std::int64_t m = 0; m < nm; ++m) {
                    double* term = ex + 3 * at_[std::size_t(m)];
                    if (!straddles_[std::size_t(m)]) {
                        const V3 u = interpolate(m);
                        for (int a = 0; a < 3; ++a) term[a] = u[a];
                        continue;
                    }
                    const std::size_t k0 = std::size_t(m * W3);
                    for (int k = 0; k < W3; ++k) {  // this block's entries' velocities
                        const bool mine = m_slot_[k0 + std::size_t(k)] != int(total);
                        const V3& c = cu_[std::size_t(m_slot_[k0 + std::size_t(k)])];
                        for (int a = 0; a < 3; ++a) term[3 * k + a] = mine ? c[a] : 0.0;
                    }
                }
#pragma omp master
                frame_.complete(std::span<double>(ex, 3 * std::size_t(at_[std::size_t(nm)])),
                                seg3_);
#pragma omp barrier
#pragma omp for schedule(static)
                for (std::int64_t m = 0; m < nm; ++m) {
                    const std::int64_t at = at_[std::size_t(m)];
                    const double* term = ex + 3 * at;
                    V3 u{term[0], term[1], term[2]};
                    if (straddles_[std::size_t(m)]) {  // as interpolate(), over every entry
                        u = V3{0, 0, 0};
                        for (int k = 0; k < W3; ++k) {
                            const double w = whole_w_[std::size_t(at + k)];
                            for (int a = 0; a < 3; ++a) u[a] = std::fma(w, term[3 * k + a], u[a]);
                        }
                    }
                    force_marker(m, u);
                }
            } else if (sweep > 0 || slip) {
#pragma omp for schedule(static)
                for (std::int64_t m = 0; m < nm; ++m) update_marker(m);
            }
            const bool last = sweep + 1 == sweeps;
            spread(last);
            if (!last || slip) {
#pragma omp barrier
            }
        }
        if (slip) measure(sweeps, T, t);
        // 6. Per-body sums (mf_ is final since the barrier after the last marker update);
        //    markers of a body are contiguous, one thread per body, fixed order.
#pragma omp for schedule(dynamic) nowait
        for (std::int64_t b = 0; b < nb; ++b) {
            V3 F{0, 0, 0}, Tq{0, 0, 0};
            for (std::size_t m = body_first_[std::size_t(b)]; m < body_first_[std::size_t(b) + 1];
                 ++m) {
                const V3 fm = mdv_[m] * mf_[m];
                F += fm;
                Tq += cross(mx_[m] - bodies[std::size_t(b)].x, fm);
            }
            body_force_[std::size_t(b)] = F, body_torque_[std::size_t(b)] = Tq;
        }
    }
    // 7. Declare the support, this call's cells, so the fluid kernel reads the field only in
    //    their 8-cell blocks. Unless the field was known clean (first call, restart, another
    //    writer), one pass over it checks that it is zero outside those cells first; where it
    //    is not, the fluid stays dense.
    bool zero_outside = clean;
    if (!clean) {
        std::int64_t foreign = 0;
#pragma omp parallel for schedule(static) reduction(+ : foreign)
        for (std::int64_t l = 0; l < cells; ++l)
            foreign += mark_[std::size_t(l)] != epoch &&
                       (field[std::size_t(3 * l)] != 0.0 || field[std::size_t(3 * l + 1)] != 0.0 ||
                        field[std::size_t(3 * l + 2)] != 0.0);
        zero_outside = foreign == 0;
    }
    if (zero_outside) {
        fl.declare_force_support(std::span<const std::int64_t>(cidx_.data(), std::size_t(ns_)));
        declared_on_ = &fl, declared_version_ = fl.force_support_version();
    } else {
        declared_on_ = nullptr;
    }
    const auto t4 = clock::now();
    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    timings_.stencil += sec(t0, t1), timings_.predict += sec(t1, t2),
        timings_.markers += sec(t2, t3);
    timings_.sweeps += sec(t3, t4), ++timings_.calls;
}

template void MultiDirectForcing::apply<double>(lbm::Fluid<double>&, std::span<const Body>);
template void MultiDirectForcing::apply<float>(lbm::Fluid<float>&, std::span<const Body>);

}  // namespace bridgelb::ibm
