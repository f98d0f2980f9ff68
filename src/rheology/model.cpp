#include "bridgelb/rheology/model.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"

namespace bridgelb::rheology {

namespace {
// Keys each law takes directly (besides the Fann readings).
std::vector<std::string> own_keys(const std::string& law) {
    if (law == Newtonian::name) return {"mu"};
    if (law == PowerLaw::name) return {"K", "n"};
    if (law == Bingham::name) return {"pv", "yp"};
    if (law == HerschelBulkley::name) return {"tau0", "K", "n"};
    return {"eta0", "eta_inf", "lambda", "n"};
}
const std::vector<std::string> kAllParams = {"mu", "K", "n", "pv", "yp", "tau0", "eta0", "eta_inf", "lambda"};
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
    const auto mine = own_keys(law);
    for (auto& p : kAllParams) {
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
        if (law == Newtonian::name) {
            m.law = Newtonian{need("mu")};
        } else if (law == PowerLaw::name) {
            m.law = PowerLaw{need("K"), need("n")};
        } else if (law == Bingham::name) {
            m.law = Bingham{need("pv"), need("yp"), pm};
        } else if (law == HerschelBulkley::name) {
            m.law = HerschelBulkley{need("tau0"), need("K"), need("n"), pm};
        } else if (law == Carreau::name) {
            m.law = Carreau{need("eta0"), need("eta_inf"), need("lambda"), need("n")};
        } else {
            c.fail("rheology.law", "unknown law");
        }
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
