#pragma once
// Rolling law `epsd`: elastic-plastic spring-dashpot rolling resistance (Ai, Chen, Rotter &
// Ooi 2011, Powder Technol. 206:269, "model C"; Iwashita & Oda 1998). A rolling spring torque
// M_k accumulates the relative rolling rotation and is capped at full mobilisation:
//   k_r = 2.25 k_n μ_r² R*²,                       (Ai et al. 2011)
//   M_k ← M_k (in the tangent plane) − k_r ω_r Δt,  |M_k| ≤ M_m = μ_r R* k_n δ,
//   M_d = −η_r 2√(I_r k_r) ω_r while |M_k| < M_m, 0 at full mobilisation,
//   I_r = 1/(1/(I_i + m_i R_i²) + 1/(I_j + m_j R_j²)).
// Unlike cdt, a sphere at rest does not chatter.
#include "bridgelb/dem/contact.hpp"

namespace bridgelb::dem {

struct RollingEpsd {
    static constexpr const char* name = "epsd";
    static constexpr const char* summary = "elastic-plastic spring-dashpot (Ai et al. 2011)";
    /// The kernel fills ContactGeom::ieff (the equivalent rolling inertia) for this law only.
    static constexpr bool needs_rolling_inertia = true;
    static Vec3 eval(const ContactGeom& g, const PairCoeffs& c, const NormalResult& nr, Vec3& mk,
                     double dt) {
        const Vec3 wr = g.w_rel - g.w_rel.dot(g.n) * g.n;
        const double kr = 2.25 * nr.kn * c.mu_r * c.mu_r * g.r_eff * g.r_eff;
        const double m2 = mk.squaredNorm();
        if (m2 > 0) {
            Vec3 mp = mk - mk.dot(g.n) * g.n;
            const double mp2 = mp.squaredNorm();
            mk = mp2 > 0 ? Vec3(mp * std::sqrt(m2 / mp2)) : Vec3::Zero();
        }
        mk -= kr * dt * wr;
        const double mm = c.mu_r * g.r_eff * nr.fn_el;
        const double m = mk.norm();
        if (m >= mm) {
            mk *= m > 0 ? mm / m : 0.0;
            return mk;
        }
        return mk - c.eta_r * 2.0 * std::sqrt(g.ieff * kr) * wr;
    }
};

}  // namespace bridgelb::dem
