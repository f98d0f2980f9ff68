#include "bridgelb/geometry/scene.hpp"

#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

namespace bridgelb::geometry {

Scene build_scene(const config::Case& c) {
    Scene s;
    s.kind = c.str("geometry.shape");
    s.gravity = c.vec3("geometry.gravity");
    auto positive = [&](const char* key) {
        double v = c.real(key);
        if (!(v > 0)) c.fail(key, fmt::format("must be > 0 for geometry.shape = \"{}\" (got {:g})", s.kind, v));
        return v;
    };
    if (s.kind == "wellbore") {
        WellboreDims d;
        d.pipe_diameter = positive("geometry.pipe_diameter");
        d.pipe_length = positive("geometry.pipe_length");
        d.fracture_length = positive("geometry.fracture_length");
        d.fracture_height = positive("geometry.fracture_height");
        d.aperture = positive("geometry.aperture");
        if (d.fracture_length > d.pipe_length)
            c.fail("geometry.fracture_length",
                   fmt::format("{:g} m is longer than the pipe ({:g} m): shorten it or lengthen geometry.pipe_length",
                               d.fracture_length, d.pipe_length));
        if (d.aperture >= d.pipe_diameter)
            c.fail("geometry.aperture", fmt::format("{:g} m must be smaller than the pipe diameter {:g} m",
                                                    d.aperture, d.pipe_diameter));
        s.fluid = make_wellbore(d);
        s.aperture = d.aperture;
        s.pipe_diameter = d.pipe_diameter;
    } else if (s.kind == "slot") {
        double a = positive("geometry.aperture"), L = positive("geometry.slot_length"),
               H = positive("geometry.slot_height");
        s.fluid = make_box(Vec3(0, 0, -a / 2), Vec3(L, H, a / 2));
        s.aperture = a;
    } else if (s.kind == "pipe") {
        double D = positive("geometry.pipe_diameter"), L = positive("geometry.pipe_length");
        s.fluid = make_cylinder(Vec3(0, 0, 0), Vec3(1, 0, 0), D / 2, L);
        s.pipe_diameter = D;
    } else {  // box: the whole domain is fluid
        if (!c.has("geometry.domain_min") || !c.has("geometry.domain_max"))
            c.fail("geometry.shape", "a \"box\" needs geometry.domain_min and geometry.domain_max");
        s.fluid = make_box(c.vec3("geometry.domain_min"), c.vec3("geometry.domain_max"));
    }
    s.fluid->bounds(s.lo, s.hi);
    if (c.has("geometry.domain_min")) s.lo = c.vec3("geometry.domain_min");
    if (c.has("geometry.domain_max")) s.hi = c.vec3("geometry.domain_max");
    for (int i = 0; i < 3; ++i)
        if (!(s.hi[i] > s.lo[i]))
            c.fail("geometry.domain_max", fmt::format("the simulated box is empty along axis {} ({:g} ≥ {:g} m)",
                                                      "xyz"[i], s.lo[i], s.hi[i]));
    return s;
}

}  // namespace bridgelb::geometry
