#include <gtest/gtest.h>

#include "bridgelb/geometry/sdf.hpp"

using namespace bridgelb;
using namespace bridgelb::geometry;

TEST(Sdf, BoxIsExactInsideAndOutside) {
    auto b = make_box(Vec3(0, 0, 0), Vec3(2, 2, 2));
    EXPECT_NEAR(b->sdf(Vec3(1, 1, 1)), -1.0, 1e-15);
    EXPECT_NEAR(b->sdf(Vec3(3, 1, 1)), 1.0, 1e-15);
    EXPECT_NEAR(b->sdf(Vec3(3, 3, 1)), std::sqrt(2.0), 1e-15);
}

TEST(Sdf, CylinderCapsAndSide) {
    auto c = make_cylinder(Vec3(0, 0, 0), Vec3(1, 0, 0), 1.0, 4.0);
    EXPECT_NEAR(c->sdf(Vec3(2, 0, 0)), -1.0, 1e-15);
    EXPECT_NEAR(c->sdf(Vec3(2, 3, 0)), 2.0, 1e-15);
    EXPECT_NEAR(c->sdf(Vec3(5, 0, 0)), 1.0, 1e-15);
}

TEST(Sdf, TransformMovesShape) {
    auto s = make_transform(make_sphere(Vec3(0, 0, 0), 1.0), rotation_between(Vec3(1, 0, 0), Vec3(0, 1, 0)),
                            Vec3(5, 0, 0));
    EXPECT_NEAR(s->sdf(Vec3(5, 0, 0)), -1.0, 1e-14);
    EXPECT_NEAR(s->sdf(Vec3(7, 0, 0)), 1.0, 1e-14);
}

TEST(Sdf, WellboreMouthEdgeIsTheNearestWall) {
    WellboreDims d;
    auto w = make_wellbore(d);
    const double r = d.pipe_diameter / 2, a = d.aperture / 2, x = d.pipe_length / 2;
    // A point inside the pipe facing the fracture mouth: the pipe wall there is cut away,
    // so the nearest wall is a mouth edge (the line y = sqrt(r²-a²), z = ±a), not the pipe
    // surface at radius r straight ahead.
    Vec3 p(x, r - 1e-3, 0.0);
    Vec3 q = w->closest_boundary_point(p);
    EXPECT_NEAR(q.x(), x, 1e-9);
    EXPECT_NEAR(q.y(), std::sqrt(r * r - a * a), 1e-9);
    EXPECT_NEAR(std::abs(q.z()), a, 1e-9);
    // Inside the slot the nearest wall is a slot face.
    Vec3 s(x, r + 5e-3, 0.5e-3);
    Vec3 qs = w->closest_boundary_point(s);
    EXPECT_NEAR(qs.z(), a, 1e-9);
    EXPECT_TRUE(w->inside(p));
    EXPECT_TRUE(w->inside(s));
    EXPECT_FALSE(w->inside(Vec3(x, -r - 1e-4, 0)));
}
