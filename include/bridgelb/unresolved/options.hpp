#pragma once
// Case-file options of the unresolved mode (section [unresolved], keys in
// src/unresolved/keys.cpp) turned into CouplingOptions in lattice units.
#include "bridgelb/config/case.hpp"
#include "bridgelb/unresolved/coupling.hpp"

namespace bridgelb::unresolved {

struct CaseOptions {
    CouplingOptions coupling;
    int dem_substeps = 100;
};

/// Reads [unresolved] for a lattice of spacing dx (m) and grains up to d_max (m): the kernel
/// width defaults to max(3 dx, 2 d_max); an explicit width below dx, a clamp outside (0, 1] or
/// an unknown drag law is an InputError (exit 2) naming the key.
CaseOptions read_options(const config::Case& c, double dx, double d_max);

/// Same checks from plain values (width in m), for callers without a case file.
CouplingOptions make_options(const std::string& drag, double width_m, double dx, double d_max,
                             double eps_min, double eps_max);

}  // namespace bridgelb::unresolved
