#pragma once
// The one registry of contact laws, keyed by their case-file names (as LAMMPS's granular
// sub-models are). A species pair picks one law per family; the force kernel is a template
// instantiated once per combination (Kernel in src/dem/system.cpp), chosen through LawSet::index().
#include <string>
#include <vector>

namespace bridgelb::dem {

enum class NormalLaw { Hooke = 0, Hertz = 1 };
enum class TangentialLaw { None = 0, History = 1 };
enum class RollingLaw { None = 0, Cdt = 1, Epsd = 2 };
enum class CohesionLaw { None = 0, Sjkr = 1 };

struct LawSet {
    NormalLaw normal = NormalLaw::Hertz;
    TangentialLaw tangential = TangentialLaw::History;
    RollingLaw rolling = RollingLaw::None;
    CohesionLaw cohesion = CohesionLaw::None;
    static constexpr int count = 2 * 2 * 3 * 2;
    /// Dense index 0..count-1 of the combination (kernel table index).
    int index() const {
        return ((int(normal) * 2 + int(tangential)) * 3 + int(rolling)) * 2 + int(cohesion);
    }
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
/// The known names of one family, e.g. "hooke, hertz".
std::string known_laws(const std::string& family);

}  // namespace bridgelb::dem
