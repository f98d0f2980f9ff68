#pragma once
// The table of drag laws, keyed by their case-file names (docs/design.md §2: models chosen at run time
// by name). Each law lives in its own header with its paper:
//   di-felice        drag_di_felice.hpp        (default; the reference study's Eqs. 8–10)
//   schiller-naumann drag_schiller_naumann.hpp (isolated sphere, no voidage function)
//   gidaspow         drag_gidaspow.hpp         (Ergun below ε = 0.8, Wen–Yu above)
// All return β with f_d = β (u_f − v); any consistent unit system (SI or lattice).
#include <string>
#include <vector>

namespace bridgelb::unresolved {

enum class DragLaw { DiFelice = 0, SchillerNaumann = 1, Gidaspow = 2 };

struct DragLawInfo {
    DragLaw law;
    std::string name;
    std::string summary;
};
const std::vector<DragLawInfo>& drag_laws();
/// InputError listing the known names when `name` is not one of them.
DragLaw drag_law(const std::string& name);
const std::string& drag_law_name(DragLaw law);
/// "di-felice, schiller-naumann, gidaspow".
std::string known_drag_laws();

/// β of the law (f_d = β (u_f − v)): d diameter, eps local void fraction, slip |u_f − v|
/// (interstitial), rho fluid density, mu local apparent dynamic viscosity.
double drag_coefficient(DragLaw law, double d, double eps, double slip, double rho, double mu);

}  // namespace bridgelb::unresolved
