#include "bridgelb/ibm/markers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bridgelb/core/error.hpp"
#include "bridgelb/ibm/delta.hpp"

namespace bridgelb::ibm {

int marker_count(double rm, double spacing) {
    return std::max(12, int(std::lround(4.0 * std::numbers::pi * rm * rm / (spacing * spacing))));
}

MarkerShell sphere_markers(double radius, double retraction, double spacing) {
    MarkerShell s;
    s.radius = radius - retraction;
    if (!(s.radius > 0) || !(spacing > 0))
        throw InputError("ibm: marker sphere radius " + std::to_string(s.radius) +
                         " dx (radius − retraction) and spacing must be positive");
    const int n = marker_count(s.radius, spacing);
    // Golden-angle spiral: z uniform in (−1, 1) (equal-area bands), azimuth advanced by the
    // golden angle so that neighbouring points never line up.
    const double ga = std::numbers::pi * (3.0 - std::sqrt(5.0));
    s.dir.resize(std::size_t(n));
    for (int k = 0; k < n; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / n;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = ga * k;
        s.dir[std::size_t(k)] = {r * std::cos(phi), r * std::sin(phi), z};
    }
    // Shell of thickness dx around the marker sphere, shared evenly (Uhlmann 2005).
    s.volume = std::numbers::pi / (3.0 * n) * (12.0 * s.radius * s.radius + 1.0);
    return s;
}

DeltaKernel delta_kernel_from_name(const std::string& name) {
    if (name == "roma3") return DeltaKernel::roma3;
    if (name == "peskin4") return DeltaKernel::peskin4;
    throw InputError("ibm: unknown delta kernel \"" + name + "\" (allowed: roma3, peskin4)");
}

}  // namespace bridgelb::ibm
