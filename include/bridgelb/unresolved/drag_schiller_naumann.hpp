#pragma once
// Schiller & Naumann (1933), "Über die grundlegenden Berechnungen bei der
// Schwerkraftaufbereitung", Z. Ver. Dtsch. Ing. 77:318 — isolated-sphere drag
//   C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above,
// used here with the same superficial-slip convention as Di Felice (Re = ρ d ε|u_f − v|/μ,
// f = (π/8) C_d ρ d² ε² |u_f − v| (u_f − v)) but without a voidage function: it is the
// dilute-limit law, to compare against (it under-predicts drag in dense beds).
#include <cmath>
#include <numbers>

namespace bridgelb::unresolved::schiller_naumann {

inline double cd(double re) {
    return re < 1000 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
}

/// β such that f = β (u_f − v); finite as the slip vanishes (C_d Re → 24).
inline double coefficient(double d, double eps, double slip, double rho, double mu) {
    const double re = rho * d * eps * slip / mu;
    const double cdre = re < 1000 ? 24.0 * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * re;
    return std::numbers::pi / 8.0 * mu * d * eps * cdre;
}

}  // namespace bridgelb::unresolved::schiller_naumann

namespace bridgelb::unresolved {

/// The law's registry entry (unresolved/drag_law.hpp): its case-file name (unresolved.drag)
/// and β = coefficient(d, eps, slip, rho, mu) with the signature every drag law has.
struct SchillerNaumannDrag {
    static constexpr const char* name = "schiller-naumann";
    static constexpr const char* summary =
        "Schiller & Naumann (1933): isolated sphere, no voidage function";
    static double coefficient(double d, double eps, double slip, double rho, double mu) {
        return schiller_naumann::coefficient(d, eps, slip, rho, mu);
    }
};

}  // namespace bridgelb::unresolved
