#pragma once
// The table of drag laws, keyed by their case-file names (docs/design.md §2: models chosen at run time
// by name). Each law lives in its own header with its paper:
//   di-felice        drag_di_felice.hpp        (default; the reference study's Eqs. 8–10)
//   schiller-naumann drag_schiller_naumann.hpp (isolated sphere, no voidage function)
//   gidaspow         drag_gidaspow.hpp         (Ergun below ε = 0.8, Wen–Yu above)
// All return β with f_d = β (u_f − v); any consistent unit system (SI or lattice).
// The table is `DragLaws` below, one entry per law; the names, the lookup and its error, the
// key's choices and drag_coefficient() are generated from it; docs/adding-a-law.md walks
// through adding a law.
#include <concepts>
#include <string>
#include <vector>

#include "bridgelb/core/type_list.hpp"
#include "bridgelb/unresolved/drag_di_felice.hpp"
#include "bridgelb/unresolved/drag_gidaspow.hpp"
#include "bridgelb/unresolved/drag_schiller_naumann.hpp"

namespace bridgelb::unresolved {

/// The registry: one entry per law. Append new laws: a law's DragLaw value is its position.
using DragLaws = TypeList<DiFeliceDrag, SchillerNaumannDrag, GidaspowDrag>;

/// What every entry of DragLaws must have.
template <class L>
concept DragModel = requires(double d, double eps, double slip, double rho, double mu) {
    { L::name } -> std::convertible_to<const char*>;
    { L::summary } -> std::convertible_to<const char*>;
    { L::coefficient(d, eps, slip, rho, mu) } -> std::same_as<double>;
};
static_assert([]<class... L>(TypeList<L...>) { return (DragModel<L> && ...); }(DragLaws{}),
              "every entry of DragLaws needs name, summary and coefficient(d, eps, slip, rho, mu)");

/// A drag law: its position in DragLaws. Every value 0 .. DragLaws::size − 1 is a law; the
/// enumerators name those C++ code picks directly and are taken from the list. A new law
/// needs none: drag_law_id<MyDrag> is its value.
enum class DragLaw : int {
    DiFelice = int(index_of<DiFeliceDrag, DragLaws>),
    SchillerNaumann = int(index_of<SchillerNaumannDrag, DragLaws>),
    Gidaspow = int(index_of<GidaspowDrag, DragLaws>),
};
template <class L>
requires(in_list<L, DragLaws>) inline constexpr DragLaw drag_law_id =
    DragLaw(int(index_of<L, DragLaws>));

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
