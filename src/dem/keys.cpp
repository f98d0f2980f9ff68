// Case-file keys of the DEM ([dem], [dem.wall], [[dem.species]], [[dem.pair]], [dem.insert],
// [dem.inject]). Contact-law names are free text here and checked against the one law
// registry (dem/laws.hpp) when the system is set up, so the error lists the known laws; the
// keys' help lists them from the same registry.
#include "bridgelb/config/schema.hpp"
#include "bridgelb/dem/laws.hpp"

namespace bridgelb::dem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using namespace bridgelb::config;

Key names_key(std::string path, std::string help) {
    Key k;
    k.path = std::move(path), k.type = Type::StringArray, k.help = std::move(help);
    return k;
}

Key excl_min(Key k) {
    k.min_exclusive = true;
    return k;
}

void add_dem_keys(Schema& s) {
    s.add(excl_min(real_key("dem.dt", "s", "DEM time step; refused above 0.2 × the Rayleigh time unless dem.dt_override", 1e-6, 0, kInf)));
    s.add(bool_key("dem.dt_override", "accept a DEM time step above 0.2 × the Rayleigh time (unsafe: contacts may be under-resolved)", false));
    s.add(real_key("dem.end_time", "s", "simulated time of a dry DEM run", 0.1, 0, kInf));
    s.add(real_key("dem.output_interval", "s", "time between particle/contact VTK files and energy CSV rows", 0.01, 0, kInf));
    s.add(vec3_key("dem.gravity", "m/s²", "gravity for the DEM (default: geometry.gravity)", std::nullopt));
    s.add(bool_key("dem.clip_normal_force", "clip the normal contact force (elastic + damping) at zero, so contacts never pull (cohesion is added after)", false));
    s.add(real_key("dem.skin", "m", "Verlet skin of the pair list (0: half the smallest radius)", 0.0, 0, kInf));
    s.add(bool_key("dem.pair_contacts", "false: grains pass through one another (no grain-grain contacts; walls still act), a contact-free suspension such as hindered settling in a periodic box", true));
    s.add(real_key("dem.v_char", "m/s", "characteristic impact speed: hooke stiffness from Young's modulus and the reported Hertz time", 1.0, 0, kInf));
    s.add(int_key("dem.seed", "random seed of insertion and injection", 1, 0, 9.2e18));
    s.add(string_key("dem.walls", "wall surfaces: the scene's fluid shape, or the six planes of the domain box", "scene", {"scene", "box_planes"}));
    s.add(bool_key("dem.remove_outside", "remove particles whose centre leaves the domain box (outlets)", true));
    s.add(string_key("dem.normal",
                     "default normal law of every pair (" + known_laws("normal", " | ") + ")",
                     "hertz"));
    s.add(string_key("dem.tangential",
                     "default tangential law (" + known_laws("tangential", " | ") + ")",
                     "history"));
    s.add(string_key("dem.rolling", "default rolling law (" + known_laws("rolling", " | ") + ")",
                     "cdt"));
    s.add(string_key("dem.cohesion", "default cohesion law (" + known_laws("cohesion", " | ") + ")",
                     "sjkr"));

    s.add(real_key("dem.similarity.softening", "1",
                   "similarity rule: divide every Young's modulus (species and walls) by this "
                   "factor s >= 1, so the "
                   "DEM step may grow by sqrt(s); the sJKR cohesion follows dem.similarity.keep "
                   "(docs/theory/study.md §8)",
                   1.0, 1, kInf));
    s.add(string_key("dem.similarity.keep",
                     "what the softened contacts keep: pull-off (cohesion x s^(-2/3): every "
                     "cohesive force, the overlaps "
                     "grow by s^(2/3), refused past delta_eq/d = 0.01) | overlap (cohesion / s: "
                     "the cohesive equilibrium "
                     "overlap delta_eq/d, the cohesive forces fall by s)",
                     "pull-off", {"pull-off", "overlap"}));

    s.add(real_key("dem.wall.youngs_modulus", "Pa", "Young's modulus of the walls", 1e9, 0, kInf));
    s.add(real_key("dem.wall.poisson_ratio", "1", "Poisson ratio of the walls", 0.3, -1, 0.5));

    const std::string p = "dem.species[].";
    Key name = string_key(p + "name", "species name, used by [[dem.pair]], [dem.insert] and [dem.inject]", std::nullopt);
    name.required = true;
    s.add(name);
    Key rho = real_key(p + "density", "kg/m³", "particle material density", std::nullopt);
    rho.required = true;
    s.add(rho);
    Key y = real_key(p + "youngs_modulus", "Pa", "Young's modulus (must be > 0)", std::nullopt);
    y.required = true;
    s.add(y);
    s.add(real_key(p + "poisson_ratio", "1", "Poisson ratio", 0.3));
    s.add(real_key(p + "restitution", "1", "coefficient of restitution, in (0, 1]", 0.5));
    s.add(real_key(p + "friction", "1", "sliding friction coefficient μ", 0.5, 0, kInf));
    s.add(real_key(p + "rolling_friction", "1", "rolling friction coefficient μ_r", 0.0, 0, kInf));
    s.add(real_key(p + "cohesion", "J/m³", "cohesion energy density k of sjkr (Lee et al. 2022: 1e6)", 0.0, 0, kInf));
    s.add(bool_key(p + "expandable", "shape-memory polymer: grows from the programmed to the recovered diameter after activation", false));
    s.add(real_key(p + "expansion_ratio", "1", "recovered/programmed diameter", 1.0, 0, kInf));
    s.add(string_key(p + "activation", "what activates expansion: a time, or the grain's temperature reaching activation_temperature (needs thermal.enabled = true)", "time", {"time", "temperature"}));
    s.add(positive_key(p + "heat_capacity", "J/(kg K)", "specific heat capacity of the grain material, for its lumped-capacitance heating by the mud (thermal.enabled; SMP ~1500, calcium carbonate ~850)", 1500.0));
    s.add(real_key(p + "activation_time", "s", "activation time (activation = \"time\")", 0.0, 0, kInf));
    s.add(real_key(p + "activation_temperature", "K", "activation temperature, needs a temperature field (SMP of Lee et al. 2022: 300 °F = 422 K)", 422.0, 0, kInf));
    s.add(string_key(p + "expansion_law", "diameter growth after activation: linear ramp or exponential approach", "exponential", {"linear", "exponential"}));
    s.add(real_key(p + "expansion_time", "s", "ramp length (linear) or time constant (exponential) of the growth", 1e-3, 0, kInf));
    s.add(bool_key(p + "conserve_mass", "true: mass is kept while growing (density falls); false: density kept (mass grows)", true));
    s.add(string_key(p + "cohesion_when", "when the species is cohesive", "always", {"always", "activated"}));
    s.add(string_key(p + "psd", "size distribution", "classes", {"classes", "lognormal", "sieve"}));
    s.add(string_key(p + "psd_basis", "fractions are by volume (sieve, mass) or by number", "volume", {"volume", "number"}));
    s.add(real_array_key(p + "diameters", "m", "psd = classes: diameters", std::vector<double>{1e-3}));
    s.add(real_array_key(p + "fractions", "1", "psd = classes: fraction of each diameter (sum 1)", std::vector<double>{1.0}));
    s.add(real_key(p + "d10", "m", "psd = lognormal: 10 % volume percentile", 0.0, 0, kInf));
    s.add(real_key(p + "d50", "m", "psd = lognormal: median (volume)", 0.0, 0, kInf));
    s.add(real_key(p + "d90", "m", "psd = lognormal: 90 % volume percentile", 0.0, 0, kInf));
    s.add(real_key(p + "d_min", "m", "psd = lognormal: smallest diameter drawn (0: none)", 0.0, 0, kInf));
    s.add(real_key(p + "d_max", "m", "psd = lognormal: largest diameter drawn (0: none)", 0.0, 0, kInf));
    s.add(real_array_key(p + "sieve_sizes", "m", "psd = sieve: sieve openings, ascending", std::vector<double>{}));
    s.add(real_array_key(p + "sieve_passing", "1", "psd = sieve: cumulative fraction passing each sieve, 0 … 1", std::vector<double>{}));

    const std::string q = "dem.pair[].";
    Key sp = Key{};
    sp.path = q + "species", sp.type = Type::StringArray, sp.help = "the two species names of the pair (\"wall\" for the walls)";
    sp.required = true, sp.array_size = 2;
    s.add(sp);
    s.add(string_key(q + "normal",
                     "normal law: " + known_laws("normal", " | ") + " (default dem.normal)",
                     std::nullopt));
    s.add(string_key(
        q + "tangential",
        "tangential law: " + known_laws("tangential", " | ") + " (default dem.tangential)",
        std::nullopt));
    s.add(string_key(q + "rolling",
                     "rolling law: " + known_laws("rolling", " | ") + " (default dem.rolling)",
                     std::nullopt));
    s.add(string_key(q + "cohesion",
                     "cohesion law: " + known_laws("cohesion", " | ") + " (default dem.cohesion)",
                     std::nullopt));
    s.add(real_key(q + "restitution", "1", "pair restitution in (0, 1] (default: mean of the species)", std::nullopt));
    s.add(real_key(q + "friction", "1", "pair sliding friction (default: mean of the species)", std::nullopt, 0, kInf));
    s.add(real_key(q + "rolling_friction", "1", "pair rolling friction (default: mean of the species)", std::nullopt, 0, kInf));
    s.add(real_key(q + "cohesion_energy", "J/m³", "pair cohesion energy density (default: mean of the species)", std::nullopt, 0, kInf));
    s.add(real_key(q + "kn", "N/m", "hooke: normal stiffness (0: from Young's modulus at dem.v_char)", 0.0));
    s.add(real_key(q + "kt", "N/m", "hooke: tangential stiffness (0: equal to kn)", 0.0));
    s.add(real_key(q + "eta_r", "1", "epsd: rolling viscous damping ratio", 0.3, 0, kInf));

    s.add(vec3_key("dem.insert.region_min", "m", "insertion box, lower corner", std::nullopt));
    s.add(vec3_key("dem.insert.region_max", "m", "insertion box, upper corner", std::nullopt));
    s.add(real_key("dem.insert.volume_fraction", "1", "solids volume fraction to insert in the box (inside the walls)", 0.0, 0, 1));
    s.add(int_key("dem.insert.count", "number of particles to insert (overrides volume_fraction; species fractions are by number)", 0, 0, 1e9));
    s.add(names_key("dem.insert.species", "species to insert (default: all)"));
    s.add(real_array_key("dem.insert.species_fractions", "1",
                         "share of each species in the solids volume, or in the count when "
                         "dem.insert.count is set (sum 1; default equal)",
                         std::nullopt));
    s.add(vec3_key("dem.insert.velocity", "m/s", "initial velocity of inserted particles", std::vector<double>{0, 0, 0}));
    s.add(int_key("dem.insert.max_attempts", "random tries per particle before insertion gives up", 5000, 1, 1e9));
    s.add(string_key(
        "dem.insert.placement",
        "what must lie in the insertion box: the whole grain, or its centre only (the grain may "
        "reach "
        "out of the box, never out of the domain; walls and other grains are still avoided)",
        "whole", {"whole", "centre"}));

    // The shape of an inlet: [dem.inject]'s own (defaults) and each further [[dem.inject.inlet]]
    // of the same stream (centre and direction required), e.g. both ends of a pipe that both
    // feed a fracture.
    auto inlet_shape = [&](const std::string& p, bool further) {
        Key c = vec3_key(p + "centre", "m",
                         further ? "centre of a further inlet of the [dem.inject] stream (same concentration, mix and window)"
                                 : "inlet centre",
                         further ? std::nullopt : std::optional(std::vector<double>{0, 0, 0}));
        Key d = vec3_key(p + "direction", "1", further ? "flow direction through this inlet" : "flow direction through the inlet",
                         further ? std::nullopt : std::optional(std::vector<double>{1, 0, 0}));
        c.required = d.required = further;
        s.add(c);
        s.add(d);
        s.add(vec3_key(p + "axis", "1", "in-plane axis of a rectangular inlet", std::vector<double>{0, 1, 0}));
        s.add(real_key(p + "half_width", "m", "rectangular inlet: half size along axis", 1e-3, 0, kInf));
        s.add(real_key(p + "half_height", "m", "rectangular inlet: half size across axis", 1e-3, 0, kInf));
        s.add(real_key(p + "radius", "m", "circular inlet radius (0: rectangular)", 0.0, 0, kInf));
    };
    s.add(bool_key("dem.inject.enabled", "inject particles continuously through an inlet", false));
    inlet_shape("dem.inject.", false);
    inlet_shape("dem.inject.inlet[].", true);
    s.add(real_key("dem.inject.concentration", "1", "solids volume fraction of the injected stream", 0.1, 0, 1));
    s.add(real_key("dem.inject.speed", "m/s", "speed of injected particles", 0.1, 0, kInf));
    s.add(real_key("dem.inject.start", "s", "injection start", 0.0, 0, kInf));
    s.add(real_key("dem.inject.stop", "s", "injection end", 1e30, 0, kInf));
    s.add(names_key("dem.inject.species", "species to inject (default: all)"));
    s.add(real_array_key("dem.inject.species_fractions", "1", "share of each injected species by volume (sum 1; default equal)", std::nullopt));
}

}  // namespace
BRIDGELB_SCHEMA(add_dem_keys);
}  // namespace bridgelb::dem
