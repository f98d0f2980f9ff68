#pragma once
// Rolling law `cdt`: constant directional torque (Ai, Chen, Rotter & Ooi 2011, Powder
// Technol. 206:269, "model A"; the reference study's Eq. (12); LIGGGHTS `rolling_model_cdt.h`):
//   M_r = −μ_r k_n δ R* ω_r/|ω_r|,   ω_r = (ω_i − ω_j) without its component along n,
// with the elastic normal force k_n δ only (LIGGGHTS), R* = R_i at a wall. Known artefact: the
// torque reverses with ω_r, so a sphere at rest chatters (Ai et al. 2011). `none` gives no
// rolling resistance.
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

struct RollingNone {
    static constexpr const char* name = "none";
    static constexpr const char* summary = "no rolling resistance";
    static Vec3 eval(const ContactGeom&, const PairCoeffs&, const NormalResult&, Vec3&, double) {
        return Vec3::Zero();
    }
};

struct RollingCdt {
    static constexpr const char* name = "cdt";
    static constexpr const char* summary = "constant directional torque (Eq. 12)";
    static Vec3 eval(const ContactGeom& g, const PairCoeffs& c, const NormalResult& nr, Vec3&,
                     double) {
        const Vec3 wr = g.w_rel - g.w_rel.dot(g.n) * g.n;
        const double w = wr.norm();
        if (w <= 0) return Vec3::Zero();
        return (-c.mu_r * nr.fn_el * g.r_eff / w) * wr;
    }
};

}  // namespace bridgelb::dem
