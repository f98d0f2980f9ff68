#include "bridgelb/rheology/model.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"

namespace bridgelb::rheology {

namespace {
// The keys a law must be given (besides the Fann readings): its parameters without a default.
template <class L>
std::vector<std::string> own_keys() {
    std::vector<std::string> k;
    for (const auto& p : L::params())
        if (!p.def) k.push_back(p.key);
    return k;
}
// Those of every law, each once: a key given that the chosen law does not take is refused.
std::vector<std::string> all_keys() {
    std::vector<std::string> all;
    for_each_type<Laws>([&]<class L>() {
        for (auto& k : own_keys<L>())
            if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    });
    return all;
}
}  // namespace

Model from_case(const config::Case& c) {
    Model m;
    const std::string law = c.str("rheology.law");
    const double pm = c.real("rheology.papanastasiou_m");
    const std::string where = c.file();

    std::vector<FannReading> readings;
    for (int rpm : kFannSpeeds) {
        const std::string k = fmt::format("rheology.fann.rpm{}", rpm);
        if (c.has(k)) readings.push_back({double(rpm), c.real(k)});
    }
    const std::optional<Law> found = find_law(law);
    if (!found)
        c.fail("rheology.law", fmt::format("\"{}\" is not a known rheology law; known laws: {}",
                                           law, known_laws()));
    const Law& proto = *found;
    const auto mine =
        std::visit([](const auto& l) { return own_keys<std::decay_t<decltype(l)>>(); }, proto);
    for (auto& p : all_keys()) {
        const std::string k = "rheology." + p;
        if (!c.has(k)) continue;
        if (std::find(mine.begin(), mine.end(), p) == mine.end())
            c.fail(k, fmt::format("is not a parameter of rheology.law = \"{}\" (it takes {})", law,
                                  fmt::join(mine, ", ")));
        if (!readings.empty())
            c.fail(k, "the law is fitted from rheology.fann; give either the parameters or the dial readings, "
                      "not both");
    }

    if (!readings.empty()) {
        m.fann = fit_fann(readings, law, pm, c.where("rheology.fann.rpm" + std::to_string(int(readings[0].rpm))) +
                                                 ": rheology.fann");
        m.law = m.fann->fitted;
    } else {
        auto need = [&](const char* key) {
            const std::string k = std::string("rheology.") + key;
            if (!c.has(k))
                throw InputError(fmt::format("{}: rheology.law = \"{}\" needs {} (or Fann dial readings "
                                             "rheology.fann = {{ rpm600 = …, rpm300 = … }})",
                                             where, law, k));
            return c.real(k);
        };
        m.law = std::visit(
            [&](auto l) -> Law {
                for (const auto& p : l.params())
                    l.*p.member = p.def ? c.real(std::string("rheology.") + p.key) : need(p.key);
                return l;
            },
            proto);
        check(m.law, where);
    }

    m.range.lo = c.real("rheology.shear_rate_min");
    m.range.hi = c.real("rheology.shear_rate_max");
    if (m.range.hi < m.range.lo)
        c.fail("rheology.shear_rate_max", fmt::format("must be >= rheology.shear_rate_min = {}", m.range.lo));
    m.clamp.tau_min = c.real("rheology.tau_min");
    m.clamp.tau_max = c.real("rheology.tau_max");
    if (m.clamp.tau_max <= m.clamp.tau_min)
        c.fail("rheology.tau_max", fmt::format("must be > rheology.tau_min = {}", m.clamp.tau_min));
    if (c.has("rheology.nu_min")) m.clamp.nu_min_si = c.real("rheology.nu_min");
    if (c.has("rheology.nu_max")) m.clamp.nu_max_si = c.real("rheology.nu_max");
    if (m.clamp.nu_min_si && m.clamp.nu_max_si && *m.clamp.nu_max_si <= *m.clamp.nu_min_si)
        c.fail("rheology.nu_max", fmt::format("must be > rheology.nu_min = {}", *m.clamp.nu_min_si));
    m.clamp.shear_rate_floor_si = c.real("rheology.shear_rate_floor");
    return m;
}

LatticeMap map_to_lattice(const Model& m, double rho, double dx, double dt) {
    return map_to_lattice(m.law, rho, dx, dt, m.range, m.clamp);
}

std::string format(const Model& m) {
    std::string s = "rheology: " + describe(m.law) + "\n";
    if (m.fann) s += format(*m.fann);
    return s;
}

nlohmann::json to_json(const Model& m) {
    nlohmann::json j = to_json(m.law);
    if (m.fann) j["fann_fit"] = to_json(*m.fann);
    j["shear_rate_range"] = {m.range.lo, m.range.hi};
    j["tau_window"] = {m.clamp.tau_min, m.clamp.tau_max};
    return j;
}

}  // namespace bridgelb::rheology
