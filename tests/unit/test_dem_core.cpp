#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/dem/laws.hpp"
#include "bridgelb/dem/system.hpp"

using namespace bridgelb;
using namespace bridgelb::dem;

namespace {
Species grain(const std::string& name = "g") {
    Species s;
    s.name = name, s.density = 1150, s.youngs_modulus = 1e7, s.poisson_ratio = 0.3;
    s.restitution = 0.5, s.friction = 0.75, s.rolling_friction = 0.75, s.cohesion = 1e6;
    return s;
}

void add_box(System& s, const Vec3& lo, const Vec3& hi) {
    for (int k = 0; k < 3; ++k) {
        Vec3 n = Vec3::Zero();
        n[k] = -1;
        s.add_wall(geometry::make_half_space(n, -lo[k]));
        n[k] = 1;
        s.add_wall(geometry::make_half_space(n, hi[k]));
    }
}

// A cohesive bidisperse granular gas in a box, stirred so that contacts form at once: every
// law of the study is active.
void build_bed(System& s, std::uint64_t seed, std::size_t n) {
    const int a = s.add_species(grain());
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::Cdt, CohesionLaw::Sjkr};
    const double h = double(n) * 0.509e-9 / (1e-4 * 0.3);  // solids fraction 0.3
    add_box(s, Vec3(0, 0, 0), Vec3(10e-3, 10e-3, h));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(10e-3, 10e-3, h));
    req.count = n;
    req.seed = seed;
    req.mix = {{a, 1.0, SizeDistribution::classes({0.6e-3, 1.2e-3}, {0.5, 0.5}, SizeDistribution::Basis::Number)}};
    insert_random(s, req);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& v : s.particles().v) v = Vec3(g(rng), g(rng), g(rng));
}
}  // namespace

TEST(DemCombine, LiggghtsEffectiveModuli) {
    // Y* = 1/[(1−ν_i²)/Y_i + (1−ν_j²)/Y_j]; G* = 1/[2(2−ν_i)(1+ν_i)/Y_i + …] (REFERENCE §5.2).
    EXPECT_NEAR(y_star(1e7, 0.3, 1e7, 0.3), 1e7 / (2 * 0.91), 1e-6);
    EXPECT_NEAR(g_star(1e7, 0.3, 1e7, 0.3), 1e7 / (4 * 1.7 * 1.3), 1e-6);
    EXPECT_NEAR(y_star(1e7, 0.3, 1e9, 0.2), 1.0 / (0.91 / 1e7 + 0.96 / 1e9), 1e-6);
}

TEST(DemLaws, UnknownLawListsTheKnownOnes) {
    try {
        normal_law("hertzian");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("hooke, hertz"), std::string::npos) << e.what();
    }
    EXPECT_THROW(rolling_law("sds"), InputError);
    EXPECT_EQ(rolling_law("epsd"), RollingLaw::Epsd);
    EXPECT_EQ(cohesion_law("sjkr"), CohesionLaw::Sjkr);
}

TEST(DemSpecies, BadValuesAreRefused) {
    System s;
    Species g = grain();
    g.restitution = 0;
    EXPECT_THROW(s.add_species(g), InputError);
    g.restitution = 1.2;
    EXPECT_THROW(s.add_species(g), InputError);
    g = grain();
    g.youngs_modulus = -1;
    EXPECT_THROW(s.add_species(g), InputError);
}

TEST(DemTimeStep, RefusesAboveFifthOfRayleighTime) {
    // REFERENCE §5.2 example row: Y = 1e7, ν = 0.3, R = 1 mm, ρ = 2500 → t_R = 8.6540e-5 s.
    System s;
    Species g = grain();
    g.density = 2500;
    const int a = s.add_species(g);
    s.add_particle(Vec3::Zero(), 1e-3, a);
    const TimeStepReport r = s.time_step_report();
    EXPECT_NEAR(r.rayleigh, 8.6540e-5, 1e-8);
    EXPECT_NEAR(r.hertz, 2.0390e-4, 2e-7);
    try {
        s.advance(1, 2e-5);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("1.731e-05"), std::string::npos) << e.what();
    }
    s.params().dt_override = true;
    EXPECT_NO_THROW(s.advance(1, 2e-5));
}

TEST(DemThreads, OneAndTwoThreadsGiveTheSameTrajectories) {
    const int saved = omp_get_max_threads();
    std::vector<Vec3> x[2], w[2];
    for (int t = 0; t < 2; ++t) {
        omp_set_num_threads(t + 1);
        System s;
        build_bed(s, 11, 3000);
        s.advance(400, 1e-6);
        x[t] = s.particles().x, w[t] = s.particles().w;
        EXPECT_GT(s.pair_contacts(), 100u);
    }
    omp_set_num_threads(saved);
    double worst = 0;
    for (std::size_t i = 0; i < x[0].size(); ++i)
        worst = std::max(worst, (x[0][i] - x[1][i]).norm() + 1e-3 * (w[0][i] - w[1][i]).norm());
    // The gather order is fixed, so the trajectories agree to the last bit.
    EXPECT_EQ(worst, 0.0);
}

TEST(DemDeterminism, SameSeedSameThreadsIsBitwiseIdentical) {
    std::vector<Vec3> x[2], v[2];
    for (int t = 0; t < 2; ++t) {
        System s;
        build_bed(s, 5, 2500);
        s.advance(300, 1e-6);
        x[t] = s.particles().x, v[t] = s.particles().v;
    }
    ASSERT_EQ(x[0].size(), x[1].size());
    for (std::size_t i = 0; i < x[0].size(); ++i) {
        ASSERT_EQ(x[0][i], x[1][i]);
        ASSERT_EQ(v[0][i], v[1][i]);
    }
    System s2;
    build_bed(s2, 6, 2500);  // another seed gives another bed
    EXPECT_NE(s2.particles().x[0], x[0][0]);
}

TEST(DemWalls, MouthEdgeContactPushesAlongTheEdgeNormal) {
    // A grain in the pipe, touching the fracture mouth edge (y = √(r²−a²), z = a) from a
    // direction between the pipe-wall normal and the slot-face normal, where the edge is the
    // nearest wall point: the contact normal must point from the edge to the centre.
    geometry::WellboreDims d;
    auto fluid = geometry::make_wellbore(d);
    const double r = d.pipe_diameter / 2, a = d.aperture / 2, x = d.pipe_length / 2;
    const Vec3 edge(x, std::sqrt(r * r - a * a), a);
    const Vec3 dir = (Vec3(0, -edge.y(), -a) / r + Vec3(0, 0, -1)).normalized();
    const double R = 0.5e-3, delta = 1e-5;
    Params p;
    p.gravity.setZero();
    System s(p);
    Species g = grain();
    g.cohesion = 0;
    const int sp = s.add_species(g);
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::None, RollingLaw::None, CohesionLaw::None};
    s.add_wall(fluid);
    s.add_particle(edge + (R - delta) * dir, R, sp);
    s.compute_forces();
    const Vec3 f = s.particles().f[0];
    EXPECT_GT(f.norm(), 0);
    EXPECT_NEAR(f.normalized().dot(dir), 1.0, 1e-6);
    // Hertz magnitude at overlap δ against a wall of the default material.
    const double ys = y_star(g.youngs_modulus, g.poisson_ratio, 1e9, 0.3);
    EXPECT_NEAR(f.norm(), 4.0 / 3.0 * ys * std::sqrt(R * delta) * delta, 1e-6 * f.norm());
}

TEST(DemWalls, CentreInsideTheWallIsPushedOut) {
    Params p;
    p.gravity.setZero();
    System s(p);
    const int sp = s.add_species(grain());
    s.default_pair().laws = {NormalLaw::Hooke, TangentialLaw::None, RollingLaw::None, CohesionLaw::None};
    s.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));
    s.add_particle(Vec3(0, 0, -0.2e-3), 1e-3, sp);  // centre below the floor
    s.compute_forces();
    EXPECT_GT(s.particles().f[0].z(), 0);
}

TEST(DemNeighbour, HistorySurvivesRebuildsAndRemoval) {
    System s;
    build_bed(s, 3, 1500);
    s.advance(2000, 1e-6);
    const auto builds = s.neighbour_builds();
    EXPECT_GT(builds, 1u);
    const std::size_t n = s.particles().size();
    EXPECT_EQ(s.remove_particles([](std::size_t i) { return i % 2 == 0; }), (n + 1) / 2);
    EXPECT_NO_THROW(s.advance(10, 1e-6));
    EXPECT_EQ(s.particles().size(), n / 2);
}
