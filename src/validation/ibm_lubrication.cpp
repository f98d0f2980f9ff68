// Validation: two resolved spheres approaching each other at low Reynolds number, with the
// lubrication correction of ibm/lubrication.hpp applied below the cut-off h_c. Force on one
// sphere against the surface gap h, compared with the near-contact Stokes resistance of two
// equal spheres moving at ±v along their line of centres (Cox 1974, Int. J. Multiphase Flow
// 1:343; Jeffrey 1982, Mathematika 29:58; Jeffrey & Onishi 1984, J. Fluid Mech. 139:261):
//   F / (6π μ a v) = a/(2h) + (9/20) ln(a/h) + C,
// the two leading terms exact, C the O(1) remainder (which here also holds the periodic-box
// and far-field drag). C is fitted once at h = a (h/d = 0.5) per run and kept; the test is the
// gap dependence from h/d = 0.25 down to 0.05, within 10 %.
// Three runs with prescribed motion (the spheres are not free), TRT, calibrated retraction,
// v = 0.001 each, periodic box 80 × 48 × 48 scaled with a:
//   calibration  a = 6 dx, τ = 1    (h/d = 0.05 is h = 0.6 dx)
//   test         a = 8 dx, τ = 1    (h = 0.8 dx at h/d = 0.05)
//   test         a = 6 dx, τ = 0.65 (ν = 0.05, Re = 2va/ν = 0.24)
// The force of each step is the hydrodynamic load of ResolvedCoupling (marker sum + enclosed-
// fluid change); the correction does not act back on prescribed spheres, so each run's
// resolved force is stored once and the correction evaluated for any h_c afterwards. The
// cut-off is calibrated like the marker retraction (Nguyen & Ladd 2002 choose h_c where the
// resolved force departs from the analytic law): h_c minimising the worst error on the
// calibration run, scanned in 0.05 dx steps. Pass: the default LubricationParams::cutoff is
// that value (±0.05 dx) and all three runs are within 10 % with it. The lattice force jitters
// as markers cross cells, so each gap's value is the mean over ±0.1 h of travel.
// The gap is measured between the hydrodynamic surfaces, radius a + δ(τ) (ibm/
// hydrodynamic_radius.hpp, from the SC-array drag against τ; δ = 0 at τ = 1), in the law, the
// correction and the reported h. Diagnostics (env, not part of the gate): BRIDGELB_LUBRICATION_
// RUNS (subset, e.g. "2"), _V (approach speed), _SWEEPS (forcing sweeps), _LAMBDA (TRT magic
// parameter), _INTERNAL=0 (marker sum only).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/hydrodynamic_radius.hpp"
#include "bridgelb/ibm/lubrication.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;
using namespace bridgelb::ibm;

constexpr double kGaps[] = {0.25, 0.2, 0.15, 0.1, 0.075, 0.05};  // h/d

struct PairRun {
    double a = 0, nu = 0, v = 0, delta = 0;  // delta: hydrodynamic radius offset at this τ (dx)
    int nx = 0, ny = 0, nz = 0;
    std::vector<double> h, f_res;  // gap (dx), resolved force opposing the motion / (6π μ a v)
};

PairRun run_pair(double a, double nu, double v) {
    PairRun r;
    r.a = a, r.nu = nu, r.v = v, r.delta = hydrodynamic_offset(3 * nu + 0.5);
    r.nx = int(std::lround(80 * a / 6)), r.ny = r.nz = int(std::lround(48 * a / 6));
    lbm::Fluid<> fl(r.nx, r.ny, r.nz);
    fl.set_viscosity(nu);
    // BRIDGELB_LUBRICATION_LAMBDA (diagnostic): the TRT magic parameter, default 3/16
    const char* lam = std::getenv("BRIDGELB_LUBRICATION_LAMBDA");
    fl.set_collision(lbm::CollisionKind::trt, lam ? std::atof(lam) : 3.0 / 16.0);
    fl.initialise(1.0, {0, 0, 0});
    const double xc = 0.5 * r.nx - 0.5, yc = 0.5 * r.ny - 0.5, zc = 0.5 * r.nz - 0.5;
    const double h0 = 1.5 * a, h_end = 0.095 * a;  // start at h/d = 0.75
    std::vector<Body> bodies(2);
    double h = h0;
    auto place = [&] {
        bodies[0] = {{xc - a - 0.5 * h, yc, zc}, {v, 0, 0}, {0, 0, 0}, a};
        bodies[1] = {{xc + a + 0.5 * h, yc, zc}, {-v, 0, 0}, {0, 0, 0}, a};
    };
    place();
    ForcingParams fp;  // BRIDGELB_LUBRICATION_SWEEPS (diagnostic): forcing sweeps, default 2
    if (const char* ns = std::getenv("BRIDGELB_LUBRICATION_SWEEPS")) fp.sweeps = std::atoi(ns);
    ResolvedCoupling cp(fp);
    // BRIDGELB_LUBRICATION_INTERNAL=0 (diagnostic): marker sum only, no enclosed-fluid term
    const char* ie = std::getenv("BRIDGELB_LUBRICATION_INTERNAL");
    const bool internal = !(ie && std::string(ie) == "0");
    cp.initialise(fl, std::span<const Body>(bodies));
    std::vector<V3> F(2), T(2);
    const double unit = 6 * std::numbers::pi * nu * a * v;  // μ = ν (ρ = 1)
    while (h > h_end) {
        place();
        cp.before_fluid(fl, std::span<const Body>(bodies));
        fl.step();
        cp.after_fluid(fl, std::span<const Body>(bodies), F, T, internal);
        r.h.push_back(h), r.f_res.push_back(-F[0][0] / unit);  // sphere 0 moves +x
        h -= 2 * v;
    }
    return r;
}

struct Eval {
    double C = 0, worst = 0;
    nlohmann::json rows = nlohmann::json::array();
};

/// Total force (resolved + correction with cut-off hc) against the law, C fitted at h = a.
/// effective = true: gap and radius of the hydrodynamic surface, h = h_nominal − 2δ(τ),
/// a_h = a + δ(τ) (ibm/hydrodynamic_radius.hpp), in the law, the correction and the reported h;
/// false: the nominal surface (δ = 0), as before.
Eval evaluate(const PairRun& r, double hc, bool effective = true) {
    LubricationParams lp;
    lp.cutoff = hc;
    const double delta = effective ? r.delta : 0.0, ah = r.a + delta;
    const double unit = 6 * std::numbers::pi * r.nu * r.a * r.v;
    auto gap = [&](std::size_t i) { return r.h[i] - 2 * delta; };
    auto total = [&](std::size_t i) {
        return r.f_res[i] + lubrication_force(r.nu, ah, ah, gap(i), 2 * r.v, lp) / unit;
    };
    auto mean_at = [&](double hq) {
        double s = 0;
        int n = 0;
        for (std::size_t i = 0; i < r.h.size(); ++i)
            if (std::abs(gap(i) - hq) <= 0.1 * hq) s += total(i), ++n;
        return n ? s / n : std::nan("");
    };
    auto mean_res = [&](double hq) {
        double s = 0;
        int n = 0;
        for (std::size_t i = 0; i < r.h.size(); ++i)
            if (std::abs(gap(i) - hq) <= 0.1 * hq) s += r.f_res[i], ++n;
        return n ? s / n : std::nan("");
    };
    // law for spheres of radius a_h, in units of 6π μ a v (nominal a)
    auto leading = [&](double hq) { return ah / r.a * (ah / (2 * hq) + 0.45 * std::log(ah / hq)); };
    Eval e;
    e.C = mean_at(r.a) - leading(r.a);
    for (double hd : kGaps) {
        const double hq = hd * 2 * r.a, m = mean_at(hq), ref = leading(hq) + e.C;
        const double err = m / ref - 1;
        e.worst = std::max(e.worst, std::abs(err));
        e.rows.push_back(
            {{"gap_over_d", hd},
             {"gap_dx", hq},
             {"F_over_6pimuav", m},
             {"resolved_only", mean_res(hq)},
             {"reference", ref},
             {"rel_error", err},
             {"lubrication_added", lubrication_force(r.nu, ah, ah, hq, 2 * r.v, lp) / unit}});
    }
    return e;
}

validation::Result lubrication() {
    // BRIDGELB_LUBRICATION_RUNS (diagnostic): run only these of the three (e.g. "2"); the case
    // then does not pass, the calibration needing run 0.
    bool want[3] = {true, true, true};
    if (const char* sel = std::getenv("BRIDGELB_LUBRICATION_RUNS"))
        for (int i = 0; i < 3; ++i)
            want[i] = std::string(sel).find(char('0' + i)) != std::string::npos;
    // BRIDGELB_LUBRICATION_V (diagnostic): approach speed of each sphere, default 0.001
    const char* venv = std::getenv("BRIDGELB_LUBRICATION_V");
    const double v_approach = venv ? std::atof(venv) : 0.001;
    const double spec[3][2] = {{6, 1.0 / 6.0}, {8, 1.0 / 6.0}, {6, 0.05}};
    std::vector<PairRun> runs(3);
    for (int i = 0; i < 3; ++i)
        if (want[i]) runs[i] = run_pair(spec[i][0], spec[i][1], v_approach);
    // calibration: h_c on the first run
    double hc_best = 0, worst_best = 1e9;
    nlohmann::json scan = nlohmann::json::array();
    for (int k = 0; k <= 40 && want[0]; ++k) {
        const double hc = 0.4 + 0.05 * k;
        const double w = evaluate(runs[0], hc).worst;
        scan.push_back({{"cutoff_dx", hc}, {"worst_rel_error", w}});
        if (w < worst_best) worst_best = w, hc_best = hc;
    }
    const double hc_def = LubricationParams{}.cutoff;
    nlohmann::json out = nlohmann::json::array();
    double worst = 0;
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-lubrication.csv");
        csv << "run,a_dx,tau,offset_dx,gap_over_d,F_total,F_resolved,F_reference\n";
    }
    for (int i = 0; i < 3; ++i) {
        if (!want[i]) continue;
        const Eval e = evaluate(runs[i], hc_def);
        const Eval old = evaluate(runs[i], 2.0);
        const Eval nominal = evaluate(runs[i], hc_def, false);
        worst = std::max(worst, e.worst);
        // best cut-off of this run alone (information: how far the calibration transfers)
        double hb = 0, wb = 1e9;
        for (int k = 0; k <= 40; ++k)
            if (double w = evaluate(runs[i], 0.4 + 0.05 * k).worst; w < wb)
                wb = w, hb = 0.4 + 0.05 * k;
        out.push_back({{"a_dx", runs[i].a},
                       {"tau", 3 * runs[i].nu + 0.5},
                       {"Re", 2 * runs[i].v * runs[i].a / runs[i].nu},
                       {"box", {runs[i].nx, runs[i].ny, runs[i].nz}},
                       {"C_fitted_at_h_eq_a", e.C},
                       {"worst_rel_error", e.worst},
                       {"worst_rel_error_cutoff_2dx", old.worst},
                       {"hydrodynamic_offset_dx", runs[i].delta},
                       {"worst_rel_error_nominal_gap", nominal.worst},
                       {"gaps_nominal", nominal.rows},
                       {"own_best_cutoff_dx", hb},
                       {"own_best_worst", wb},
                       {"gaps", e.rows}});
        if (csv)
            for (auto& row : e.rows)
                csv << i << "," << runs[i].a << "," << 3 * runs[i].nu + 0.5 << "," << runs[i].delta
                    << "," << row["gap_over_d"].get<double>() << ","
                    << row["F_over_6pimuav"].get<double>() << ","
                    << row["resolved_only"].get<double>() << "," << row["reference"].get<double>()
                    << "\n";
    }
    auto r = validation::compare(
        "lubrication",
        "max |F/F_ref − 1| for h/d = 0.25 … 0.05 over 3 runs, F_ref = 6πμav[a/2h + 9/20 "
        "ln(a/h) + C]",
        worst, 0.0, 0.10,
        "Cox 1974; Jeffrey 1982; Jeffrey & Onishi 1984 (leading near-contact terms); C "
        "fitted at h = a");
    r.pass = r.pass && want[0] && want[1] && want[2] && std::abs(hc_def - hc_best) <= 0.05 + 1e-9;
    r.extra["cutoff_default_dx"] = hc_def;
    r.extra["cutoff_calibrated_dx"] = hc_best;
    r.extra["calibration_scan"] = scan;
    r.extra["runs"] = out;
    return r;
}

BRIDGELB_VALIDATION(
    "lubrication",
    "two IBM spheres approaching at Re 0.07-0.24 with the lubrication correction: force vs gap "
    "against the near-contact Stokes law (cut-off calibrated on a = 6, tau = 1)",
    lubrication);
}  // namespace
