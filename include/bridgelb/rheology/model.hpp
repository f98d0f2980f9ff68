#pragma once
// The mud of a case: the `[rheology]` section read into SI objects (the only place that
// reads those keys; kernels get the lattice policy from rheology/mapping.hpp).
#include <optional>
#include <string>

#include "bridgelb/rheology/fann.hpp"
#include "bridgelb/rheology/law.hpp"
#include "bridgelb/rheology/mapping.hpp"

namespace bridgelb::config {
class Case;
}

namespace bridgelb::rheology {

struct Model {
    Law law;                     ///< SI
    std::optional<FannFit> fann; ///< when the law was fitted from rheology.fann readings
    ShearRange range;            ///< shear rates that must stay unclamped and stable
    ClampSettings clamp;
};

/// Reads `[rheology]`. Parameters given directly win over nothing; when rheology.fann is
/// given, the law is fitted to it (and giving both is an error). Throws InputError
/// (exit 2) for bad values, naming the key and the file:line.
Model from_case(const config::Case& c);

/// Shorthand: map_to_lattice(m.law, rho, dx, dt, m.range, m.clamp).
LatticeMap map_to_lattice(const Model& m, double rho, double dx, double dt);

/// What `bridgelb check` prints: the law, and the Fann fit when there is one.
std::string format(const Model& m);
nlohmann::json to_json(const Model& m);

}  // namespace bridgelb::rheology
