// The drag-law registry's lookups and dispatch, generated from DragLaws (drag_law.hpp).
#include "bridgelb/unresolved/drag_law.hpp"

#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

namespace bridgelb::unresolved {

const std::vector<DragLawInfo>& drag_laws() {
    static const std::vector<DragLawInfo> t = [] {
        std::vector<DragLawInfo> v;
        for_each_type<DragLaws>([&]<class L>() {
            v.push_back({drag_law_id<L>, L::name, L::summary});
        });
        return v;
    }();
    return t;
}

std::string known_drag_laws() {
    return join_names<DragLaws>();
}

DragLaw drag_law(const std::string& name) {
    const std::size_t i = find_name<DragLaws>(name);
    if (i == DragLaws::size)
        throw InputError(fmt::format("unknown drag law '{}' (unresolved.drag); known: {}", name,
                                     known_drag_laws()));
    return DragLaw(int(i));
}

const std::string& drag_law_name(DragLaw law) {
    return drag_laws().at(std::size_t(law)).name;
}

double drag_coefficient(DragLaw law, double d, double eps, double slip, double rho, double mu) {
    return with_type_at<DragLaws>(std::size_t(law),
                                  [&]<class L>() { return L::coefficient(d, eps, slip, rho, mu); });
}

}  // namespace bridgelb::unresolved
