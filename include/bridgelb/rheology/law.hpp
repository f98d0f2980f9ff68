#pragma once
// The registry of rheology laws, chosen at run time by their case-file name
// (`rheology.law`). A law is one header (the shape of power_law.hpp): its name, its
// parameters, one eta(gamma_dot) for double and vec8, and params() describing each parameter
// (rheology/param.hpp). `Laws` below is the registry; the variant, the names, the lookup by
// name, the case keys, the checks, JSON, description, lattice scaling and the kernel's policy
// variant (rheology/lattice.hpp) are all generated from it. Kernels never see this variant:
// rheology/lattice.hpp turns it into a lattice-unit viscosity policy and std::visit calls the
// templated fluid step once per alternative, so each law gets its own specialised kernel.
// docs/adding-a-law.md walks through adding one.
#include <array>
#include <concepts>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>

#include "bridgelb/core/type_list.hpp"
#include "bridgelb/rheology/bingham.hpp"
#include "bridgelb/rheology/carreau.hpp"
#include "bridgelb/rheology/herschel_bulkley.hpp"
#include "bridgelb/rheology/newtonian.hpp"
#include "bridgelb/rheology/power_law.hpp"

namespace bridgelb::rheology {

/// The registry: one entry per law. Its order is the variant's (and the policy variant's).
using Laws = TypeList<Newtonian, PowerLaw, Bingham, HerschelBulkley, Carreau>;

/// What every entry of Laws must have (a law that lacks one fails here, not in the kernel).
template <class L>
concept RheologyLaw = std::is_aggregate_v<L> && requires(const L& l, double g, math::vec8 v) {
    { L::name } -> std::convertible_to<const char*>;
    { l.eta(g) } -> std::same_as<double>;
    { l.eta(v) } -> std::same_as<math::vec8>;
    { L::params()[0] } -> std::convertible_to<Param<L>>;
    { L::example() } -> std::same_as<L>;
};
static_assert([]<class... L>(TypeList<L...>) { return (RheologyLaw<L> && ...); }(Laws{}),
              "every entry of rheology::Laws needs name, eta(double), eta(vec8), params() and "
              "example() (see power_law.hpp)");

using Law = variant_of<Laws>;

/// Case-file names, in the variant's order.
inline constexpr auto law_names = names_of<Laws>();

/// Name of the law held.
std::string law_name(const Law& law);
/// The registered names, "newtonian, power-law, …".
std::string known_laws();
/// The law called `name`, with its members' default values; nullopt for an unknown name.
std::optional<Law> find_law(const std::string& name);
/// Same, but an unknown name is an InputError naming `key`, the value and the known names.
Law law_by_name(const std::string& name, const std::string& key = "rheology.law");

/// Apparent dynamic viscosity [Pa·s] at shear rate gamma_dot [1/s].
inline double eta(const Law& law, double gamma_dot) {
    return std::visit([&](const auto& l) { return l.eta(gamma_dot); }, law);
}
/// Shear stress [Pa] at shear rate gamma_dot [1/s].
inline double stress(const Law& law, double gamma_dot) { return eta(law, gamma_dot) * gamma_dot; }

/// Throws InputError when a parameter is outside its physical range (each parameter's
/// Bound, non-finite values, and the law's own invalid() where it has one, e.g. Carreau's
/// eta_inf > eta0 while thinning). `where` prefixes the message (e.g. the case file).
void check(const Law& law, const std::string& where = "rheology");

/// The law's parameters with units, e.g. {"law":"power-law","K":{"value":..,"unit":"Pa·s^n"},..}.
nlohmann::json to_json(const Law& law);
/// One line, e.g. "power-law: K = 0.42 Pa·s^n, n = 0.55".
std::string describe(const Law& law);

}  // namespace bridgelb::rheology
