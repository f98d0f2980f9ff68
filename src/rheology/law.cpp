#include "bridgelb/rheology/law.hpp"

#include <cmath>
#include <fmt/format.h>

#include "bridgelb/core/error.hpp"
#include "bridgelb/rheology/lattice.hpp"

namespace bridgelb::rheology {

std::string law_name(const Law& law) { return law_names[law.index()]; }

namespace {
void require(bool ok, const std::string& where, const std::string& what) {
    if (!ok) throw InputError(where + ": " + what);
}
bool finite(double x) { return std::isfinite(x); }
void check_n(double n, const std::string& where, const char* law) {
    require(finite(n) && n > 0, where,
            fmt::format("{} needs a flow index n > 0 (got rheology.n = {}); n < 1 is shear-thinning, "
                        "typical muds have n = 0.3–0.9", law, n));
}
void check_m(double m, const std::string& where) {
    require(finite(m) && m > 0, where,
            fmt::format("the Papanastasiou parameter rheology.papanastasiou_m must be > 0 s (got {})", m));
}
}  // namespace

void check(const Law& law, const std::string& where) {
    std::visit(
        [&](const auto& l) {
            using L = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<L, Newtonian>) {
                require(finite(l.mu) && l.mu > 0, where,
                        fmt::format("newtonian needs a viscosity rheology.mu > 0 Pa·s (got {})", l.mu));
            } else if constexpr (std::is_same_v<L, PowerLaw>) {
                check_n(l.n, where, "power-law");
                require(finite(l.K) && l.K > 0, where,
                        fmt::format("power-law needs a consistency rheology.K > 0 Pa·s^n (got {})", l.K));
            } else if constexpr (std::is_same_v<L, Bingham>) {
                require(finite(l.pv) && l.pv > 0, where,
                        fmt::format("bingham needs a plastic viscosity rheology.pv > 0 Pa·s (got {})", l.pv));
                require(finite(l.yp) && l.yp >= 0, where,
                        fmt::format("bingham needs a yield point rheology.yp >= 0 Pa; a negative yield "
                                    "stress is not physical (got {})", l.yp));
                check_m(l.m, where);
            } else if constexpr (std::is_same_v<L, HerschelBulkley>) {
                check_n(l.n, where, "herschel-bulkley");
                require(finite(l.K) && l.K > 0, where,
                        fmt::format("herschel-bulkley needs a consistency rheology.K > 0 Pa·s^n (got {})", l.K));
                require(finite(l.tau0) && l.tau0 >= 0, where,
                        fmt::format("herschel-bulkley needs a yield stress rheology.tau0 >= 0 Pa; a "
                                    "negative yield stress is not physical (got {})", l.tau0));
                check_m(l.m, where);
            } else {
                check_n(l.n, where, "carreau");
                require(finite(l.eta0) && l.eta0 > 0, where,
                        fmt::format("carreau needs rheology.eta0 > 0 Pa·s (got {})", l.eta0));
                require(finite(l.eta_inf) && l.eta_inf >= 0, where,
                        fmt::format("carreau needs rheology.eta_inf >= 0 Pa·s (got {})", l.eta_inf));
                require(finite(l.lambda) && l.lambda >= 0, where,
                        fmt::format("carreau needs rheology.lambda >= 0 s (got {})", l.lambda));
                require(l.n > 1 ? l.eta_inf >= l.eta0 : l.eta_inf <= l.eta0, where,
                        fmt::format("carreau with n = {} needs eta_inf {} eta0 (got eta0 = {}, eta_inf = {})",
                                    l.n, l.n > 1 ? ">=" : "<=", l.eta0, l.eta_inf));
            }
        },
        law);
}

nlohmann::json to_json(const Law& law) {
    nlohmann::json j{{"law", law_name(law)}};
    auto p = [&](const char* k, double v, const char* unit) { j[k] = {{"value", v}, {"unit", unit}}; };
    std::visit(
        [&](const auto& l) {
            using L = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<L, Newtonian>) {
                p("mu", l.mu, "Pa·s");
            } else if constexpr (std::is_same_v<L, PowerLaw>) {
                p("K", l.K, "Pa·s^n"), p("n", l.n, "1");
            } else if constexpr (std::is_same_v<L, Bingham>) {
                p("pv", l.pv, "Pa·s"), p("yp", l.yp, "Pa"), p("papanastasiou_m", l.m, "s");
            } else if constexpr (std::is_same_v<L, HerschelBulkley>) {
                p("tau0", l.tau0, "Pa"), p("K", l.K, "Pa·s^n"), p("n", l.n, "1"), p("papanastasiou_m", l.m, "s");
            } else {
                p("eta0", l.eta0, "Pa·s"), p("eta_inf", l.eta_inf, "Pa·s"), p("lambda", l.lambda, "s"),
                    p("n", l.n, "1");
            }
        },
        law);
    return j;
}

std::string describe(const Law& law) {
    return std::visit(
        [&](const auto& l) -> std::string {
            using L = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<L, Newtonian>) {
                return fmt::format("newtonian: mu = {:.6g} Pa·s", l.mu);
            } else if constexpr (std::is_same_v<L, PowerLaw>) {
                return fmt::format("power-law: K = {:.6g} Pa·s^n, n = {:.6g}", l.K, l.n);
            } else if constexpr (std::is_same_v<L, Bingham>) {
                return fmt::format("bingham: PV = {:.6g} Pa·s ({:.4g} cP), YP = {:.6g} Pa ({:.4g} lb/100ft²), "
                                   "Papanastasiou m = {:.6g} s",
                                   l.pv, l.pv * 1e3, l.yp, l.yp / 0.47880259, l.m);
            } else if constexpr (std::is_same_v<L, HerschelBulkley>) {
                return fmt::format("herschel-bulkley: tau0 = {:.6g} Pa, K = {:.6g} Pa·s^n, n = {:.6g}, "
                                   "Papanastasiou m = {:.6g} s",
                                   l.tau0, l.K, l.n, l.m);
            } else {
                return fmt::format("carreau: eta0 = {:.6g} Pa·s, eta_inf = {:.6g} Pa·s, lambda = {:.6g} s, n = {:.6g}",
                                   l.eta0, l.eta_inf, l.lambda, l.n);
            }
        },
        law);
}

Law to_lattice(const Law& si, double rho, double dx, double dt) {
    const double visc = dt / (rho * dx * dx);       // Pa·s -> lattice nu
    const double stress = dt * dt / (rho * dx * dx);  // Pa -> lattice stress / rho
    return std::visit(
        [&](auto l) -> Law {
            using L = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<L, Newtonian>) {
                l.mu *= visc;
            } else if constexpr (std::is_same_v<L, PowerLaw>) {
                l.K *= visc * std::pow(dt, 1.0 - l.n);
            } else if constexpr (std::is_same_v<L, Bingham>) {
                l.pv *= visc, l.yp *= stress, l.m /= dt;
            } else if constexpr (std::is_same_v<L, HerschelBulkley>) {
                l.K *= visc * std::pow(dt, 1.0 - l.n), l.tau0 *= stress, l.m /= dt;
            } else {
                l.eta0 *= visc, l.eta_inf *= visc, l.lambda /= dt;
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
