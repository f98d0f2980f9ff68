// Validation: a fixed resolved sphere in a uniform stream at Re = U d/ν = 20 and 100, drag
// coefficient C_d = F_x / (½ ρ U² π d²/4) against the standard drag curve of Clift, Grace &
// Weber (1978), "Bubbles, Drops and Particles", Table 5.2, for 20 < Re ≤ 260:
//   C_d = 24/Re [1 + 0.1935 Re^0.6305]        (Re = 20: 2.715; Re = 100: 1.087)
// (docs/references.md §6.1; the same form is in CalebBell/fluids drag.py::Clift and is the reference
// of Basilisk's fixed-sphere Re = 20 test). At Re = 20 the lower branch, 24/Re [1 + 0.1315
// Re^{0.82 − 0.05 log10 Re}], gives 2.717: the two branches meet there. Tolerance 5 %.
// Setup: d = 12 dx nominal (a = d/2 in C_d; markers retracted by the calibrated r_d), TRT
// Λ = 3/16, U = 0.05 (Ma = 0.087); velocity inlet at x_lo 4 d upstream of the centre,
// pressure outlet at x_hi 8 d downstream (Guo non-equilibrium extrapolation), lateral faces
// periodic with spacing W = 9 d (box 144 × 108 × 108). The fluid starts at U everywhere
// (impulsive start); C_d is the mean of the last 10 d/U, and the run stops when that differs
// from the mean of the 10 d/U before by less than 0.2 % (at most 60 d/U). The IB force alone is
// the load (fixed body, steady flow: the enclosed-fluid term vanishes). Blockage: the periodic
// lateral faces make this a square array of spheres with spacing W, a blockage (π d²/4)/W² =
// 0.97 %. Measured sensitivity at Re 20 (BRIDGELB_SPHERE_DRAG_D/_W, docs/validation/ibm.md):
// W = 6 d gave +1.7 % more drag than 9 d (2.863 vs 2.814 at d = 12, +5.5 % vs +3.6 % of Clift),
// so 6 d was not large enough for a 5 % gate; 9 d is the default, not corrected further.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/validation/registry.hpp"
#include "clift_drag.hpp"

namespace {
using namespace bridgelb;

using validation::cd_clift;  // clift_drag.hpp

struct DragRun {
    double cd = 0, cd_prev = 0;
    long long steps = 0;
    int nx = 0, ny = 0, nz = 0;
    std::vector<double> t_over_tref, cd_series;
};

DragRun run_fixed_sphere(double re, double d, double U, double up, double down, double W) {
    DragRun r;
    r.nx = int(std::lround((up + down) * d));
    r.ny = r.nz = int(std::lround(W * d));
    const double nu = U * d / re;
    lbm::Fluid<> fl(r.nx, r.ny, r.nz);
    fl.set_viscosity(nu);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    fl.set_face(lbm::x_lo, lbm::FaceCondition::velocity({U, 0, 0}));
    fl.set_face(lbm::x_hi, lbm::FaceCondition::pressure(1.0));
    fl.initialise(1.0, {U, 0, 0});
    const ibm::Body b{
        {up * d - 0.5, 0.5 * r.ny - 0.5, 0.5 * r.nz - 0.5}, {0, 0, 0}, {0, 0, 0}, 0.5 * d};
    ibm::ResolvedCoupling cp;
    cp.initialise(fl, std::span<const ibm::Body>(&b, 1));
    const double unit = 0.5 * U * U * std::numbers::pi * 0.25 * d * d;  // ρ = 1
    const long long chunk = std::llround(d / U);
    ibm::V3 F, T;
    std::vector<double> chunks;
    for (int c = 0; c < 60; ++c) {
        double sum = 0;
        for (long long k = 0; k < chunk; ++k) {
            cp.before_fluid(fl, std::span<const ibm::Body>(&b, 1));
            fl.step();
            cp.after_fluid(fl, std::span<const ibm::Body>(&b, 1), std::span<ibm::V3>(&F, 1),
                           std::span<ibm::V3>(&T, 1), false);
            sum += F[0];
        }
        r.steps += chunk;
        if (auto h = fl.check_health(); !h.ok)
            throw RunError("sphere-drag: fluid " + h.what + " at step " + std::to_string(r.steps));
        chunks.push_back(sum / double(chunk) / unit);
        r.t_over_tref.push_back(double(r.steps) * U / d);
        r.cd_series.push_back(chunks.back());
        // The impulsive start leaves pressure waves bouncing between inlet and outlet (±1 %
        // over a few d/U), so the drag is the mean of the last 10 d/U, and the run stops when
        // it differs from the mean of the 10 d/U before by less than 0.2 %.
        const std::size_t m = chunks.size();
        if (m >= 20) {
            double last = 0, before = 0;
            for (std::size_t i = 0; i < 10; ++i)
                last += chunks[m - 1 - i], before += chunks[m - 11 - i];
            r.cd = last / 10, r.cd_prev = before / 10;
            if (std::abs(r.cd - r.cd_prev) < 2e-3 * r.cd) break;
        }
    }
    return r;
}

validation::Result sphere_drag(double re, const char* name) {
    auto env = [](const char* k, double def) {
        const char* v = std::getenv(k);
        return v ? std::atof(v) : def;
    };
    // BRIDGELB_SPHERE_DRAG_D / _W: resolution and lateral spacing for the sensitivity runs of
    // the docs (the gate is on the defaults).
    const double d = env("BRIDGELB_SPHERE_DRAG_D", 12), U = 0.05, up = 4, down = 8,
                 W = env("BRIDGELB_SPHERE_DRAG_W", 9);
    const DragRun r = run_fixed_sphere(re, d, U, up, down, W);
    const double ref = cd_clift(re);
    auto res = validation::compare(
        name,
        "drag coefficient C_d of a fixed sphere (mean of the last 10 d/U), d = " +
            std::to_string(int(d)) + " dx, lateral spacing " + std::to_string(int(W)) + " d",
        r.cd, ref, 0.05,
        "Clift, Grace & Weber 1978, Table 5.2: C_d = 24/Re (1 + 0.1935 Re^0.6305), "
        "20 < Re <= 260");
    res.extra["Re"] = re;
    res.extra["Cd_mean_last_10_d_over_U"] = r.cd;
    res.extra["Cd_mean_10_d_over_U_before"] = r.cd_prev;
    res.extra["steps"] = r.steps;
    res.extra["box"] = {r.nx, r.ny, r.nz};
    res.extra["d_cells"] = d;
    res.extra["U_lat"] = U;
    res.extra["nu_lat"] = U * d / re;
    res.extra["tau"] = 3 * U * d / re + 0.5;
    res.extra["blockage_area_ratio"] = std::numbers::pi * 0.25 / (W * W);
    res.extra["retraction_dx"] = ibm::ForcingParams{}.retraction;
    res.extra["lateral_spacing_d"] = W;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        const bool standard = d == 12 && W == 9;
        std::ofstream csv(dir + "/ibm-" + std::string(name) +
                          (standard
                               ? std::string()
                               : "-d" + std::to_string(int(d)) + "-W" + std::to_string(int(W))) +
                          ".csv");
        csv << "t_over_d_per_U,Cd,Cd_Clift\n";
        for (std::size_t i = 0; i < r.cd_series.size(); ++i)
            csv << r.t_over_tref[i] << "," << r.cd_series[i] << "," << ref << "\n";
    }
    return res;
}

BRIDGELB_VALIDATION(
    "sphere-drag-re20",
    "fixed IBM sphere in a uniform stream at Re 20: C_d vs Clift, Grace & Weber 1978",
    [] { return sphere_drag(20, "sphere-drag-re20"); });
BRIDGELB_VALIDATION(
    "sphere-drag-re100",
    "fixed IBM sphere in a uniform stream at Re 100: C_d vs Clift, Grace & Weber 1978",
    [] { return sphere_drag(100, "sphere-drag-re100"); });
}  // namespace
