// What every law shares, generated from its params() (rheology/param.hpp): names, checks,
// JSON, description and the lattice scaling.
#include "bridgelb/rheology/law.hpp"

#include <cmath>
#include <fmt/format.h>

#include "bridgelb/core/error.hpp"
#include "bridgelb/rheology/lattice.hpp"

namespace bridgelb::rheology {

std::string law_name(const Law& law) { return law_names[law.index()]; }

std::string known_laws() {
    return join_names<Laws>();
}

std::optional<Law> find_law(const std::string& name) {
    const std::size_t i = find_name<Laws>(name);
    if (i == Laws::size) return std::nullopt;
    return with_type_at<Laws>(i, []<class L>() { return Law(L{}); });
}

Law law_by_name(const std::string& name, const std::string& key) {
    if (auto l = find_law(name)) return *l;
    throw InputError(fmt::format("{} = \"{}\" is not a known rheology law; known laws: {}", key,
                                 name, known_laws()));
}

void check(const Law& law, const std::string& where) {
    std::visit(
        [&](const auto& l) {
            using L = std::decay_t<decltype(l)>;
            for (const auto& p : L::params()) {
                const double v = l.*p.member;
                const bool positive = p.bound == Bound::positive;
                if (std::isfinite(v) && (positive ? v > 0 : v >= 0)) continue;
                const std::string unit =
                    std::string(p.unit) == "1" ? "" : std::string(" ") + p.unit;
                throw InputError(fmt::format("{}: {} needs {}{}rheology.{} {} 0{} (got {}){}",
                                             where, L::name, p.what, *p.what ? " " : "", p.key,
                                             positive ? ">" : ">=", unit, v, p.note));
            }
            if constexpr (requires { l.invalid(); }) {
                const std::string why = l.invalid();
                if (!why.empty()) throw InputError(where + ": " + why);
            }
        },
        law);
}

nlohmann::json to_json(const Law& law) {
    nlohmann::json j{{"law", law_name(law)}};
    std::visit(
        [&](const auto& l) {
            for (const auto& p : l.params()) j[p.key] = {{"value", l.*p.member}, {"unit", p.unit}};
        },
        law);
    return j;
}

std::string describe(const Law& law) {
    return std::visit(
        [&](const auto& l) {
            using L = std::decay_t<decltype(l)>;
            std::string s = std::string(L::name) + ":";
            const char* sep = " ";
            for (const auto& p : L::params()) {
                const double v = l.*p.member;
                s += fmt::format("{}{} = {:.6g}", sep, p.shown(), v);
                if (std::string(p.unit) != "1") s += fmt::format(" {}", p.unit);
                if (p.field) s += fmt::format(" ({:.4g} {})", p.field(v), p.field_unit);
                sep = ", ";
            }
            return s;
        },
        law);
}

Law to_lattice(const Law& si, double rho, double dx, double dt) {
    const double visc = dt / (rho * dx * dx);         // Pa·s -> lattice nu
    const double stress = dt * dt / (rho * dx * dx);  // Pa -> lattice stress / rho
    return std::visit(
        [&](auto l) -> Law {
            using L = std::decay_t<decltype(l)>;
            const L si_law = l;  // exponents (n) are read from the SI values
            for (const auto& p : L::params()) {
                double& v = l.*p.member;
                switch (p.dim) {
                    case Dim::none:
                        break;
                    case Dim::viscosity:
                        v *= visc;
                        break;
                    case Dim::stress:
                        v *= stress;
                        break;
                    case Dim::time:
                        v /= dt;
                        break;
                    case Dim::consistency:
                        v *= visc * std::pow(dt, 1.0 - si_law.*p.exponent);
                        break;
                }
            }
            return l;
        },
        si);
}

LatticePolicy make_policy(const Law& lattice_law, double nu_min, double nu_max, double shear_rate_floor) {
    return std::visit(
        [&](const auto& l) -> LatticePolicy {
            using L = std::decay_t<decltype(l)>;
            return LatticeViscosity<L>{l, nu_min, nu_max, shear_rate_floor};
        },
        lattice_law);
}

}  // namespace bridgelb::rheology
