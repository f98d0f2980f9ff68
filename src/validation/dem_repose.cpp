// Validation: angle of repose against rolling friction. A column of 800 spheres (d = 1.8–2.2 mm,
// Hertz + history + cdt, μ = 0.5) settles inside a cylinder of radius 10 mm on a floor; the
// cylinder is then removed and the column collapses into a heap. The heap angle is the slope
// of the outer surface (highest particle top per radial bin, fitted between 20 % and 80 % of
// the heap height). Rolling resistance models particle shape (Ai et al. 2011; the reference
// study calibrates μ_r against a repose angle, Goniva et al. 2012), so the angle must rise
// with μ_r: pass when it rises strictly over μ_r = 0, 0.1, 0.3, 0.75 (angles in the JSON).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {
namespace {

using namespace bridgelb::dem;

struct Heap {
    double angle_deg = 0, height = 0, radius = 0;
    std::vector<std::pair<double, double>> profile;
};

Heap heap_angle(const Particles& P, double bin) {
    Heap h;
    std::vector<double> top;
    for (std::size_t i = 0; i < P.size(); ++i) {
        const double rho = std::hypot(P.x[i].x(), P.x[i].y());
        const std::size_t b = std::size_t(rho / bin);
        if (b >= top.size()) top.resize(b + 1, 0.0);
        top[b] = std::max(top[b], P.x[i].z() + P.r[i]);
    }
    const double hmax = *std::max_element(top.begin(), top.end());
    // Least-squares line through the bins on the flank.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t b = 0; b < top.size(); ++b) {
        h.profile.push_back({(b + 0.5) * bin, top[b]});
        if (top[b] < 0.2 * hmax || top[b] > 0.8 * hmax) continue;
        const double x = (b + 0.5) * bin, y = top[b];
        sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
    }
    h.height = hmax;
    h.radius = top.size() * bin;
    if (n >= 2) {
        const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        h.angle_deg = std::atan(-slope) * 180 / M_PI;
    } else {
        h.angle_deg = std::atan(hmax / (top.size() * bin)) * 180 / M_PI;
    }
    return h;
}

Heap run_heap(double mur) {
    Params pr;
    pr.gravity = Vec3(0, 0, -9.81);
    System s(pr);
    Species sp;
    sp.name = "grain", sp.density = 2500, sp.youngs_modulus = 5e6, sp.poisson_ratio = 0.3;
    sp.restitution = 0.3, sp.friction = 0.5, sp.rolling_friction = mur;
    const int a = s.add_species(sp);
    s.set_wall_material({5e6, 0.3});
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::Cdt, CohesionLaw::None};
    const double rc = 10e-3;
    s.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));
    const int cyl = s.add_wall(geometry::make_cylinder(Vec3(0, 0, -1e-3), Vec3(0, 0, 1), rc, 1.0));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(-rc, -rc, 0), Vec3(rc, rc, 60e-3));
    req.count = 800;
    req.seed = 17;
    req.mix = {{a, 1.0, SizeDistribution::classes({1.8e-3, 2.0e-3, 2.2e-3}, {1 / 3.0, 1 / 3.0, 1 / 3.0},
                                                  SizeDistribution::Basis::Number)}};
    insert_random(s, req);
    const double dt = 1e-5;
    s.advance(12000, dt);  // settle in the cylinder
    s.set_wall_enabled(cyl, false);
    s.advance(25000, dt);  // collapse
    return heap_angle(s.particles(), 2e-3);
}

Result repose() {
    const double murs[] = {0.0, 0.1, 0.3, 0.75};
    nlohmann::json angles = nlohmann::json::array();
    std::vector<double> a;
    const std::string dir = output_dir();
    std::ofstream csv;
    if (!dir.empty()) csv.open(dir + "/dem-repose.csv"), csv << "mu_r,radius_m,height_m\n";
    for (double m : murs) {
        Heap h = run_heap(m);
        a.push_back(h.angle_deg);
        angles.push_back({{"mu_r", m}, {"angle_deg", h.angle_deg}, {"height_m", h.height}, {"radius_m", h.radius}});
        if (csv)
            for (auto& [x, y] : h.profile) csv << fmt::format("{},{:.5e},{:.5e}\n", m, x, y);
    }
    bool rising = true;
    double smallest_step = 1e9;
    for (std::size_t k = 1; k < a.size(); ++k) {
        rising = rising && a[k] > a[k - 1];
        smallest_step = std::min(smallest_step, a[k] - a[k - 1]);
    }
    Result r;
    r.name = "dem-repose";
    r.quantity = "heap angle rise from mu_r = 0 to 0.75 (deg); pass when the angle rises strictly at every step";
    r.value = a.back() - a.front();
    r.reference = 0;
    r.rel_error = rising ? 0.0 : 1.0;
    r.tolerance = 0.0;
    r.pass = rising;
    r.source = "rolling resistance as particle shape (Ai et al. 2011, Powder Technol. 206:269; Goniva et al. 2012)";
    r.extra = {{"angles", angles}, {"smallest_rise_deg", smallest_step}};
    return r;
}

BRIDGELB_VALIDATION("dem-repose", "DEM: heap angle of repose rises with rolling friction (column collapse)", repose);

}  // namespace
}  // namespace bridgelb::validation
