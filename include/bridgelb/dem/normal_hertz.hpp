#pragma once
// Normal law `hertz`: Hertz (1882) elastic repulsion with restitution-based viscous damping,
// as in LIGGGHTS `normal_model_hertz.h` (Kloss et al. 2012; damping after Tsuji et al. 1992,
// Powder Technol. 71:239, form of Antypov & Elliott / LIGGGHTS):
//   S_n = 2Y*√(R*δ), S_t = 8G*√(R*δ), k_n = 4/3 Y*√(R*δ), k_t = S_t,
//   γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*),  β = ln e/√(ln²e + π²),
//   F_n = k_n δ − γ_n v_n  (v_n < 0 approaching).
// With the force unclipped this restores the input e exactly, independently of the impact
// velocity (docs/references.md §5.2).
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

struct NormalHertz {
    static constexpr const char* name = "hertz";
    static constexpr const char* summary = "Hertz with restitution damping (LIGGGHTS)";
    static NormalResult eval(const ContactGeom& g, const PairCoeffs& c) {
        NormalResult r;
        const double sq = std::sqrt(g.r_eff * g.delta);
        // √(S_n m*) = √(2Y*) √(sq m*), √(S_t m*) = √(8G*) √(sq m*): one root for both.
        const double root = std::sqrt(sq * g.m_eff);
        const double gn = c.damp_n * root;
        r.kn = (4.0 / 3.0) * c.y_star * sq;
        r.kt = 8.0 * c.g_star * sq;
        r.gt = c.damp_t * root;
        r.fn_el = r.kn * g.delta;
        r.fn = r.fn_el - gn * g.vn;
        if (c.clip && r.fn < 0) r.fn = 0;
        return r;
    }
    /// Elastic energy stored in the contact, ∫F dδ = (2/5) k_n δ².
    static double energy(const ContactGeom& g, const PairCoeffs& c) {
        return 0.4 * (4.0 / 3.0) * c.y_star * std::sqrt(g.r_eff * g.delta) * g.delta * g.delta;
    }
};

}  // namespace bridgelb::dem
