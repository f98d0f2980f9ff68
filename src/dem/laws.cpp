#include "bridgelb/dem/laws.hpp"

#include "bridgelb/core/error.hpp"

namespace bridgelb::dem {

const std::vector<LawInfo>& law_registry() {
    static const std::vector<LawInfo> r = {
        {"normal", "hooke", int(NormalLaw::Hooke), "linear spring-dashpot, damping from restitution"},
        {"normal", "hertz", int(NormalLaw::Hertz), "Hertz with restitution damping (LIGGGHTS)"},
        {"tangential", "none", int(TangentialLaw::None), "frictionless"},
        {"tangential", "history", int(TangentialLaw::History), "spring with history, Coulomb cap"},
        {"rolling", "none", int(RollingLaw::None), "no rolling resistance"},
        {"rolling", "cdt", int(RollingLaw::Cdt), "constant directional torque (Eq. 12)"},
        {"rolling", "epsd", int(RollingLaw::Epsd), "elastic-plastic spring-dashpot (Ai et al. 2011)"},
        {"cohesion", "none", int(CohesionLaw::None), "no cohesion"},
        {"cohesion", "sjkr", int(CohesionLaw::Sjkr), "simplified JKR, F = k A (Eqs. 5-6)"},
    };
    return r;
}

std::string known_laws(const std::string& family) {
    std::string s;
    for (auto& l : law_registry())
        if (l.family == family) s += (s.empty() ? "" : ", ") + l.name;
    return s;
}

namespace {
int find(const std::string& family, const std::string& name) {
    for (auto& l : law_registry())
        if (l.family == family && l.name == name) return l.id;
    throw InputError("unknown " + family + " contact law '" + name + "'; known " + family +
                     " laws: " + known_laws(family));
}
}  // namespace

NormalLaw normal_law(const std::string& n) { return NormalLaw(find("normal", n)); }
TangentialLaw tangential_law(const std::string& n) { return TangentialLaw(find("tangential", n)); }
RollingLaw rolling_law(const std::string& n) { return RollingLaw(find("rolling", n)); }
CohesionLaw cohesion_law(const std::string& n) { return CohesionLaw(find("cohesion", n)); }

}  // namespace bridgelb::dem
