#include "bridgelb/coupling/coupler.hpp"

#include <fmt/format.h>

#include <map>

#include "bridgelb/core/error.hpp"

namespace bridgelb::coupling {
namespace {

struct Kind {
    CouplerFactory make;
    CouplerCheck check;
};

std::map<std::string, Kind>& registry() {
    static std::map<std::string, Kind> r;
    return r;
}

const Kind& find(const std::string& mode) {
    auto it = registry().find(mode);
    if (it == registry().end()) {
        std::string known;
        for (auto& [m, k] : registry()) known += (known.empty() ? "" : ", ") + m;
        throw InputError(fmt::format(
            "simulation.mode = \"{}\": this build has no {} coupling (coupled modes built in: {})",
            mode, mode, known.empty() ? "none" : known));
    }
    return it->second;
}

}  // namespace

std::vector<Vec3> Coupler::fluid_velocities_here(std::span<const Vec3> x) const {
    (void)x;
    throw RunError(fmt::format(
        "simulation.mode = \"{}\" gives no rank's share of the fluid velocity (its grains are "
        "not divided between the ranks)",
        mode()));
}

bool register_coupler(const std::string& mode, CouplerFactory make, CouplerCheck check) {
    registry()[mode] = Kind{make, check};
    return true;
}

std::unique_ptr<Coupler> make_coupler(const std::string& mode, const CouplerInput& in) {
    const Kind& k = find(mode);
    if (k.check) k.check(in);
    return k.make(in);
}

void check_coupler(const std::string& mode, const CouplerInput& in) {
    const Kind& k = find(mode);
    if (k.check) k.check(in);
}

bool has_coupler(const std::string& mode) {
    return registry().count(mode) > 0;
}

}  // namespace bridgelb::coupling
