#pragma once
// What a rheology law says about each of its parameters, so that the code around the laws
// (case keys, reading a case, checks, JSON, the one-line description, the lattice scaling)
// is written once for all of them. A law lists its parameters, in its members' order, from
//   static constexpr std::array<Param<L>, N> params();
// (see power_law.hpp for the shape).
//
// Case keys: parameter `key` is the case-file key rheology.<key>. Several laws may take the
// same key (K, n, papanastasiou_m); the key is then described once, with the help of the
// first law in the registry that takes it, prefixed by the names of all of them
// ("power-law / herschel-bulkley: consistency index K"); unit, bound and default must agree
// (tests/unit/test_law_registries.cpp checks it).
#include <optional>

namespace bridgelb::rheology {

/// How a parameter changes from SI to lattice units (rheology/lattice.hpp):
enum class Dim {
    none,         ///< dimensionless (n)
    viscosity,    ///< Pa·s      → · dt/(rho dx²)
    stress,       ///< Pa        → · dt²/(rho dx²)
    time,         ///< s         → / dt
    consistency,  ///< Pa·s^n    → · dt/(rho dx²) · dt^(1−n), n the law's member `exponent`
};

/// The physical range a parameter is checked against (finite, and > 0 or >= 0).
enum class Bound { positive, non_negative };

template <class L>
struct Param {
    const char* key;    ///< case-file key rheology.<key>, and the name in to_json
    double L::*member;  ///< where the value lives
    const char* unit;   ///< SI unit ("1" for dimensionless)
    Dim dim;
    Bound bound;
    const char* help;  ///< schema help, without the law names
    /// In the check's message, "<law> needs <what> rheology.<key> > 0 <unit> (got …)<note>".
    const char* what = "";
    const char* note = "";
    /// The key's default; a parameter with one need not be given (papanastasiou_m), one
    /// without must be given unless the law is fitted to Fann readings.
    std::optional<double> def = std::nullopt;
    /// describe(): the label (default: key) and, optionally, the value in field units too.
    const char* label = nullptr;
    double (*field)(double) = nullptr;
    const char* field_unit = nullptr;
    /// Dim::consistency: the flow index n of the power K multiplies.
    double L::*exponent = nullptr;

    constexpr const char* shown() const { return label ? label : key; }
};

}  // namespace bridgelb::rheology
