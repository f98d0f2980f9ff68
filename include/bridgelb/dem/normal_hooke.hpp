#pragma once
// Normal law `hooke`: linear spring-dashpot (Cundall & Strack 1979, Géotechnique 29:47) with
// damping from the restitution coefficient, as in LIGGGHTS `normal_model_hooke.h`:
//   F_n = k_n δ − γ_n v_n,  γ_n = √(4 m* k_n ln²e/(ln²e + π²))   (docs/references.md §5.1),
// so e = exp(−πζ/√(1−ζ²)) and t_c = π/√(k_n/m* − γ_n²/(4m*²)) exactly.
// k_n is given, or taken from Young's modulus at a characteristic impact velocity V:
//   k_n = 16/15 √R* Y* (15 m* V²/(16 √R* Y*))^{1/5},
// which makes the maximum overlap of an impact at V equal to Hertz's. k_t = k_n, γ_t = γ_n
// unless k_t is given (LIGGGHTS defaults).
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

struct NormalHooke {
    static constexpr const char* name = "hooke";
    static constexpr const char* summary = "linear spring-dashpot, damping from restitution";
    static double stiffness(double r_eff, double m_eff, const PairCoeffs& c) {
        if (c.kn_fixed > 0) return c.kn_fixed;
        const double sr = std::sqrt(r_eff);
        return 16.0 / 15.0 * sr * c.y_star *
               std::pow(15.0 * m_eff * c.v_char * c.v_char / (16.0 * sr * c.y_star), 0.2);
    }
    static NormalResult eval(const ContactGeom& g, const PairCoeffs& c) {
        NormalResult r;
        r.kn = stiffness(g.r_eff, g.m_eff, c);
        const double l2 = c.ln_e * c.ln_e;
        const double gn = std::sqrt(4.0 * g.m_eff * r.kn * l2 / (l2 + M_PI * M_PI));
        r.kt = c.kt_fixed > 0 ? c.kt_fixed : r.kn;
        r.gt = gn;
        r.fn_el = r.kn * g.delta;
        r.fn = r.fn_el - gn * g.vn;
        if (c.clip && r.fn < 0) r.fn = 0;
        return r;
    }
    static double energy(const ContactGeom& g, const PairCoeffs& c) {
        return 0.5 * stiffness(g.r_eff, g.m_eff, c) * g.delta * g.delta;
    }
};

}  // namespace bridgelb::dem
