// Validation: two resolved spheres approaching each other at low Reynolds number, with the
// lubrication correction of ibm/lubrication.hpp. Force on one sphere against the surface gap h,
// compared with the near-contact Stokes resistance of two equal spheres moving at ±v along
// their line of centres (Cox 1974, Int. J. Multiphase Flow 1:343; Jeffrey 1982, Mathematika
// 29:58; Jeffrey & Onishi 1984, J. Fluid Mech. 139:261):
//   F / (6π μ a v) = a/(2h) + (9/20) ln(a/h) + C,
// the two leading terms exact, C the O(1) remainder (which here also holds the periodic-box
// and far-field drag). C is fitted once at h = a (h/d = 0.5) per run and kept; the test is the
// gap dependence from h/d = 0.25 down to 0.05, within 10 %.
// Runs with prescribed motion (the spheres are not free), TRT, calibrated retraction, v = 0.001
// each, periodic box 80 × 48 × 48 scaled with a:
//   calibration  a = 6 dx at the τ of kLubricationTable (0.55, 0.6, 0.65, 0.8, 1)
//   test         a = 8 dx at τ = 0.55, 0.65, 0.8, 1 (h/d = 0.05 is h = 0.8 dx), and
//                a = 6 dx at τ = 0.7 and 0.9 (between the calibration rows)
// The force of each step is the hydrodynamic load of ResolvedCoupling (marker sum + enclosed-
// fluid change); the correction does not act back on prescribed spheres, so each run's
// resolved force is stored once and the correction evaluated for any (ε, h_c) afterwards.
// Calibration (as Nguyen & Ladd 2002 choose h_c where the resolved force departs from the
// law): per calibration τ, the film offset ε (0 … 0.15 dx by 0.005) and cut-off h_c (0.1 …
// 1.2 dx by 0.025) minimising the worst error over the test gaps. Pass: every run within 10 %
// with the table's values (lubrication_calibration(τ)), and on each calibration run the
// table's worst error within 0.5 % of the re-fitted one (the table holds the fit). The lattice
// force jitters as markers cross cells, so each gap's value is the mean over ±0.1 h of travel.
// The gap is measured between the hydrodynamic surfaces, radius a + δ(τ) (ibm/
// hydrodynamic_radius.hpp, from the SC-array drag against τ; δ = 0 at τ = 1), in the law, the
// correction and the reported h. Diagnostics (env, not part of the gate): BRIDGELB_LUBRICATION_
// V (approach speed), _SWEEPS (forcing sweeps), _LAMBDA (TRT magic parameter), _INTERNAL=0
// (marker sum only), _SPEC="a:tau,…" (only these runs, fitted each; the case does not pass).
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

/// Total force (resolved + correction with parameters lp) against the law, C fitted at h = a.
/// effective = true: gap and radius of the hydrodynamic surface, h = h_nominal − 2δ(τ),
/// a_h = a + δ(τ) (ibm/hydrodynamic_radius.hpp), in the law, the correction and the reported h;
/// false: the nominal surface (δ = 0).
Eval evaluate(const PairRun& r, const LubricationParams& lp, bool effective = true) {
    const double delta = effective ? r.delta : 0.0, ah = r.a + delta;
    const double unit = 6 * std::numbers::pi * r.nu * r.a * r.v;
    auto gap = [&](std::size_t i) { return r.h[i] - 2 * delta; };
    auto total = [&](std::size_t i) {
        return r.f_res[i] + lubrication_force(r.nu, ah, ah, gap(i), 2 * r.v, lp) / unit;
    };
    auto mean_at = [&](double hq, bool with_correction) {
        double s = 0;
        int n = 0;
        for (std::size_t i = 0; i < r.h.size(); ++i)
            if (std::abs(gap(i) - hq) <= 0.1 * hq) s += with_correction ? total(i) : r.f_res[i], ++n;
        return n ? s / n : std::nan("");
    };
    // law for spheres of radius a_h, in units of 6π μ a v (nominal a)
    auto leading = [&](double hq) { return ah / r.a * (ah / (2 * hq) + 0.45 * std::log(ah / hq)); };
    Eval e;
    e.C = mean_at(r.a, true) - leading(r.a);
    for (double hd : kGaps) {
        const double hq = hd * 2 * r.a, m = mean_at(hq, true), ref = leading(hq) + e.C;
        const double err = m / ref - 1;
        e.worst = std::max(e.worst, std::abs(err));
        e.rows.push_back(
            {{"gap_over_d", hd},
             {"gap_dx", hq},
             {"F_over_6pimuav", m},
             {"resolved_only", mean_at(hq, false)},
             {"reference", ref},
             {"rel_error", err},
             {"lubrication_added", lubrication_force(r.nu, ah, ah, hq, 2 * r.v, lp) / unit}});
    }
    return e;
}

/// The (ε, h_c) of the grid minimising the worst error on one run.
struct Fit {
    double film_offset = 0, cutoff = 0, worst = 1e9;
};
Fit fit(const PairRun& r) {
    Fit best;
    for (int i = 0; i <= 30; ++i)
        for (int k = 0; k <= 44; ++k) {
            LubricationParams lp;
            lp.film_offset = 0.005 * i, lp.cutoff = 0.1 + 0.025 * k;
            if (const double w = evaluate(r, lp).worst; w < best.worst)
                best = {lp.film_offset, lp.cutoff, w};
        }
    return best;
}

validation::Result lubrication() {
    // BRIDGELB_LUBRICATION_V (diagnostic): approach speed of each sphere, default 0.001
    const char* venv = std::getenv("BRIDGELB_LUBRICATION_V");
    const double v_approach = venv ? std::atof(venv) : 0.001;
    struct Spec {
        double a, tau;
        bool calibration;
    };
    std::vector<Spec> specs;
    for (const auto& row : kLubricationTable) specs.push_back({6, row.tau, true});
    for (double tau : {0.55, 0.65, 0.8, 1.0}) specs.push_back({8, tau, false});
    for (double tau : {0.7, 0.9}) specs.push_back({6, tau, false});
    bool diagnostic = false;
    // BRIDGELB_LUBRICATION_SPEC (diagnostic): "a:tau,a:tau,…" runs only these
    if (const char* sp = std::getenv("BRIDGELB_LUBRICATION_SPEC")) {
        specs.clear(), diagnostic = true;
        std::string s = sp;
        while (!s.empty()) {
            const auto comma = s.find(',');
            const std::string item = s.substr(0, comma);
            const auto colon = item.find(':');
            specs.push_back({std::stod(item.substr(0, colon)), std::stod(item.substr(colon + 1)), false});
            s = comma == std::string::npos ? "" : s.substr(comma + 1);
        }
    }
    nlohmann::json out = nlohmann::json::array();
    double worst = 0, worst_table_excess = 0;
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-lubrication.csv");
        csv << "run,a_dx,tau,offset_dx,calibration,gap_over_d,F_total,F_resolved,F_reference\n";
    }
    int index = 0;
    for (const Spec& sp : specs) {
        const PairRun run = run_pair(sp.a, (sp.tau - 0.5) / 3.0, v_approach);
        const LubricationParams table = lubrication_calibration(sp.tau);
        const Eval e = evaluate(run, table);
        const Fit own = fit(run);
        LubricationParams plain;  // the former model: cut-off 0.75 dx, no film offset
        const Eval old = evaluate(run, plain);
        LubricationParams none;
        none.cutoff = 0, none.range = 0;
        const Eval resolved = evaluate(run, none);
        worst = std::max(worst, e.worst);
        if (sp.calibration) worst_table_excess = std::max(worst_table_excess, e.worst - own.worst);
        out.push_back({{"a_dx", sp.a},
                       {"tau", sp.tau},
                       {"calibration", sp.calibration},
                       {"Re", 2 * run.v * run.a / run.nu},
                       {"box", {run.nx, run.ny, run.nz}},
                       {"C_fitted_at_h_eq_a", e.C},
                       {"film_offset_dx", table.film_offset},
                       {"cutoff_dx", table.cutoff},
                       {"worst_rel_error", e.worst},
                       {"own_fit", {{"film_offset_dx", own.film_offset},
                                    {"cutoff_dx", own.cutoff},
                                    {"worst_rel_error", own.worst}}},
                       {"worst_rel_error_cutoff_only", old.worst},
                       {"worst_rel_error_resolved_only", resolved.worst},
                       {"hydrodynamic_offset_dx", run.delta},
                       {"gaps", e.rows}});
        if (csv)
            for (auto& row : e.rows)
                csv << index << "," << sp.a << "," << sp.tau << "," << run.delta << ","
                    << int(sp.calibration) << "," << row["gap_over_d"].get<double>() << ","
                    << row["F_over_6pimuav"].get<double>() << ","
                    << row["resolved_only"].get<double>() << "," << row["reference"].get<double>()
                    << "\n";
        ++index;
    }
    auto r = validation::compare(
        "lubrication",
        "max |F/F_ref − 1| for h/d = 0.25 … 0.05 over all runs, F_ref = 6πμav[a/2h + 9/20 "
        "ln(a/h) + C]",
        worst, 0.0, 0.10,
        "Cox 1974; Jeffrey 1982; Jeffrey & Onishi 1984 (leading near-contact terms); C "
        "fitted at h = a");
    r.pass = r.pass && !diagnostic && worst_table_excess <= 0.005;
    r.extra["table_worst_minus_refit_worst"] = worst_table_excess;
    r.extra["runs"] = out;
    return r;
}

BRIDGELB_VALIDATION(
    "lubrication",
    "two IBM spheres approaching at Re 0.07-1 with the lubrication correction: force vs gap "
    "against the near-contact Stokes law ((film offset, cut-off) per tau calibrated on a = 6)",
    lubrication);
}  // namespace
