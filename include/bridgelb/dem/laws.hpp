#pragma once
// The one registry of contact laws, keyed by their case-file names (as LAMMPS's granular
// sub-models are). A species pair picks one law per family; the force kernel is a template
// instantiated once per combination (Kernel in src/dem/system.cpp), chosen through LawSet::index().
#include <string>
#include <vector>

#include "bridgelb/core/type_list.hpp"
#include "bridgelb/dem/cohesion_sjkr.hpp"
#include "bridgelb/dem/normal_hertz.hpp"
#include "bridgelb/dem/normal_hooke.hpp"
#include "bridgelb/dem/rolling_cdt.hpp"
#include "bridgelb/dem/rolling_epsd.hpp"
#include "bridgelb/dem/tangential_history.hpp"

namespace bridgelb::dem {

// The registry is the four lists below, one entry per law. A law is one header (the shape of
// rolling_epsd.hpp: `name`, `summary`, a static `eval` with its family's signature); its id
// in its family is its position in the list, and everything else (the enums' range, the
// kernel table, the lookup by name and its error, the case keys' help) is generated from the
// lists. Append a new law at the end of its list: ids, and so the order the kernel groups
// contacts in, stay as they are for the existing laws. docs/adding-a-law.md walks through it.
using NormalLaws = TypeList<NormalHooke, NormalHertz>;
using TangentialLaws = TypeList<TangentialNone, TangentialHistory>;
using RollingLaws = TypeList<RollingNone, RollingCdt, RollingEpsd>;
using CohesionLaws = TypeList<CohesionNone, CohesionSjkr>;

// What a law of each family must have, so that a law that does not fit its list fails here,
// with the family named, rather than deep in the kernel (<concepts> via core/type_list.hpp).
template <class L>
concept NamedLaw = requires {
    { L::name } -> std::convertible_to<const char*>;
    { L::summary } -> std::convertible_to<const char*>;
};
/// Normal force, stiffnesses and damping of the contact; the elastic energy stored in it.
template <class L>
concept NormalModel = NamedLaw<L> && requires(const ContactGeom& g, const PairCoeffs& c) {
    { L::eval(g, c) } -> std::same_as<NormalResult>;
    { L::energy(g, c) } -> std::convertible_to<double>;
};
/// Tangential force (tangential) or torque (rolling) on i, updating the contact's history.
template <class L>
concept HistoryModel = NamedLaw<L> && requires(const ContactGeom& g, const PairCoeffs& c,
                                               const NormalResult& nr, Vec3& h, double dt) {
    { L::eval(g, c, nr, h, dt) } -> std::convertible_to<Vec3>;
};
/// Extra normal force along n (negative: attraction).
template <class L>
concept CohesionModel = NamedLaw<L> && requires(const ContactGeom& g, const PairCoeffs& c) {
    { L::eval(g, c) } -> std::convertible_to<double>;
};
static_assert([]<class... L>(TypeList<L...>) { return (NormalModel<L> && ...); }(NormalLaws{}),
              "every entry of NormalLaws needs name, summary, eval(g, c) and energy(g, c)");
static_assert([]<class... L>(TypeList<L...>) { return (HistoryModel<L> && ...); }(TangentialLaws{}),
              "every entry of TangentialLaws needs name, summary and eval(g, c, nr, spring, dt)");
static_assert([]<class... L>(TypeList<L...>) { return (HistoryModel<L> && ...); }(RollingLaws{}),
              "every entry of RollingLaws needs name, summary and eval(g, c, nr, spring, dt)");
static_assert([]<class... L>(TypeList<L...>) { return (CohesionModel<L> && ...); }(CohesionLaws{}),
              "every entry of CohesionLaws needs name, summary and eval(g, c)");

// A law's id: its position in its family's list. Every value 0 .. size − 1 is a law; the
// enumerators name the laws C++ code picks directly (tests, validation cases) and are taken
// from the lists, so they cannot drift. A new law needs none: `law_id<RollingMyLaw>()` is its id.
enum class NormalLaw : int {
    Hooke = int(index_of<NormalHooke, NormalLaws>),
    Hertz = int(index_of<NormalHertz, NormalLaws>),
};
enum class TangentialLaw : int {
    None = int(index_of<TangentialNone, TangentialLaws>),
    History = int(index_of<TangentialHistory, TangentialLaws>),
};
enum class RollingLaw : int {
    None = int(index_of<RollingNone, RollingLaws>),
    Cdt = int(index_of<RollingCdt, RollingLaws>),
    Epsd = int(index_of<RollingEpsd, RollingLaws>),
};
enum class CohesionLaw : int {
    None = int(index_of<CohesionNone, CohesionLaws>),
    Sjkr = int(index_of<CohesionSjkr, CohesionLaws>),
};

/// A family: its enum, its list and its name in the registry and in messages.
template <class Id>
struct Family;
template <>
struct Family<NormalLaw> {
    using Laws = NormalLaws;
    static constexpr const char* name = "normal";
};
template <>
struct Family<TangentialLaw> {
    using Laws = TangentialLaws;
    static constexpr const char* name = "tangential";
};
template <>
struct Family<RollingLaw> {
    using Laws = RollingLaws;
    static constexpr const char* name = "rolling";
};
template <>
struct Family<CohesionLaw> {
    using Laws = CohesionLaws;
    static constexpr const char* name = "cohesion";
};

/// The id of a registered law, e.g. law_id<RollingEpsd>() == RollingLaw::Epsd.
template <class L>
constexpr auto law_id() {
    if constexpr (in_list<L, NormalLaws>)
        return NormalLaw(index_of<L, NormalLaws>);
    else if constexpr (in_list<L, TangentialLaws>)
        return TangentialLaw(index_of<L, TangentialLaws>);
    else if constexpr (in_list<L, RollingLaws>)
        return RollingLaw(index_of<L, RollingLaws>);
    else if constexpr (in_list<L, CohesionLaws>)
        return CohesionLaw(index_of<L, CohesionLaws>);
    else
        static_assert(in_list<L, NormalLaws>,
                      "the law is in none of the registry's lists (dem/laws.hpp)");
}

/// Whether the kernel must fill ContactGeom::ieff for rolling law R (R::needs_rolling_inertia).
template <class R>
inline constexpr bool needs_rolling_inertia = requires {
    requires R::needs_rolling_inertia;
};

struct LawSet {
    NormalLaw normal = NormalLaw::Hertz;
    TangentialLaw tangential = TangentialLaw::History;
    RollingLaw rolling = RollingLaw::None;
    CohesionLaw cohesion = CohesionLaw::None;
    static constexpr int kN = int(NormalLaws::size), kT = int(TangentialLaws::size),
                         kR = int(RollingLaws::size), kC = int(CohesionLaws::size);
    static constexpr int count = kN * kT * kR * kC;
    /// Dense index 0..count-1 of the combination (kernel table index).
    int index() const {
        return ((int(normal) * kT + int(tangential)) * kR + int(rolling)) * kC + int(cohesion);
    }
};

/// The law types of combination I = LawSet::index() (the inverse of index()).
template <int I>
struct LawsOf {
    static_assert(0 <= I && I < LawSet::count);
    using Normal = type_at<std::size_t(I / (LawSet::kC * LawSet::kR * LawSet::kT)), NormalLaws>;
    using Tangential =
        type_at<std::size_t(I / (LawSet::kC * LawSet::kR) % LawSet::kT), TangentialLaws>;
    using Rolling = type_at<std::size_t(I / LawSet::kC % LawSet::kR), RollingLaws>;
    using Cohesion = type_at<std::size_t(I % LawSet::kC), CohesionLaws>;
};

/// One registry entry.
struct LawInfo {
    std::string family;  ///< "normal", "tangential", "rolling", "cohesion"
    std::string name;    ///< case-file name
    int id;              ///< enum value
    std::string summary;
};
const std::vector<LawInfo>& law_registry();

/// Look up by family and name; an unknown name is an InputError listing the known names.
NormalLaw normal_law(const std::string& name);
TangentialLaw tangential_law(const std::string& name);
RollingLaw rolling_law(const std::string& name);
CohesionLaw cohesion_law(const std::string& name);
/// The known names of one family, e.g. "hooke, hertz" (sep between them).
std::string known_laws(const std::string& family, const std::string& sep = ", ");
/// The case-file name of a law.
const char* law_name(NormalLaw id);
const char* law_name(TangentialLaw id);
const char* law_name(RollingLaw id);
const char* law_name(CohesionLaw id);

}  // namespace bridgelb::dem
