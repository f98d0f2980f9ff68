#pragma once
// A-priori test of the unresolved drag closure on frozen grain configurations (issue 16): the
// same fixed grains, the same box and the same mean flow, once resolved by the immersed
// boundary (ibm::MultiDirectForcing, the resolved mode's forcing) and once on a lattice coarser
// than the grains with the unresolved exchange (unresolved::Coupling: void fraction, drag law,
// pressure-gradient and viscous forces), both on lbm::Fluid, the one fluid of every mode.
//
// The flow is held at a fixed superficial velocity U_s along x by a mean pressure gradient G that
// a controller adjusts (as the fixed-bed simulations of Tenneti, Garg & Subramaniam 2011, Int. J.
// Multiphase Flow 37:1072 do): at steady state ΣF_i = G V in both modes, so the forces are
// compared at the same U_s, not at the same G, and G itself (the bed's resistance, or a slot's
// inverse conductance) is the second result.
//
// Everything is dimensionless on the reference diameter d (the grains' largest) and on the Stokes
// force of a grain in the superficial flow, F_i / (3π μ d_i U_s); Re = ρ U_s d / μ.
//
// Geometry: a box of whole "base lengths" b (b = d / cells_per_base_unit), periodic in x and y;
// along z either periodic (a suspension) or closed by two plane walls at z = 0 and z = h (a slot,
// the fracture's aperture h; the walls are the lattice's face walls, halfway bounce-back, exact
// for planes at the faces). Every lattice of a comparison has a whole number of cells per b (the
// resolved ones) or of b per cell (the unresolved ones), so each lattice holds exactly the same
// box.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bridgelb/unresolved/drag_law.hpp"

namespace bridgelb::validation::closure {

struct FrozenConfig {
    int base_per_d = 3;                    ///< the base length b = d / base_per_d
    std::array<int, 3> box_b{0, 0, 0};     ///< box edges in b (x along the flow)
    bool slot = false;                     ///< walls at z = 0 and z = box_b[2] b
    std::vector<std::array<double, 3>> x;  ///< grain centres, in d, inside [0, box)
    std::vector<double> d;                 ///< grain diameters, in d (≤ 1)
    std::string kind;                      ///< "suspension", "packing" or "slot"

    std::array<double, 3> box() const {
        return {double(box_b[0]) / base_per_d, double(box_b[1]) / base_per_d,
                double(box_b[2]) / base_per_d};
    }
    double solid_fraction() const;  ///< grain volume / box volume
};

/// Random sequential addition of equal grains (diameter 1) at solid fraction phi in a periodic
/// cube sized for n of them; gap the least surface gap between grains (in d). The cube's edge is
/// rounded up to a multiple of `edge_multiple` base lengths (so the unresolved lattices divide
/// it) and grains are added to keep phi (to within one grain): solid_fraction() is the actual one.
/// Throws InputError when phi cannot be reached by random addition (above 0.35) or n < 1.
FrozenConfig random_suspension(int n, double phi, std::uint64_t seed, double gap = 0.15,
                               int base_per_d = 3, int edge_multiple = 6);

/// A dense random packing of at least n equal grains (diameter 1) at solid fraction phi in a
/// periodic cube, for the solid fractions random addition cannot reach: random centres pushed
/// apart by collective rearrangement (Jodrey & Tory 1985, Phys. Rev. A 32:2347) while their
/// diameter grows in steps of 1 % to 1 + gap, so the least surface gap at diameter 1 is `gap`.
/// The DEM is not used because its pair search does not see across periodic seams
/// (dem::Params::pair_contacts). Cube and grain count as random_suspension. Throws InputError
/// when phi is outside [0.2, 0.6] or the rearrangement jams before (1 + gap)³ phi.
FrozenConfig random_packing(int n, double phi, std::uint64_t seed, double gap = 0.03,
                            int base_per_d = 3, int edge_multiple = 6);

/// At least n equal grains at solid fraction phi (of the slot's volume) between two walls h =
/// 1/(d/h) apart; the aperture is rounded to whole base lengths (aperture_b =
/// round(base_per_d/d_over_h)) and the x, y edges to multiples of `edge_multiple`. wall_gap the
/// least gap to a wall (in d).
FrozenConfig random_slot(int n, double phi, double d_over_h, std::uint64_t seed, double gap = 0.15,
                         double wall_gap = 0.15, int base_per_d = 3, int edge_multiple = 6);

struct FlowParams {
    double reynolds = 5.0;       ///< ρ U_s d / μ
    double tau_resolved = 0.65;  ///< relaxation time of the resolved lattices
    double u_unresolved = 0.02;  ///< U_s of the unresolved lattices (lattice units; ν follows)
    double tolerance = 2e-4;     ///< steady when every force changes by less than this (relative
                                 ///< to the mean force) over 500 steps
    long long max_steps = 400000;
};

struct ModeForces {
    std::vector<std::array<double, 3>> force;  ///< F_i / (3π μ d_i U_s)
    double gradient = 0;  ///< G d² / (μ U_s): the mean pressure gradient that holds U_s
    double u_s = 0;       ///< measured U_s / target
    long long steps = 0;
    bool converged = false;
    std::int64_t cells = 0;
    // unresolved only: what the exchange saw at each grain, and the law itself
    std::vector<double> seen;  ///< ε_i ū_i,x / U_s: the superficial velocity the grain sampled
    std::vector<double> eps;   ///< ε_i, the void fraction at the grain
    double law_force = 0;  ///< the law at the box's mean state, β(d, ε̄, U_s/ε̄)/(3π μ d ε̄²):
                           ///< the force per grain if each grain sampled the mean flow
};

/// The resolved side: cells_per_base cells per base length (d = cells_per_base · base_per_d cells).
ModeForces resolved_forces(const FrozenConfig& c, int cells_per_base, const FlowParams& f);

struct UnresolvedSetup {
    unresolved::DragLaw law = unresolved::DragLaw::DiFelice;
    int base_per_cell = 3;      ///< dx = base_per_cell · b (dx / d = base_per_cell / base_per_d)
    double kernel_width = 3.0;  ///< cells
};

/// The unresolved side on the same box; the grains are held fixed.
ModeForces unresolved_forces(const FrozenConfig& c, const UnresolvedSetup& s, const FlowParams& f);

/// Per-grain comparison of two force sets: ratio of magnitudes |F_u|/|F_r| and cosine.
struct GrainComparison {
    std::vector<double> ratio, cosine;
    double mean_ratio = 0;   ///< mean over grains of |F_u|/|F_r|
    double total_ratio = 0;  ///< Σ F_u,x / Σ F_r,x (= G_u / G_r at steady state)
    double mean_cosine = 0;
};
GrainComparison compare(const ModeForces& resolved, const ModeForces& unresolved);

/// `bridgelb compare-drag`: random configurations of one kind over the given solid fractions
/// (and, for slots, grain-to-aperture ratios), seeds 1..configs each; the resolved forces at
/// every resolution (the finest is the reference, the others give its observed order and an error
/// bar), the unresolved ones for every law × dx × kernel width. Writes to `out`: grains.csv (one
/// row per grain and unresolved set-up), configs.csv (per configuration: mean pressure gradients,
/// i.e. the bed's or slot's inverse conductance, in each mode), convergence.csv, bins.md (ratios
/// binned by solid fraction, d/h and wall gap, with 95 % intervals) and summary.json.
struct StudyOptions {
    std::string kind = "suspension";  ///< suspension | packing | slot
    std::vector<double> phi{0.02};
    std::vector<double> d_over_h{0.5};
    int grains = 8;
    int configs = 3;
    int first_seed = 1;            ///< seeds first_seed .. first_seed + configs − 1
    int base_per_d = 3;            ///< the base length b = d / base_per_d (slots: h = whole b)
    std::vector<int> resolved{2};  ///< cells per base length (d = 3 b: 2 → 6 cells per d)
    std::vector<int> dx{3};        ///< unresolved dx in base lengths (3 b = d at base_per_d 3)
    std::vector<double> widths{3.0};
    std::vector<std::string> laws{"di-felice"};
    double reynolds = 5.0;
    double gap = 0.15;  ///< least grain–grain and grain–wall gap, in d
    std::string out = "out/compare-drag";
};
int run_study(const StudyOptions& o);

/// `bridgelb compare-drag --case R --unresolved-case U --grains-csv F`: the grains of one
/// NAME_grains.csv sample (the one nearest `time`; negative: the last) placed and held fixed in a
/// resolved and an unresolved case (injection off, no output frames), each run through the
/// coupled loop until every grain's load and the loss rate change by less than `tolerance`
/// (relative) over `window` of simulated time, or until `hold_time`. Writes out/mouth.csv (per
/// grain, by id: both loads, their ratio and cosine, d/h, the gap to the nearest wall over d) and
/// out/mouth.json (each mode's Q/Q0 with the grains held: the mouth's relative conductance). Both
/// cases must give coupling.q0. With resolved_from (an earlier comparison's out folder of the same
/// sample) the resolved side is read from there instead of being run again.
struct MouthOptions {
    std::string resolved_case, unresolved_case, grains_csv;
    std::vector<std::string> resolved_sets, unresolved_sets;
    std::string resolved_from;
    double time = -1;
    double hold_time = 0.3;   ///< s, the longest a frozen run goes on
    double window = 0.005;    ///< s, the interval of the steadiness check
    double tolerance = 1e-3;
    std::string out = "out/compare-drag-mouth";
};
int run_mouth(const MouthOptions& o);

}  // namespace bridgelb::validation::closure
