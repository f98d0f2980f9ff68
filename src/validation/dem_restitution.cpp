// Validation: head-on impacts (two spheres, and a sphere on a plane wall) with the `hooke`
// and `hertz` normal laws. Measured restitution and contact time against
//   hooke: the exact linear spring-dashpot solution, e = exp(−πζ/√(1−ζ²)), t_c = π/ω_d;
//          with the force clipped at zero, e_F and t_F of the same ODE (Schwager & Pöschel
//          2007), tabulated in docs/references.md §5.1 [DER];
//   hertz: LIGGGHTS damping restores e exactly (unclipped); clipped values and the damped
//          contact time t/t_c,el from RK4 integration of the same law, docs/references.md §5.2 [DER];
//          elastic contact time t_c = 2.868 (m*²/(R* Y*² v))^{1/5} (Hertz 1882; Johnson 1985).
// Tolerance 1 % on every e and t_c (issue 4). dt = t_c/4000: the damping uses the half-step velocity (first order in dt).
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "bridgelb/dem/normal_hooke.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {
namespace {

using namespace bridgelb::dem;

struct RefRow {
    double e, e_clipped, tF_omega0, hertz_tc_ratio, hertz_e_clipped;
};
// docs/references.md §5.1 (hooke: e_actual_if_force_clipped, t_F ω0) and §5.2 (hertz: measured e with
// limitForce on, t_contact/t_c_elastic), rows e = 0.1, 0.5, 0.9.
constexpr RefRow kRef[] = {
    {0.1, 0.25273, 2.32669, 1.5108, 0.2527},
    {0.5, 0.55028, 2.77239, 1.0935, 0.5503},
    {0.9, 0.90203, 3.07627, 1.0112, 0.9020},
};

constexpr double kY = 1e7, kNu = 0.3, kR = 1e-3, kRho = 2500, kV = 1.0;

struct Impact {
    double e = 0, t_overlap = 0, t_force = 0;
    std::vector<std::array<double, 3>> series;  // t, δ, F_n
};

Impact run_impact(NormalLaw law, bool wall, double e, bool clip, double dt_guess, bool keep_series) {
    Params pr;
    pr.gravity.setZero();
    System s(pr);
    Species sp;
    sp.name = "grain", sp.density = kRho, sp.youngs_modulus = kY, sp.poisson_ratio = kNu;
    sp.restitution = e, sp.friction = 0;
    const int a = s.add_species(sp);
    s.set_wall_material({kY, kNu});
    PairSpec ps;
    ps.laws = {law, TangentialLaw::None, RollingLaw::None, CohesionLaw::None};
    ps.clip_normal_force = clip;
    ps.v_char = kV;
    s.default_pair() = ps;
    const double dt = dt_guess;
    const double gap = 5 * kV * dt;
    if (wall) {
        s.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));  // fluid z ≥ 0
        s.add_particle(Vec3(0, 0, kR + gap), kR, a, Vec3(0, 0, -kV));
    } else {
        s.add_particle(Vec3(-kR - gap / 2, 0, 0), kR, a, Vec3(kV / 2, 0, 0));
        s.add_particle(Vec3(kR + gap / 2, 0, 0), kR, a, Vec3(-kV / 2, 0, 0));
    }
    Impact out;
    bool started = false;
    long n_overlap = 0, n_force = 0;
    auto& P = s.particles();
    for (long step = 0; step < 100000; ++step) {
        s.advance(1, dt);
        const double delta = wall ? kR - P.x[0].z() : 2 * kR - (P.x[1] - P.x[0]).norm();
        const double fn = wall ? P.f[0].z() : -P.f[0].x();
        if (delta > 0) started = true, ++n_overlap;
        if (delta > 0 && fn != 0) ++n_force;
        if (keep_series && (started || step % 10 == 0)) out.series.push_back({s.time(), delta, fn});
        if (started && delta <= 0) break;
    }
    const double vrel = wall ? P.v[0].z() : P.v[1].x() - P.v[0].x();
    out.e = vrel / kV;
    // Steps counted after each full step: the contact interval is resolved to ±dt.
    out.t_overlap = n_overlap * dt, out.t_force = n_force * dt;
    return out;
}

Result run_case(NormalLaw law) {
    const bool hertz = law == NormalLaw::Hertz;
    const std::string name = hertz ? "dem-restitution-hertz" : "dem-restitution-hooke";
    nlohmann::json rows = nlohmann::json::array();
    double worst = 0;
    std::string worst_what;
    std::ofstream csv;
    const std::string dir = output_dir();
    if (!dir.empty()) {
        csv.open(dir + "/" + name + ".csv");
        csv << "config,clip,e_input,e_measured,e_reference,t_contact_measured,t_contact_reference\n";
    }
    const double m = kRho * 4.0 / 3.0 * M_PI * kR * kR * kR;
    const double ystar = 1.0 / (2 * (1 - kNu * kNu) / kY);
    for (int wall = 0; wall < 2; ++wall) {
        const double meff = wall ? m : m / 2, reff = wall ? kR : kR / 2;
        const double tc_el = 2.868 * std::pow(meff * meff / (reff * ystar * ystar * kV), 0.2);
        PairCoeffs pc;
        pc.y_star = ystar, pc.v_char = kV;
        const double kn = NormalHooke::stiffness(reff, meff, pc);
        const double omega0 = std::sqrt(kn / meff);
        const double dt = (hertz ? tc_el : M_PI / omega0) / 4000;
        auto check = [&](double meas, double ref, const std::string& what) {
            const double err = std::abs(meas - ref) / ref;
            if (err > worst) worst = err, worst_what = what;
            return err;
        };
        if (hertz) {  // elastic contact time, the analytic Hertz result
            Impact im = run_impact(law, wall, 1.0, false, dt, false);
            const double err = check(im.t_overlap, tc_el, "elastic t_c");
            rows.push_back({{"config", wall ? "wall" : "pair"}, {"clip", false}, {"e_input", 1.0},
                            {"e_measured", im.e}, {"t_contact", im.t_overlap}, {"t_reference", tc_el},
                            {"t_error", err}});
            if (csv) csv << fmt::format("{},0,1,{:.6f},1,{:.6e},{:.6e}\n", wall ? "wall" : "pair", im.e, im.t_overlap, tc_el);
        }
        for (const RefRow& rr : kRef) {
            for (int clip = 0; clip < 2; ++clip) {
                const bool keep = !dir.empty() && rr.e == 0.5 && !wall;
                Impact im = run_impact(law, wall, rr.e, clip, dt, keep);
                double e_ref, t_ref, t_meas;
                const double zeta = -std::log(rr.e) / std::sqrt(M_PI * M_PI + std::log(rr.e) * std::log(rr.e));
                if (hertz) {
                    e_ref = clip ? rr.hertz_e_clipped : rr.e;
                    t_ref = clip ? 0 : rr.hertz_tc_ratio * tc_el;  // no clipped t reference
                    t_meas = im.t_overlap;
                } else {
                    e_ref = clip ? rr.e_clipped : rr.e;
                    t_ref = clip ? rr.tF_omega0 / omega0 : M_PI / (omega0 * std::sqrt(1 - zeta * zeta));
                    t_meas = clip ? im.t_force : im.t_overlap;
                }
                const std::string tag = fmt::format("{} e={} clip={}", wall ? "wall" : "pair", rr.e, clip);
                const double ee = check(im.e, e_ref, tag + " e");
                const double te = t_ref > 0 ? check(t_meas, t_ref, tag + " t_c") : 0.0;
                rows.push_back({{"config", wall ? "wall" : "pair"}, {"clip", bool(clip)}, {"e_input", rr.e},
                                {"e_measured", im.e}, {"e_reference", e_ref}, {"e_error", ee},
                                {"t_contact", t_meas}, {"t_reference", t_ref}, {"t_error", te}});
                if (csv)
                    csv << fmt::format("{},{},{},{:.6f},{:.6f},{:.6e},{:.6e}\n", wall ? "wall" : "pair", clip,
                                       rr.e, im.e, e_ref, t_meas, t_ref);
                if (keep) {
                    std::ofstream ts(dir + "/" + name + fmt::format("-series-clip{}.csv", clip));
                    ts << "t_s,overlap_m,normal_force_N\n";
                    for (auto& r : im.series) ts << fmt::format("{:.6e},{:.6e},{:.6e}\n", r[0], r[1], r[2]);
                }
            }
        }
    }
    Result r;
    r.name = name;
    r.quantity = "largest relative error of restitution and contact time (pair + wall, e = 0.1/0.5/0.9, clipped and not)";
    r.value = worst;
    r.reference = 0;
    r.rel_error = worst;
    r.tolerance = 0.01;
    r.pass = std::isfinite(worst) && worst <= r.tolerance;
    r.source = hertz ? "Hertz 1882 / LIGGGHTS normal_model_hertz; docs/references.md §5.2 [DER] clipped e and damped t_c"
                     : "exact linear spring-dashpot solution; docs/references.md §5.1 [DER] (Schwager & Pöschel 2007 clipped e_F, t_F)";
    r.extra["impacts"] = rows;
    r.extra["worst"] = worst_what;
    return r;
}

BRIDGELB_VALIDATION("dem-restitution-hooke", "DEM hooke: pair and wall impact restitution and contact time",
                    [] { return run_case(NormalLaw::Hooke); });
BRIDGELB_VALIDATION("dem-restitution-hertz", "DEM hertz: pair and wall impact restitution and contact time",
                    [] { return run_case(NormalLaw::Hertz); });

}  // namespace
}  // namespace bridgelb::validation
