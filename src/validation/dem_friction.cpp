// Validations of the tangential and rolling laws for one sphere on a plane wall (Hertz
// normal, gravity 9.81 m/s²), against rigid-body mechanics (docs/references.md §5.3 [DER]):
//  dem-sliding:     launched sliding at v0 with ω = 0 and Coulomb μ, the sphere starts to roll
//                   at v = 5v0/7 after t = 2v0/(7μg) (Itasca PFC "single ball on a flat
//                   surface" is the same test: r = 5 mm, ρ = 2500, v0 = 1 m/s, μ = 0.8).
//  dem-rolling-cdt: rolling without slip at v0, cdt torque M = μ_r F_n R: a = −(5/7) μ_r g, it
//                   stops after s = 7v0²/(10 μ_r g) at t = 7v0/(5 μ_r g) (μ_r = 0.1, v0 = 0.1:
//                   s = 7.136 mm, t = 0.1427 s). Stop = first zero crossing of ω (Ai et al.
//                   2011: the cdt torque chatters at rest).
// Tolerance 2 % (issue 4).
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "bridgelb/dem/system.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {
namespace {

using namespace bridgelb::dem;
constexpr double kR = 5e-3, kRho = 2500, kY = 1e7, kNu = 0.3, kG = 9.81;

// A sphere resting on the floor z = 0 at its static Hertz overlap.
void make_sphere(System& s, double mu, double mur, RollingLaw rolling, const Vec3& v, const Vec3& w) {
    Species sp;
    sp.name = "ball", sp.density = kRho, sp.youngs_modulus = kY, sp.poisson_ratio = kNu;
    sp.restitution = 0.5, sp.friction = mu, sp.rolling_friction = mur;
    const int a = s.add_species(sp);
    s.set_wall_material({kY, kNu});
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, rolling, CohesionLaw::None};
    s.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));
    const double m = kRho * 4.0 / 3.0 * M_PI * kR * kR * kR;
    const double ystar = 1.0 / (2 * (1 - kNu * kNu) / kY);
    const double delta = std::pow(m * kG / (4.0 / 3.0 * ystar * std::sqrt(kR)), 2.0 / 3.0);
    s.add_particle(Vec3(0, 0, kR - delta), kR, a, v, w);
}

Result sliding() {
    const double mu = 0.8, v0 = 1.0, dt = 2e-6;
    Params pr;
    pr.gravity = Vec3(0, 0, -kG);
    System s(pr);
    make_sphere(s, mu, 0, RollingLaw::None, Vec3(v0, 0, 0), Vec3::Zero());
    auto& P = s.particles();
    const std::string dir = output_dir();
    std::ofstream csv;
    if (!dir.empty()) csv.open(dir + "/dem-sliding.csv"), csv << "t_s,v_m_s,omega_R_m_s\n";
    double t_roll = NAN, v_roll = NAN;
    double prev_slip = v0, prev_t = 0, prev_v = v0;
    for (int step = 0; step < 40000; ++step) {
        s.advance(1, dt);
        const double v = P.v[0].x(), slip = v - kR * P.w[0].y();
        if (csv && step % 50 == 0) csv << fmt::format("{:.6e},{:.6e},{:.6e}\n", s.time(), v, kR * P.w[0].y());
        if (std::isnan(t_roll) && slip <= 0) {
            const double f = prev_slip / (prev_slip - slip);  // linear interpolation to slip = 0
            t_roll = prev_t + f * (s.time() - prev_t);
            v_roll = prev_v + f * (v - prev_v);
        }
        prev_slip = slip, prev_t = s.time(), prev_v = v;
    }
    const double t_ref = 2 * v0 / (7 * mu * kG), v_ref = 5 * v0 / 7;
    const double et = std::abs(t_roll - t_ref) / t_ref, ev = std::abs(v_roll - v_ref) / v_ref;
    Result r = compare("dem-sliding", "time at which rolling starts (s)", t_roll, t_ref, 0.02,
                       "rigid-body mechanics, docs/references.md §5.3 [DER]; Itasca PFC single ball on a flat surface");
    r.rel_error = std::max(et, ev);
    r.pass = std::isfinite(r.rel_error) && r.rel_error <= r.tolerance;
    r.quantity = "rolling onset time and velocity (rel_error: the larger of the two)";
    r.extra = {{"t_roll", t_roll}, {"t_roll_reference", t_ref}, {"t_error", et},
               {"v_roll", v_roll}, {"v_roll_reference", v_ref}, {"v_error", ev}, {"mu", mu}, {"v0", v0}};
    return r;
}

Result rolling_cdt() {
    const double mu = 0.8, mur = 0.1, v0 = 0.1, dt = 1e-5;
    Params pr;
    pr.gravity = Vec3(0, 0, -kG);
    System s(pr);
    make_sphere(s, mu, mur, RollingLaw::Cdt, Vec3(v0, 0, 0), Vec3(0, v0 / kR, 0));
    auto& P = s.particles();
    const std::string dir = output_dir();
    std::ofstream csv;
    if (!dir.empty()) csv.open(dir + "/dem-rolling-cdt.csv"), csv << "t_s,x_m,v_m_s,omega_rad_s\n";
    double s_stop = NAN, t_stop = NAN, prev_w = v0 / kR, prev_x = 0, prev_t = 0;
    for (int step = 0; step < 30000 && std::isnan(s_stop); ++step) {
        s.advance(1, dt);
        const double w = P.w[0].y(), x = P.x[0].x();
        if (csv && step % 20 == 0) csv << fmt::format("{:.6e},{:.6e},{:.6e},{:.6e}\n", s.time(), x, P.v[0].x(), w);
        if (w <= 0) {
            const double f = prev_w / (prev_w - w);
            s_stop = prev_x + f * (x - prev_x);
            t_stop = prev_t + f * (s.time() - prev_t);
        }
        prev_w = w, prev_x = x, prev_t = s.time();
    }
    const double s_ref = 7 * v0 * v0 / (10 * mur * kG), t_ref = 7 * v0 / (5 * mur * kG);
    Result r = compare("dem-rolling-cdt", "rolling distance to the first zero of ω (m)", s_stop, s_ref, 0.02,
                       "rigid-body mechanics with M = μ_r F_n R, docs/references.md §5.3 [DER] (LIGGGHTS rolling_model_cdt)");
    r.extra = {{"t_stop", t_stop}, {"t_stop_reference", t_ref},
               {"t_error", std::abs(t_stop - t_ref) / t_ref}, {"mu_r", mur}, {"v0", v0}};
    return r;
}

BRIDGELB_VALIDATION("dem-sliding", "DEM: sliding sphere starts to roll at 5v0/7 after 2v0/(7 mu g)", sliding);
BRIDGELB_VALIDATION("dem-rolling-cdt", "DEM: cdt rolling resistance stops a sphere after 7v0^2/(10 mu_r g)", rolling_cdt);

}  // namespace
}  // namespace bridgelb::validation
