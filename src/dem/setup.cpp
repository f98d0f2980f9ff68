#include "bridgelb/dem/setup.hpp"

#include <fmt/format.h>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/similarity.hpp"
#include "bridgelb/geometry/scene.hpp"

namespace bridgelb::dem {
namespace {

std::string sp_path(std::size_t k, const std::string& key) { return fmt::format("dem.species[{}].{}", k, key); }

// A rule key without softening would have no effect: refuse it.
Softening read_softening(const config::Case& c) {
    Softening soft;
    soft.factor = c.real("dem.similarity.softening");
    soft.keep = c.str("dem.similarity.keep") == "overlap" ? Softening::Keep::Overlap
                                                          : Softening::Keep::PullOff;
    if (!soft.active() && c.has("dem.similarity.keep"))
        c.fail("dem.similarity.keep",
               "has no effect while dem.similarity.softening = 1 (no softening): set a softening > "
               "1 or remove it");
    return soft;
}

// The rule is derived for Hertz contacts with sJKR cohesion (similarity.hpp): refuse other normal
// laws, and a softening that would take a cohesive equilibrium overlap past the soft-sphere bound.
void check_softened_pairs(const config::Case& c, System& s, const Softening& soft) {
    if (!soft.active()) return;
    const int ns = int(s.species().size());
    for (int a = 0; a < ns; ++a)
        for (int b = -1; b < ns; ++b) {
            if (b >= 0 && b < a) continue;
            const std::string what =
                fmt::format("species '{}' against {}", s.species()[a].name,
                            b < 0 ? std::string("the walls") : "'" + s.species()[b].name + "'");
            const LawSet laws = s.laws(a, b);
            if (laws.normal != NormalLaw::Hertz)
                c.fail("dem.similarity.softening",
                       fmt::format(
                           "{:g} is derived for Hertz contacts, but {} uses normal = \"{}\": use "
                           "normal = \"hertz\" there or remove dem.similarity.softening",
                           soft.factor, what, law_name(laws.normal)));
            if (laws.cohesion != CohesionLaw::Sjkr || soft.keep == Softening::Keep::Overlap)
                continue;
            const PairCoeffs pc = s.coeffs(a, b);
            if (!(pc.k_coh > 0)) continue;
            const double ratio = sjkr_equilibrium_overlap_ratio(pc.k_coh, pc.y_star);
            if (ratio > kMaxSoftenedOverlapRatio) {
                const double unsoftened = ratio / std::pow(soft.factor, 2.0 / 3.0);
                c.fail("dem.similarity.softening",
                       fmt::format(
                           "{:g} with keep = \"pull-off\" takes the cohesive equilibrium overlap "
                           "of {} (softened k = {:.4g} J/m³, Y* = {:.4g} Pa) to delta_eq/d = "
                           "{:.3g}, past the soft-sphere bound {:g} (unsoftened {:.3g}); the "
                           "largest softening there is {:.3g} (1 if none: lower the cohesion "
                           "instead)",
                           soft.factor, what, pc.k_coh, pc.y_star, ratio, kMaxSoftenedOverlapRatio,
                           unsoftened,
                           std::max(1.0, std::pow(kMaxSoftenedOverlapRatio / unsoftened, 1.5))));
            }
        }
}

Species read_species(const config::Case& c, std::size_t k, const Softening& soft) {
    Species s;
    s.name = c.str(sp_path(k, "name"));
    s.density = c.real(sp_path(k, "density"));
    s.youngs_modulus = c.real(sp_path(k, "youngs_modulus"));
    s.poisson_ratio = c.real(sp_path(k, "poisson_ratio"));
    s.restitution = c.real(sp_path(k, "restitution"));
    s.friction = c.real(sp_path(k, "friction"));
    s.rolling_friction = c.real(sp_path(k, "rolling_friction"));
    s.cohesion = c.real(sp_path(k, "cohesion"));
    Expansion& e = s.expansion;
    e.enabled = c.flag(sp_path(k, "expandable"));
    e.ratio = c.real(sp_path(k, "expansion_ratio"));
    // Grain temperatures come from the mud's temperature field ([thermal], coupling/heat.hpp),
    // which only the lattice modes have: without it a temperature trigger would never fire.
    const bool thermal = c.flag("thermal.enabled") && c.str("simulation.mode") != "dem";
    if (c.str(sp_path(k, "activation")) == "temperature" && !thermal)
        c.fail(sp_path(k, "activation"),
               c.str("simulation.mode") == "dem"
                   ? "\"temperature\": a dry DEM run (simulation.mode = \"dem\") has no mud temperature, so "
                     "these grains would never activate; run a lattice mode with thermal.enabled = true, or use "
                     "activation = \"time\" with activation_time"
                   : "\"temperature\" needs the mud's temperature field: set thermal.enabled = true (and the "
                     "[thermal] temperatures), or use activation = \"time\" with activation_time (the time at "
                     "which the grains reach their activation temperature)");
    if (c.has(sp_path(k, "heat_capacity")) && !thermal)
        c.fail(sp_path(k, "heat_capacity"),
               "is used only with the mud's temperature field (thermal.enabled = true in a lattice mode); "
               "remove it or enable [thermal]");
    s.heat_capacity = c.real(sp_path(k, "heat_capacity"));
    e.trigger = c.str(sp_path(k, "activation")) == "temperature" ? Expansion::Trigger::Temperature
                                                                  : Expansion::Trigger::Time;
    e.activation_time = c.real(sp_path(k, "activation_time"));
    e.activation_temperature = c.real(sp_path(k, "activation_temperature"));
    e.law = c.str(sp_path(k, "expansion_law")) == "linear" ? Expansion::Law::Linear : Expansion::Law::Exponential;
    e.duration = c.real(sp_path(k, "expansion_time"));
    e.conserve_mass = c.flag(sp_path(k, "conserve_mass"));
    e.cohesive_only_when_active = c.str(sp_path(k, "cohesion_when")) == "activated";
    try {
        validate(s);
    } catch (const InputError& err) {
        c.fail(sp_path(k, "name"), err.what());
    }
    s.youngs_modulus = soft.modulus(s.youngs_modulus);
    s.cohesion = soft.cohesion(s.cohesion);
    return s;
}

SizeDistribution read_psd(const config::Case& c, std::size_t k) {
    const auto basis = c.str(sp_path(k, "psd_basis")) == "number" ? SizeDistribution::Basis::Number
                                                                 : SizeDistribution::Basis::Volume;
    const std::string kind = c.str(sp_path(k, "psd"));
    // The keys of the other distributions would be accepted and ignored: refuse them.
    const std::pair<const char*, std::vector<const char*>> keys_of[] = {
        {"classes", {"diameters", "fractions"}},
        {"lognormal", {"d10", "d50", "d90", "d_min", "d_max"}},
        {"sieve", {"sieve_sizes", "sieve_passing"}}};
    for (const auto& [owner, keys] : keys_of)
        if (kind != owner)
            for (const char* key : keys)
                if (c.has(sp_path(k, key)))
                    c.fail(sp_path(k, key),
                           fmt::format("applies to psd = \"{}\", but this species has psd = \"{}\": "
                                       "remove it, or set psd = \"{}\"",
                                       owner, kind, owner));
    try {
        if (kind == "lognormal") {
            const double dmax = c.real(sp_path(k, "d_max"));
            return SizeDistribution::lognormal(c.real(sp_path(k, "d10")), c.real(sp_path(k, "d50")),
                                               c.real(sp_path(k, "d90")), basis, c.real(sp_path(k, "d_min")),
                                               dmax > 0 ? dmax : std::numeric_limits<double>::infinity());
        }
        if (kind == "sieve")
            return SizeDistribution::sieve(c.reals(sp_path(k, "sieve_sizes")), c.reals(sp_path(k, "sieve_passing")), basis);
        return SizeDistribution::classes(c.reals(sp_path(k, "diameters")), c.reals(sp_path(k, "fractions")), basis);
    } catch (const InputError& err) {
        c.fail(sp_path(k, "psd"), err.what());
    }
}

std::vector<SpeciesShare> read_mix(const config::Case& c, const System& s, const std::string& sec,
                                   const std::vector<SizeDistribution>& psd) {
    std::vector<std::string> names = c.has(sec + ".species") ? c.strings(sec + ".species") : std::vector<std::string>{};
    if (names.empty())
        for (auto& sp : s.species()) names.push_back(sp.name);
    std::vector<double> f = c.has(sec + ".species_fractions") ? c.reals(sec + ".species_fractions")
                                                              : std::vector<double>(names.size(), 1.0 / names.size());
    if (f.size() != names.size())
        c.fail(sec + ".species_fractions", fmt::format("{} fractions for {} species", f.size(), names.size()));
    double sum = 0;
    for (double x : f) sum += x;
    if (std::abs(sum - 1) > 1e-6) c.fail(sec + ".species_fractions", fmt::format("fractions sum to {:.6g}, not 1", sum));
    std::vector<SpeciesShare> mix;
    for (std::size_t k = 0; k < names.size(); ++k) {
        const int id = s.species_index(names[k]);
        if (id < 0) c.fail(sec + ".species", "unknown species '" + names[k] + "'");
        mix.push_back({id, f[k], psd[id]});
    }
    return mix;
}

}  // namespace

std::string describe(const Softening& s) {
    if (!s.active()) return "";
    return fmt::format(
        "     similarity: Young's moduli / {:g} (DEM step up to {:.3g}x longer), cohesion x {:.4g} "
        "(keep = \"{}\")\n",
        s.factor, std::sqrt(s.factor), s.cohesion(1.0),
        s.keep == Softening::Keep::PullOff ? "pull-off" : "overlap");
}

std::vector<SizeDistribution> read_size_distributions(const config::Case& c) {
    std::vector<SizeDistribution> psd;
    for (std::size_t k = 0; k < c.count("dem.species"); ++k) psd.push_back(read_psd(c, k));
    return psd;
}

void add_species_and_laws(const config::Case& c, System& s) {
    const std::size_t ns = c.count("dem.species");
    if (ns == 0) throw InputError(c.file() + ": no [[dem.species]] table: a DEM run needs at least one species");
    const Softening soft = read_softening(c);
    for (std::size_t k = 0; k < ns; ++k) s.add_species(read_species(c, k, soft));
    if (!(c.real("dem.wall.youngs_modulus") > 0)) c.fail("dem.wall.youngs_modulus", "must be > 0 Pa");
    // The walls are softened too, so Y* of a grain-wall pair falls by exactly s like a pair's.
    s.set_wall_material(
        {soft.modulus(c.real("dem.wall.youngs_modulus")), c.real("dem.wall.poisson_ratio")});
    // Each law by name from the registry (dem/laws.hpp); an unknown name names its key.
    auto laws_of = [&](const std::string& prefix, const LawSet& def) {
        LawSet l = def;
        const std::string p = prefix.empty() ? std::string("dem.") : prefix;
        auto pick = [&](const char* family, auto lookup, auto& out) {
            const std::string key = p + family;
            if (!prefix.empty() && !c.has(key)) return;  // a pair keeps the default law
            try {
                out = lookup(c.str(key));
            } catch (const InputError& e) {
                c.fail(key, e.what());
            }
        };
        pick("normal", normal_law, l.normal);
        pick("tangential", tangential_law, l.tangential);
        pick("rolling", rolling_law, l.rolling);
        pick("cohesion", cohesion_law, l.cohesion);
        return l;
    };
    PairSpec def;
    def.laws = laws_of("", LawSet{});
    def.clip_normal_force = c.flag("dem.clip_normal_force");
    def.v_char = c.real("dem.v_char");
    s.default_pair() = def;
    for (std::size_t k = 0; k < c.count("dem.pair"); ++k) {
        const std::string q = fmt::format("dem.pair[{}].", k);
        auto names = c.strings(q + "species");
        PairSpec p = def;
        p.laws = laws_of(q, def.laws);
        if (c.has(q + "restitution")) p.restitution = c.real(q + "restitution");
        if (c.has(q + "friction")) p.friction = c.real(q + "friction");
        if (c.has(q + "rolling_friction")) p.rolling_friction = c.real(q + "rolling_friction");
        if (c.has(q + "cohesion_energy")) p.cohesion = soft.cohesion(c.real(q + "cohesion_energy"));
        p.kn = c.real(q + "kn"), p.kt = c.real(q + "kt"), p.eta_r = c.real(q + "eta_r");
        const int a = s.species_index(names[0]);
        const int b = names[1] == "wall" ? -1 : s.species_index(names[1]);
        if (a < 0 || (b < 0 && names[1] != "wall"))
            c.fail(q + "species", fmt::format("unknown species in ['{}', '{}']", names[0], names[1]));
        try {
            if (b < 0) s.set_wall_pair(a, p);
            else s.set_pair(a, b, p);
        } catch (const InputError& e) {
            c.fail(q + "species", e.what());
        }
    }
    check_softened_pairs(c, s, soft);
}

CaseSetup setup_from_case(const config::Case& c) {
    CaseSetup out;
    const geometry::Scene scene = geometry::build_scene(c);
    Params pr;
    pr.gravity = c.has("dem.gravity") ? c.vec3("dem.gravity") : scene.gravity;
    pr.skin = c.real("dem.skin") > 0 ? c.real("dem.skin") : -1;
    pr.dt_override = c.flag("dem.dt_override");
    pr.v_char = c.real("dem.v_char");
    pr.pair_contacts = c.flag("dem.pair_contacts");
    out.system = std::make_unique<System>(pr);
    System& s = *out.system;
    add_species_and_laws(c, s);
    out.softening = read_softening(c);
    out.lo = scene.lo, out.hi = scene.hi;
    if (c.str("dem.walls") == "box_planes") {
        for (int k = 0; k < 3; ++k) {
            Vec3 n = Vec3::Zero();
            n[k] = -1;
            s.add_wall(geometry::make_half_space(n, -scene.lo[k]));
            n[k] = 1;
            s.add_wall(geometry::make_half_space(n, scene.hi[k]));
        }
    } else {
        s.add_wall(scene.fluid);
    }
    std::vector<SizeDistribution> psd;
    for (std::size_t k = 0; k < c.count("dem.species"); ++k) psd.push_back(read_psd(c, k));
    const auto seed = std::uint64_t(c.integer("dem.seed"));
    if (c.has("dem.insert.region_min") || c.has("dem.insert.region_max")) {
        InsertRequest req;
        req.region = geometry::make_box(c.vec3("dem.insert.region_min"), c.vec3("dem.insert.region_max"));
        req.volume_fraction = c.real("dem.insert.volume_fraction");
        req.count = std::size_t(c.integer("dem.insert.count"));
        if (req.count == 0 && !(req.volume_fraction > 0))
            c.fail("dem.insert.volume_fraction", "give a volume fraction in (0, 1) or dem.insert.count");
        req.mix = read_mix(c, s, "dem.insert", psd);
        req.seed = seed;
        req.max_attempts = int(c.integer("dem.insert.max_attempts"));
        req.velocity = c.vec3("dem.insert.velocity");
        req.whole_grain_inside = c.str("dem.insert.placement") == "whole";
        if (!req.whole_grain_inside) req.container = geometry::make_box(scene.lo, scene.hi);
        try {
            out.inserted = insert_random(s, req);
        } catch (const InputError& e) {
            c.fail("dem.insert.volume_fraction", e.what());
        }
    } else {
        // Without the box nothing is inserted: a key of the insertion would have no effect.
        for (const char* k :
             {"dem.insert.volume_fraction", "dem.insert.count", "dem.insert.species",
              "dem.insert.species_fractions", "dem.insert.velocity", "dem.insert.max_attempts",
              "dem.insert.placement"})
            if (c.has(k))
                c.fail(k,
                       "has no effect without the insertion box: give dem.insert.region_min and "
                       "dem.insert.region_max, or remove the key");
    }
    if (c.flag("dem.inject.enabled")) {
        InjectRequest r;
        r.centre = c.vec3("dem.inject.centre"), r.direction = c.vec3("dem.inject.direction");
        r.axis_u = c.vec3("dem.inject.axis");
        r.half_u = c.real("dem.inject.half_width"), r.half_v = c.real("dem.inject.half_height");
        r.radius = c.real("dem.inject.radius");
        r.concentration = c.real("dem.inject.concentration"), r.speed = c.real("dem.inject.speed");
        r.start = c.real("dem.inject.start"), r.stop = c.real("dem.inject.stop");
        r.mix = read_mix(c, s, "dem.inject", psd);
        r.seed = seed + 1;
        out.injectors.emplace_back(r);
        // Further inlets of the same stream, each with its own random sequence.
        for (std::size_t k = 0; k < c.count("dem.inject.inlet"); ++k) {
            const std::string p = fmt::format("dem.inject.inlet[{}].", k);
            InjectRequest rk = r;
            rk.centre = c.vec3(p + "centre"), rk.direction = c.vec3(p + "direction"), rk.axis_u = c.vec3(p + "axis");
            rk.half_u = c.real(p + "half_width"), rk.half_v = c.real(p + "half_height"), rk.radius = c.real(p + "radius");
            rk.seed = seed + 2 + k;
            out.injectors.emplace_back(rk);
        }
    }
    out.dt = c.real("dem.dt");
    out.end_time = c.real("dem.end_time");
    out.output_interval = c.real("dem.output_interval");
    out.remove_outside = c.flag("dem.remove_outside");
    if (s.particles().size() > 0) {
        try {
            out.step = s.check_time_step(out.dt);
        } catch (const InputError& e) {
            c.fail("dem.dt", e.what());
        }
    } else {
        // Injection only: check against the smallest diameter that will enter.
        double dmin = 1e300;
        for (auto& p : psd) dmin = std::min(dmin, p.min_diameter());
        System probe(pr);
        for (auto& sp : s.species()) {
            const int id = probe.add_species(sp);
            probe.add_particle(Vec3::Zero(), dmin / 2, id);
        }
        try {
            out.step = probe.check_time_step(out.dt);
        } catch (const InputError& e) {
            c.fail("dem.dt", e.what());
        }
    }
    return out;
}

}  // namespace bridgelb::dem
