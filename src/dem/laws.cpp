// The registry's lookups, generated from the four lists of dem/laws.hpp.
#include "bridgelb/dem/laws.hpp"

#include <stdexcept>

#include "bridgelb/core/error.hpp"

namespace bridgelb::dem {

namespace {
template <class Id>
void add_family(std::vector<LawInfo>& r) {
    using F = Family<Id>;
    for_each_type<typename F::Laws>([&]<class L>() {
        r.push_back({F::name, L::name, int(index_of<L, typename F::Laws>), L::summary});
    });
}

template <class Id>
Id find(const std::string& name) {
    using F = Family<Id>;
    const std::size_t i = find_name<typename F::Laws>(name);
    if (i == F::Laws::size)
        throw InputError("unknown " + std::string(F::name) + " contact law '" + name + "'; known " +
                         F::name + " laws: " + join_names<typename F::Laws>());
    return Id(int(i));
}

template <class Id>
const char* name_of(Id id) {
    constexpr auto names = names_of<typename Family<Id>::Laws>();
    const auto i = std::size_t(int(id));
    if (i >= names.size()) throw std::out_of_range("dem::law_name: no such law id");
    return names[i];
}
}  // namespace

const std::vector<LawInfo>& law_registry() {
    static const std::vector<LawInfo> r = [] {
        std::vector<LawInfo> v;
        add_family<NormalLaw>(v);
        add_family<TangentialLaw>(v);
        add_family<RollingLaw>(v);
        add_family<CohesionLaw>(v);
        return v;
    }();
    return r;
}

std::string known_laws(const std::string& family, const std::string& sep) {
    std::string s;
    for (auto& l : law_registry())
        if (l.family == family) s += (s.empty() ? "" : sep) + l.name;
    return s;
}

NormalLaw normal_law(const std::string& n) {
    return find<NormalLaw>(n);
}
TangentialLaw tangential_law(const std::string& n) {
    return find<TangentialLaw>(n);
}
RollingLaw rolling_law(const std::string& n) {
    return find<RollingLaw>(n);
}
CohesionLaw cohesion_law(const std::string& n) {
    return find<CohesionLaw>(n);
}

const char* law_name(NormalLaw id) {
    return name_of(id);
}
const char* law_name(TangentialLaw id) {
    return name_of(id);
}
const char* law_name(RollingLaw id) {
    return name_of(id);
}
const char* law_name(CohesionLaw id) {
    return name_of(id);
}

}  // namespace bridgelb::dem
