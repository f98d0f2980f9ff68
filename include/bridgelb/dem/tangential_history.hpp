#pragma once
// Tangential law `history`: a tangential spring whose elongation is kept for the life of the
// contact, with viscous damping, capped by Coulomb friction (Cundall & Strack 1979; the
// reference study's Eqs. (3)–(4); LIGGGHTS `tangential_model_history.h`):
//   s ← s projected onto the current tangent plane (length kept) + v_t Δt,
//   F_t = −k_t s − γ_t v_t;  if k_t|s| > μ|F_n|:  s ← s μ|F_n|/(k_t|s|),  F_t = −k_t s.
// F_n here is the normal law's contact force (elastic + damping), without cohesion.
// `none` gives frictionless contacts.
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

struct TangentialNone {
    static constexpr const char* name = "none";
    static constexpr const char* summary = "frictionless";
    static Vec3 eval(const ContactGeom&, const PairCoeffs&, const NormalResult&, Vec3&, double) {
        return Vec3::Zero();
    }
};

struct TangentialHistory {
    static constexpr const char* name = "history";
    static constexpr const char* summary = "spring with history, Coulomb cap";
    static Vec3 eval(const ContactGeom& g, const PairCoeffs& c, const NormalResult& nr, Vec3& s,
                     double dt) {
        // Rotate the stored spring into the tangent plane, keeping its length (the contact
        // frame turns as the particles roll round each other).
        const double s2 = s.squaredNorm();
        if (s2 > 0) {
            const double sn = s.dot(g.n);
            const Vec3 sp = s - sn * g.n;
            const double sp2 = sp.squaredNorm();
            // Length-keeping factor √(s2/sp2) = 1/√(1 − t), t = sn²/s2. The frame turns by
            // ~ω Δt per step, so t is tiny and the series 1 + t/2 + 3t²/8 (next term
            // 5t³/16 < 4e-19 for t < 1e-6) is exact to round-off without a square root.
            const double t = sn * sn / s2;
            const double k = t < 1e-6 ? 1.0 + t * (0.5 + 0.375 * t) : std::sqrt(s2 / sp2);
            s = sp2 > 0 ? Vec3(sp * k) : Vec3::Zero();
        }
        s += g.vt * dt;
        const double ss = s.squaredNorm();
        const double ff = c.mu * std::abs(nr.fn);
        if (nr.kt * nr.kt * ss > ff * ff) {  // sliding (compared squared: no root when stuck)
            s *= ff / (nr.kt * std::sqrt(ss));
            return -nr.kt * s;
        }
        return -nr.kt * s - nr.gt * g.vt;
    }
};

}  // namespace bridgelb::dem
