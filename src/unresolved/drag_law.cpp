#include "bridgelb/unresolved/drag_law.hpp"

#include <fmt/format.h>

#include "bridgelb/core/error.hpp"
#include "bridgelb/unresolved/drag_di_felice.hpp"
#include "bridgelb/unresolved/drag_gidaspow.hpp"
#include "bridgelb/unresolved/drag_schiller_naumann.hpp"

namespace bridgelb::unresolved {

const std::vector<DragLawInfo>& drag_laws() {
    static const std::vector<DragLawInfo> t{
        {DragLaw::DiFelice, "di-felice", "Di Felice (1994): Dallavalle C_d0 with voidage function eps^-chi(Re)"},
        {DragLaw::SchillerNaumann, "schiller-naumann", "Schiller & Naumann (1933): isolated sphere, no voidage function"},
        {DragLaw::Gidaspow, "gidaspow", "Gidaspow (1994): Ergun below eps = 0.8, Wen & Yu above"},
    };
    return t;
}

std::string known_drag_laws() {
    std::string s;
    for (auto& d : drag_laws()) s += (s.empty() ? "" : ", ") + d.name;
    return s;
}

DragLaw drag_law(const std::string& name) {
    for (auto& d : drag_laws())
        if (d.name == name) return d.law;
    throw InputError(fmt::format("unknown drag law '{}' (unresolved.drag); known: {}", name, known_drag_laws()));
}

const std::string& drag_law_name(DragLaw law) { return drag_laws().at(int(law)).name; }

double drag_coefficient(DragLaw law, double d, double eps, double slip, double rho, double mu) {
    switch (law) {
        case DragLaw::DiFelice: return di_felice::coefficient(d, eps, slip, rho, mu);
        case DragLaw::SchillerNaumann: return schiller_naumann::coefficient(d, eps, slip, rho, mu);
        case DragLaw::Gidaspow: return gidaspow::coefficient(d, eps, slip, rho, mu);
    }
    return 0;
}

}  // namespace bridgelb::unresolved
