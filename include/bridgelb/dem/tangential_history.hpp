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
    static Vec3 eval(const ContactGeom&, const PairCoeffs&, const NormalResult&, Vec3&, double) {
        return Vec3::Zero();
    }
};

struct TangentialHistory {
    static constexpr const char* name = "history";
    static Vec3 eval(const ContactGeom& g, const PairCoeffs& c, const NormalResult& nr, Vec3& s,
                     double dt) {
        // Rotate the stored spring into the tangent plane, keeping its length (the contact
        // frame turns as the particles roll round each other).
        const double s2 = s.squaredNorm();
        if (s2 > 0) {
            Vec3 sp = s - s.dot(g.n) * g.n;
            const double sp2 = sp.squaredNorm();
            s = sp2 > 0 ? Vec3(sp * std::sqrt(s2 / sp2)) : Vec3::Zero();
        }
        s += g.vt * dt;
        const double fs = nr.kt * s.norm();
        const double ff = c.mu * std::abs(nr.fn);
        if (fs > ff) {
            s *= fs > 0 ? ff / fs : 0.0;
            return -nr.kt * s;
        }
        return -nr.kt * s - nr.gt * g.vt;
    }
};

}  // namespace bridgelb::dem
