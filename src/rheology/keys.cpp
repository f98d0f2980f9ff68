// Case-file keys of the [rheology] section. Values are SI; the Fann dial readings are degrees.
#include <fmt/format.h>

#include "bridgelb/config/schema.hpp"
#include "bridgelb/rheology/fann.hpp"
#include "bridgelb/rheology/law.hpp"
#include "bridgelb/rheology/mapping.hpp"

namespace bridgelb::rheology {
namespace {
using namespace bridgelb::config;
constexpr double inf = std::numeric_limits<double>::infinity();

Key positive(Key k) {
    k.min = 0, k.min_exclusive = true;
    return k;
}

void add_keys(Schema& s) {
    s.add(string_key("rheology.law",
                     "rheology law of the mud: newtonian, power-law (K, n), bingham (pv, yp), herschel-bulkley "
                     "(tau0, K, n) or carreau (eta0, eta_inf, lambda, n)",
                     std::string("newtonian"), {law_names.begin(), law_names.end()}));
    s.add(positive(real_key("rheology.mu", "Pa·s",
                            "newtonian: dynamic viscosity (when absent, fitted from rheology.fann)", std::nullopt)));
    s.add(positive(real_key("rheology.K", "Pa·s^n", "power-law / herschel-bulkley: consistency index K",
                            std::nullopt)));
    s.add(positive(real_key("rheology.n", "1",
                            "power-law / herschel-bulkley / carreau: flow index n (< 1 shear-thinning)",
                            std::nullopt)));
    s.add(positive(real_key("rheology.pv", "Pa·s", "bingham: plastic viscosity PV (1 cP = 1e-3 Pa·s)",
                            std::nullopt)));
    s.add(real_key("rheology.yp", "Pa", "bingham: yield point YP (1 lb/100ft² = 0.4788 Pa)", std::nullopt, 0.0));
    s.add(real_key("rheology.tau0", "Pa", "herschel-bulkley: yield stress tau0", std::nullopt, 0.0));
    s.add(positive(real_key("rheology.papanastasiou_m", "s",
                            "bingham / herschel-bulkley: Papanastasiou regularisation parameter m; the stress "
                            "is tau0 (1 - exp(-m gamma_dot)) + ..., larger m is closer to a true yield stress",
                            100.0)));
    s.add(positive(real_key("rheology.eta0", "Pa·s", "carreau: zero-shear viscosity", std::nullopt)));
    s.add(real_key("rheology.eta_inf", "Pa·s", "carreau: infinite-shear viscosity", std::nullopt, 0.0));
    s.add(real_key("rheology.lambda", "s", "carreau: time constant lambda", std::nullopt, 0.0));
    for (int rpm : kFannSpeeds)
        s.add(real_key(fmt::format("rheology.fann.rpm{}", rpm), "°",
                       fmt::format("Fann (R1-B1-F1) dial reading at {} rpm (gamma_dot = {:.4g} 1/s); give at "
                                   "least two, the law is fitted to them",
                                   rpm, rpm * kFannShearRatePerRpm),
                       std::nullopt, 0.0));
    const ShearRange r;
    s.add(positive(real_key("rheology.shear_rate_min", "1/s",
                            "lowest shear rate the flow must resolve unclamped; the converter refuses a mud "
                            "whose viscosity here gives tau outside [tau_min, tau_max] (default: 3 rpm)",
                            r.lo)));
    s.add(positive(real_key("rheology.shear_rate_max", "1/s",
                            "highest shear rate the flow must resolve unclamped (default: 600 rpm)", r.hi)));
    const ClampSettings c;
    {
        Key k = real_key("rheology.tau_min", "1",
                         "lowest lattice relaxation time allowed for the local viscosity; also the lower "
                         "viscosity clamp unless rheology.nu_min is given",
                         c.tau_min, 0.5, inf);
        k.min_exclusive = true;
        s.add(k);
    }
    {
        Key k = real_key("rheology.tau_max", "1",
                         "highest lattice relaxation time allowed for the local viscosity; also the upper "
                         "viscosity clamp unless rheology.nu_max is given",
                         c.tau_max, 0.5, inf);
        k.min_exclusive = true;
        s.add(k);
    }
    s.add(positive(real_key("rheology.nu_min", "m²/s",
                            "lower clamp of the kinematic viscosity (default: from rheology.tau_min)",
                            std::nullopt)));
    s.add(positive(real_key("rheology.nu_max", "m²/s",
                            "upper clamp of the kinematic viscosity (default: from rheology.tau_max); caps "
                            "the viscosity of the unsheared core and of unyielded plugs",
                            std::nullopt)));
    s.add(positive(real_key("rheology.shear_rate_floor", "1/s",
                            "shear rates below this are raised to it before the law is evaluated, so a fluid "
                            "at rest has a defined viscosity",
                            c.shear_rate_floor_si)));
}
}  // namespace
BRIDGELB_SCHEMA(add_keys);
}  // namespace bridgelb::rheology
