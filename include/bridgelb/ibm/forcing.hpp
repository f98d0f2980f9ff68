#pragma once
// Multi-direct forcing of the immersed boundary (Wang, Fan & Luo 2008, Int. J. Multiphase Flow
// 34:283; Breugem 2012, J. Comput. Phys. 231:4469, §2.2; after Uhlmann 2005, J. Comput. Phys.
// 209:448), written for the Guo-forced lattice Boltzmann fluid (Guo, Zheng & Shi 2002).
//
// One call of apply(), before the fluid step n+1:
//  1. predictor: at every cell of the markers' stencils, the exact pre-collision moments of the
//     coming step, ρ* = Σᵢ fᵢ(x − cᵢ), ρ*u* = Σᵢ cᵢ fᵢ(x − cᵢ) + F_body/2, pulled from the stored
//     post-collision populations (periodic wrap; halfway bounce-back at walls and solid cells;
//     zero-gradient at open faces). With Guo forcing the fluid reports u = u* + F/(2ρ*) after
//     the step, so the force that brings the fluid at a cell to a velocity U is 2ρ*(U − u*).
//  2. sweeps s = 1..N_s (default 2): interpolate U_m = Σ δ u at each marker; marker force
//     F_m += 2ρ_m (U_b,m − U_m) with U_b,m = v + ω × (X_m − x_c) the rigid-body velocity;
//     spread f(x) += Σ_m ΔF_m δ(x − X_m) ΔV_m; correct u(x) += Δf(x)/(2ρ*(x)).
//  3. the total Eulerian force is added into Fluid::force_field(), which the Guo forcing of the
//     next step() uses.
// Stencil cells outside the fluid (wall ghosts, solid cells) are dropped and the weights of the
// marker renormalised, so Σ spread = Σ marker force exactly (momentum-conservative).
//
// Spreading: each thread owns a contiguous range of stencil cells (a slab of z planes) and adds
// to them the contributions of the bodies that reach those planes, markers in ascending order,
// so it is race-free and each cell's sum does not depend on the thread count.
//
// Cost: everything is restricted to the markers' support. The stencil is built per marker in
// parallel (fixed W³ entries, dropped cells weight 0; the weights are computed once per call
// and reused by every sweep), the unique cells are numbered in ascending linear index so that
// the predictor reads the 19 population arrays of Fluid::raw_populations() in memory order
// (Fluid::slot(q, grid.index(x, y, z)), a neighbour by a constant offset for cells with fluid
// all round); those cells are gathered into runs of consecutive cells, summed one population
// array at a time in unit-stride (SIMD) loops, each cell's sum over q in the same order as a
// cell-by-cell walk (so the moments do not depend on the grouping). The whole call is one OpenMP
// parallel region whose phases synchronise only where one reads what another thread wrote; buffers
// only grow, and a cell-mark map with an epoch counter needs no clearing, so a call allocates
// nothing and touches no O(box) array except one byte scan of the marks.
//
// apply() owns the cells it touches: it zeroes the field where it wrote last time, then adds.
//
// On a block of a decomposed lattice (BlockFrame, MPI ranks): every rank holds every body and
// evaluates every marker's stencil in the global lattice's coordinates (the same weights, bit
// for bit), keeping the entries on its own cells. A marker whose stencil lies in one block is
// summed there, as one lattice sums it; a marker whose stencil straddles a cut (known to every
// rank from the cuts) gets each entry's raw weight, ρ and velocity from the rank holding that
// cell, and every rank evaluates the stencil's sums from them with one lattice's arithmetic
// (fused multiply-adds in the stencil's order). One exact element-wise sum over the ranks per phase
// (x + 0 = x: each element is one rank's) completes them — the straddling markers' raw weights,
// then ρ, then each sweep's velocity (2 + N_s per call) — so every rank holds every marker's
// force and the per-body sums exactly as one lattice computes them, and spreads onto its own
// cells: a run is bitwise the one-rank run. The predictor reads the cells across a cut from the
// ghost slots the halo exchange fills (the caller exchanges before apply()).
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "bridgelb/ibm/delta.hpp"
#include "bridgelb/ibm/markers.hpp"
#include "bridgelb/ibm/vec.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace bridgelb::ibm {

/// A resolved sphere as the forcing sees it (lattice units).
struct Body {
    V3 x{0, 0, 0};  ///< centre (cell centres at integer coordinates)
    V3 v{0, 0, 0};  ///< translational velocity
    V3 w{0, 0, 0};  ///< angular velocity
    double radius = 0;
};

/// Where the fluid a call works on lies in the global lattice (plain data). Bodies stay in the
/// global lattice's coordinates; cell (x, y, z) of the fluid is the global cell lo + (x, y, z).
/// The default frame is the whole lattice: the fluid itself.
struct BlockFrame {
    std::array<int, 3> lo{0, 0, 0};
    std::array<int, 3> global{0, 0, 0};                 ///< global cells per axis; 0: the fluid's
    std::array<bool, 3> periodic{false, false, false};  ///< the global lattice's periodic axes
    /// The blocks' slab boundaries per axis (0 … global, parallel::Decomposition::cuts).
    std::array<std::vector<int>, 3> cuts;
    /// Element-wise sum over the blocks, in place, of arrays each element of which is nonzero on
    /// one block at most (collective, parallel::sum_disjoint: exact); empty on one block.
    std::function<void(std::span<double>)> sum;
    /// Grains divided between the ranks (`--grains divided`): the bodies given to the calls are
    /// the grains this rank holds (its own and its copies), and the sums go over the ranks
    /// holding each body only: body b's values at [offsets[b], offsets[b + 1]) become the sum
    /// of its values on those ranks (parallel::DemExchange::sum_over_holders; exact, as sum).
    /// Empty: every rank holds every body, and `sum` completes the arrays.
    std::function<void(std::span<double>, std::span<const std::int64_t>)> sum_bodies;
    bool decomposed() const { return bool(sum); }
    /// Completes an array of per-body segments (offsets: nb + 1, segment b of body b) over the
    /// ranks: by `sum_bodies` when the grains are divided, else by `sum`.
    void complete(std::span<double> values, std::span<const std::int64_t> offsets) const {
        if (sum_bodies)
            sum_bodies(values, offsets);
        else
            sum(values);
    }
    /// The slab of global cell c on axis a (c in [0, global[a])).
    int slab(int a, int c) const {
        const auto& k = cuts[std::size_t(a)];
        int s = 0;
        while (s + 2 < int(k.size()) && c >= k[std::size_t(s) + 1]) ++s;
        return s;
    }
};

struct ForcingParams {
    int sweeps = 2;                          ///< N_s ≥ 1 (Breugem 2012 uses 2)
    DeltaKernel kernel = DeltaKernel::roma3;
    /// r_d (dx), calibrated on the SC array c = 0.125, d = 16 dx (validation
    /// sphere-array-retraction: root 0.389); Breugem 2012 found 0.3 for his finite-volume solver.
    double retraction = 0.39;
    double spacing = 1.0;                    ///< marker spacing (dx)
    bool measure_slip = false;               ///< record the marker slip after each sweep
};

/// Marker slip |U_m − U_b,m| in lattice units: index 0 before forcing, k after sweep k.
struct SlipReport {
    std::vector<double> rms, max;
};

/// Wall-clock seconds spent in apply(), summed over calls (benchmarks).
struct ForcingTimings {
    double stencil = 0;    ///< markers, stencil weights, cell marks (old field cleared alongside)
    double predict = 0;    ///< numbering the stencil cells, pre-collision moments there
    double markers = 0;    ///< entry → slot, ρ at the markers, first sweep's marker force
    double sweeps = 0;     ///< spreads and later sweeps, field update, per-body sums, support
    long long calls = 0;
};

class MultiDirectForcing {
public:
    explicit MultiDirectForcing(ForcingParams p = {});
    const ForcingParams& params() const { return p_; }
    /// The block the fluids given to apply() are (default: the whole lattice). On a block,
    /// apply() and gain() are collective and the slip is not measured (InputError).
    void set_frame(BlockFrame f) { frame_ = std::move(f); }
    const BlockFrame& frame() const { return frame_; }

    /// Computes the IB force for the coming step and adds it to fl.force_field() (enabled if
    /// needed; the cells it wrote the call before are cleared first). Bodies are taken at
    /// their present position and velocity. Then declares the stencil cells as the field's
    /// support (Fluid::declare_force_support), so the fluid step reads the field only there,
    /// when the field is zero everywhere else: known when the support in force is the one its
    /// last call declared, else checked by one pass over the field.
    template <class Real>
    void apply(lbm::Fluid<Real>& fl, std::span<const Body> bodies);

    /// Per body, from the last apply(): Σ_m F_m ΔV_m (force the markers put on the fluid) and
    /// Σ_m (X_m − x_c) × F_m ΔV_m.
    const std::vector<V3>& force_on_fluid() const { return body_force_; }
    const std::vector<V3>& torque_on_fluid() const { return body_torque_; }
    const SlipReport& slip() const { return slip_; }
    /// Stability of the last apply()'s sweeps: each sweep maps the marker slip e to (1 − A) e,
    /// A = I diag(ΔV) Iᵀ (I the normalised interpolation weights), which diverges when an
    /// eigenvalue of A exceeds 2. The bound returned is the largest Gershgorin row sum of A and
    /// the body owning that marker. Free markers give ≈ 1; markers whose stencils are cut by a
    /// wall or shared with another body's markers give more. Computed on demand (diagnosis;
    /// collective on a block).
    struct Gain {
        double value = 0;
        int body = -1;
    };
    Gain gain() const;
    std::size_t markers() const { return mx_.size(); }
    /// Bodies of the last apply(), and the markers of body b there.
    std::size_t bodies() const { return body_first_.empty() ? 0 : body_first_.size() - 1; }
    std::size_t body_markers(std::size_t b) const { return body_first_[b + 1] - body_first_[b]; }
    std::size_t stencil_cells() const { return std::size_t(ns_); }
    const ForcingTimings& timings() const { return timings_; }
    void reset_timings() { timings_ = {}; }

private:
    /// Sizes the buffers for the markers of shells_/body_first_ (grow-only) and advances the
    /// mark epoch.
    void prepare(std::int64_t cells, int threads);

    ForcingParams p_;
    BlockFrame frame_;
    // On a block: per marker, whether its stencil straddles a cut, and where its terms go in
    // the arrays completed over the blocks (straddling: one per stencil entry, else one).
    std::vector<std::uint8_t> straddles_;
    std::vector<std::int64_t> at_;
    std::vector<std::int64_t> seg1_, seg3_;  // per body: its first term (×1, ×3 values)
    std::vector<double> exact_;
    std::vector<double> whole_w_;       // a straddling marker's normalised weights, every entry's
    std::vector<MarkerShell> shells_;   // one per body (rebuilt when the radius changes)
    // markers
    std::vector<V3> mx_, mub_, mf_;      // position, rigid-body velocity, accumulated force
    std::vector<double> mdv_, mrho_;
    std::vector<std::size_t> body_first_;  // markers of body b: [body_first_[b], body_first_[b+1])
    // marker → slot weights, stride_ = W³ entries per marker (dropped: cell −1, weight 0, the
    // dummy slot)
    int stride_ = 27;
    bool any_solid_ = false;  // the fluid has solid cells (stencil and predictor check flags)
    std::vector<int>
        m_slot_;  // per entry: its interior cell (−1: dropped) until phase 4, then its slot
    std::vector<double> m_w_;
    std::vector<std::int64_t> tcount_;  // per thread: the marks in its block of the map
    std::size_t tstride_ = 0;           // tcount_ entries apart (padded: no shared cache line)
    std::vector<int> bz_;               // per body: unwrapped z range of its stencils (lo, hi)
    std::vector<std::size_t> largest_first_;  // the bodies by marker count, most first
    std::vector<V3> dfm_;
    // stencil cells (slots)
    // Slot buffers are over-sized (grow-only); slots [0, ns_) are this call's.
    std::int64_t ns_ = 0, nw_ = 0;
    std::vector<std::int64_t> cell_;     // interior linear index
    std::vector<double> crho_;
    std::vector<V3> cu_, cf_, fs_;       // u*, total force, this sweep's spread
    std::vector<int> slot_of_;           // dense map cell → slot (valid at this call's cells)
    std::vector<std::uint8_t> mark_;     // == epoch_: cell in this call's stencil
    std::vector<std::vector<std::uint8_t>> tmark_;  // per thread: the marks it made (== epoch_)
    std::uint8_t epoch_ = 0;
    std::vector<std::uint8_t> plain_;    // stencil cell with fluid all round
    std::vector<std::int64_t> cidx_;     // padded Grid index of each stencil cell
    // Per thread (one cache line each, as push_back writes the vector itself): its stencil
    // cells without fluid all round, the raw_populations() place of each one's 19
    // pre-collision populations (Q per cell), the runs of its cells with fluid all round
    // at consecutive padded indices (first slot, length), and the range of its marks.
    struct alignas(64) ThreadBuf {
        std::vector<std::int64_t> slot, src, run;
        std::int64_t mark_lo = 0, mark_hi = -1;  // the range of its marks in this call
    };
    std::vector<ThreadBuf> tbuf_;
    std::vector<std::int64_t> written_;  // cells written into the field last time, [0, nw_)
    const void* declared_on_ = nullptr;  // the fluid whose support the last call declared
    std::uint64_t declared_version_ = 0; // its force_support_version() right after
    std::vector<double> slip_part_;      // per-thread slip partial sums
    std::vector<V3> body_force_, body_torque_;
    SlipReport slip_;
    ForcingTimings timings_;
};

}  // namespace bridgelb::ibm
