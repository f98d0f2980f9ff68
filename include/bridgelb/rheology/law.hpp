#pragma once
// The table of rheology laws, chosen at run time by their case-file name
// (`rheology.law`). A law is a small struct with eta(gamma_dot); the variant below holds
// one in SI units. Kernels never see this variant: rheology/lattice.hpp turns it into a
// lattice-unit viscosity policy and std::visit calls the templated fluid step once per
// alternative, so each law gets its own specialised kernel.
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "bridgelb/rheology/bingham.hpp"
#include "bridgelb/rheology/carreau.hpp"
#include "bridgelb/rheology/herschel_bulkley.hpp"
#include "bridgelb/rheology/newtonian.hpp"
#include "bridgelb/rheology/power_law.hpp"

namespace bridgelb::rheology {

using Law = std::variant<Newtonian, PowerLaw, Bingham, HerschelBulkley, Carreau>;

/// Case-file names, in the variant's order.
inline constexpr std::array<const char*, std::variant_size_v<Law>> law_names = {
    Newtonian::name, PowerLaw::name, Bingham::name, HerschelBulkley::name, Carreau::name};

/// Name of the law held.
std::string law_name(const Law& law);

/// Apparent dynamic viscosity [Pa·s] at shear rate gamma_dot [1/s].
inline double eta(const Law& law, double gamma_dot) {
    return std::visit([&](const auto& l) { return l.eta(gamma_dot); }, law);
}
/// Shear stress [Pa] at shear rate gamma_dot [1/s].
inline double stress(const Law& law, double gamma_dot) { return eta(law, gamma_dot) * gamma_dot; }

/// Throws InputError when a parameter is outside its physical range (n <= 0, negative
/// yield stress or viscosity, eta_inf > eta0, m <= 0, non-finite values). `where` prefixes
/// the message (e.g. the case file).
void check(const Law& law, const std::string& where = "rheology");

/// The law's parameters with units, e.g. {"law":"power-law","K":{"value":..,"unit":"Pa·s^n"},..}.
nlohmann::json to_json(const Law& law);
/// One line, e.g. "power-law: K = 0.42 Pa·s^n, n = 0.55".
std::string describe(const Law& law);

}  // namespace bridgelb::rheology
