#include <gtest/gtest.h>
#include <omp.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/dem/laws.hpp"
#include "bridgelb/dem/output.hpp"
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
void build_bed(System& s, std::uint64_t seed, std::size_t n, RollingLaw rolling = RollingLaw::Cdt) {
    const int a = s.add_species(grain());
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, rolling, CohesionLaw::Sjkr};
    const double h = double(n) * 0.509e-9 / (1e-4 * 0.3);  // solids fraction 0.3
    add_box(s, Vec3(0, 0, 0), Vec3(10e-3, 10e-3, h));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(10e-3, 10e-3, h));
    req.count = n;
    req.seed = seed;
    req.mix = {
        {a, 1.0,
         SizeDistribution::classes({0.6e-3, 1.2e-3}, {0.5, 0.5}, SizeDistribution::Basis::Number)}};
    insert_random(s, req);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& v : s.particles().v) v = Vec3(g(rng), g(rng), g(rng));
}
}  // namespace

TEST(DemCombine, LiggghtsEffectiveModuli) {
    // Y* = 1/[(1−ν_i²)/Y_i + (1−ν_j²)/Y_j]; G* = 1/[2(2−ν_i)(1+ν_i)/Y_i + …] (docs/references.md §5.2).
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
    // docs/references.md §5.2 example row: Y = 1e7, ν = 0.3, R = 1 mm, ρ = 2500 → t_R = 8.6540e-5 s.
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
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::None, RollingLaw::None,
                             CohesionLaw::None};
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
    s.default_pair().laws = {NormalLaw::Hooke, TangentialLaw::None, RollingLaw::None,
                             CohesionLaw::None};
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

namespace {
// The restart case: a stirred cohesive bed of plain grains and shape-memory grains that start
// to grow during the first half, so expansion state and list growth cross the restart.
void build_restart_case(System& s) {
    const int a = s.add_species(grain("g"));
    Species smp = grain("smp");
    smp.expansion.enabled = true, smp.expansion.ratio = 1.15;
    smp.expansion.activation_time = 1.5e-4, smp.expansion.duration = 1e-3;
    smp.expansion.law = Expansion::Law::Linear;
    s.add_species(smp);
    (void)a;
    s.default_pair().laws = {NormalLaw::Hertz, TangentialLaw::History, RollingLaw::Cdt,
                             CohesionLaw::Sjkr};
    add_box(s, Vec3(0, 0, 0), Vec3(10e-3, 10e-3, 19e-3));
}
void fill_restart_case(System& s, std::size_t n) {
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(10e-3, 10e-3, 19e-3));
    req.count = n;
    req.seed = 17;
    const auto sizes =
        SizeDistribution::classes({0.6e-3, 1.2e-3}, {0.5, 0.5}, SizeDistribution::Basis::Number);
    req.mix = {{0, 0.5, sizes}, {1, 0.5, sizes}};
    insert_random(s, req);
    std::mt19937_64 rng(17);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& v : s.particles().v) v = Vec3(g(rng), g(rng), g(rng));
}
}  // namespace

TEST(DemState, ExportImportContinuesBitwise) {
    const int saved = omp_get_max_threads();
    const int N = 300;
    const double dt = 1e-6;
    for (int th : {1, 2}) {
        omp_set_num_threads(th);
        System straight;
        build_restart_case(straight);
        fill_restart_case(straight, 1000);
        straight.advance(2 * N, dt);

        System first;
        build_restart_case(first);
        fill_restart_case(first, 1000);
        first.advance(N, dt);
        const SystemState st = first.export_state();
        EXPECT_EQ(st.lists_valid, 1);
        EXPECT_EQ(st.forces_valid, 1);
        std::size_t sliding = 0, grown = 0;
        for (std::size_t k = 0; k < st.pair_touch.size(); ++k)
            sliding += st.pair_touch[k] && st.pair_shear[3 * k] != 0;
        for (std::size_t i = 0; i < st.particle_count(); ++i)
            grown += st.radius[i] > st.radius_programmed[i];
        EXPECT_GT(sliding, 20u);  // tangential history crosses the restart
        EXPECT_GT(grown, 100u);   // so does expansion

        System resumed;
        build_restart_case(resumed);
        resumed.import_state(st);
        EXPECT_EQ(resumed.time(), first.time());
        EXPECT_EQ(resumed.steps(), N);
        resumed.advance(N, dt);
        EXPECT_GT(resumed.neighbour_builds(), 0u);  // the list was rebuilt after the restart

        const Particles &a = straight.particles(), &b = resumed.particles();
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            ASSERT_EQ(a.x[i], b.x[i]) << "particle " << i << ", " << th << " thread(s)";
            ASSERT_EQ(a.v[i], b.v[i]) << i;
            ASSERT_EQ(a.w[i], b.w[i]) << i;
            ASSERT_EQ(a.r[i], b.r[i]) << i;
        }
        const SystemState sa = straight.export_state(), sb = resumed.export_state();
        EXPECT_EQ(sa.pair_i, sb.pair_i);
        EXPECT_EQ(sa.pair_j, sb.pair_j);
        EXPECT_EQ(sa.pair_shear, sb.pair_shear);
        EXPECT_EQ(sa.pair_roll, sb.pair_roll);
        EXPECT_EQ(sa.pair_touch, sb.pair_touch);
        EXPECT_EQ(sa.wall_shear, sb.wall_shear);
        EXPECT_EQ(sa.wall_touch, sb.wall_touch);
        EXPECT_EQ(sa.contact_force, sb.contact_force);
        EXPECT_EQ(sa.time, sb.time);
        EXPECT_EQ(sa.steps, sb.steps);
    }
    omp_set_num_threads(saved);
}

namespace {
// The touching contacts' springs keyed (smaller id, larger id, slot), sorted: what must survive.
std::vector<std::tuple<std::int64_t, std::int64_t, int, Vec3, Vec3>> springs(const System& s) {
    std::vector<std::tuple<std::int64_t, std::int64_t, int, Vec3, Vec3>> o;
    for (auto h : s.contact_history()) {
        if (h.b >= 0 && h.b < h.a) std::swap(h.a, h.b), h.shear = -h.shear, h.roll = -h.roll;
        o.emplace_back(h.a, h.b, h.slot, h.shear, h.roll);
    }
    std::sort(o.begin(), o.end(), [](const auto& a, const auto& b) {
        return std::tie(std::get<0>(a), std::get<1>(a), std::get<2>(a)) <
               std::tie(std::get<0>(b), std::get<1>(b), std::get<2>(b));
    });
    return o;
}
}  // namespace

// A state without lists (what a run on several ranks checkpoints, parallel::gather_state) holds
// only the touching contacts; import_state carries their springs by ids to the first list build
// and keeps the forces, so the next step drifts every grain bitwise as the run that wrote it
// and turns on every spring from the same value (a spring is the pair's alone: bitwise too).
TEST(DemState, StateWithoutListsCarriesTheSprings) {
    const double dt = 1e-6;
    System first;
    build_restart_case(first);
    fill_restart_case(first, 1000);
    first.advance(300, dt);
    const SystemState full = first.export_state();
    SystemState bare = full;
    bare.lists_valid = 0, bare.x_build.clear(), bare.r_build.clear();
    bare.pair_i.clear(), bare.pair_j.clear(), bare.pair_shear.clear(), bare.pair_roll.clear();
    bare.pair_fn.clear(), bare.pair_touch.clear();
    for (std::size_t k = 0; k < full.pair_i.size(); ++k)
        if (full.pair_touch[k]) {
            bare.pair_i.push_back(full.pair_i[k]), bare.pair_j.push_back(full.pair_j[k]);
            for (int c = 0; c < 3; ++c)
                bare.pair_shear.push_back(full.pair_shear[3 * k + std::size_t(c)]),
                    bare.pair_roll.push_back(full.pair_roll[3 * k + std::size_t(c)]);
            bare.pair_fn.push_back(0), bare.pair_touch.push_back(1);
        }
    for (auto* a : {&bare.wall_particle, &bare.wall_index, &bare.wall_slot}) a->clear();
    for (auto* a : {&bare.wall_shear, &bare.wall_roll, &bare.wall_point, &bare.wall_fn}) a->clear();
    bare.wall_touch.clear();
    for (std::size_t k = 0; k < full.wall_particle.size(); ++k)
        if (full.wall_touch[k]) {
            bare.wall_particle.push_back(full.wall_particle[k]);
            bare.wall_index.push_back(full.wall_index[k]),
                bare.wall_slot.push_back(full.wall_slot[k]);
            for (int c = 0; c < 3; ++c)
                bare.wall_shear.push_back(full.wall_shear[3 * k + std::size_t(c)]),
                    bare.wall_roll.push_back(full.wall_roll[3 * k + std::size_t(c)]),
                    bare.wall_point.push_back(0);
            bare.wall_fn.push_back(0), bare.wall_touch.push_back(1);
        }
    ASSERT_GT(bare.pair_i.size(), 100u);  // many springs cross the restart
    ASSERT_GT(bare.wall_particle.size(), 10u);

    System resumed;
    build_restart_case(resumed);
    resumed.import_state(bare);
    // Before any step the springs wait for the list build; exporting keeps them.
    const SystemState again = resumed.export_state();
    EXPECT_EQ(again.lists_valid, 0);
    EXPECT_EQ(again.forces_valid, 1);
    EXPECT_EQ(again.pair_i.size(), bare.pair_i.size());
    EXPECT_EQ(again.wall_particle.size(), bare.wall_particle.size());

    const auto before = springs(first);
    first.advance(1, dt);
    resumed.advance(1, dt);
    const Particles &a = first.particles(), &b = resumed.particles();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.x[i], b.x[i]) << "particle " << i;
    const auto sa = springs(first), sb = springs(resumed);
    ASSERT_EQ(sa.size(), sb.size());
    for (std::size_t k = 0; k < sa.size(); ++k) {
        ASSERT_EQ(std::get<0>(sa[k]), std::get<0>(sb[k])) << k;
        ASSERT_EQ(std::get<1>(sa[k]), std::get<1>(sb[k])) << k;
        ASSERT_EQ(std::get<3>(sa[k]), std::get<3>(sb[k])) << "spring " << k;
        ASSERT_EQ(std::get<4>(sa[k]), std::get<4>(sb[k])) << "rolling spring " << k;
    }
    EXPECT_NE(sa, before);  // the springs did turn on during the step
}

// A state exported between a grain's arrival and the next list build (the coupled loop's
// checkpoint after an injection or an outlet) holds the old lists' touching springs, as that
// build would take them over: the resumed system goes on bitwise (regression: they were lost,
// and a restarted pour drifted at 1e-7 from the straight run).
TEST(DemState, ExportBeforeTheRebuildKeepsTheSprings) {
    const double dt = 1e-6;
    System straight, first;
    for (System* s : {&straight, &first}) {
        build_restart_case(*s);
        fill_restart_case(*s, 1000);
        s->advance(300, dt);
        s->add_particle(Vec3(5e-3, 5e-3, 18e-3), 0.4e-3, 0);
    }
    const SystemState st = first.export_state();
    EXPECT_EQ(st.lists_valid, 0);  // the new grain needs a build
    std::size_t sliding = 0;
    for (std::size_t k = 0; k < st.pair_i.size(); ++k) sliding += st.pair_shear[3 * k] != 0;
    EXPECT_GT(sliding, 20u);  // the springs are in the state
    System resumed;
    build_restart_case(resumed);
    resumed.import_state(st);
    straight.advance(50, dt);
    resumed.advance(50, dt);
    const Particles &a = straight.particles(), &b = resumed.particles();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.x[i], b.x[i]) << "particle " << i;
        ASSERT_EQ(a.w[i], b.w[i]) << "particle " << i;
    }
}

TEST(DemState, ImportRefusesAStateThatDoesNotFit) {
    System s;
    build_restart_case(s);
    fill_restart_case(s, 200);
    s.advance(10, 1e-6);
    SystemState st = s.export_state();
    {
        SystemState bad = st;
        bad.v.pop_back();
        System t;
        build_restart_case(t);
        try {
            t.import_state(bad);
            FAIL();
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("'v'"), std::string::npos) << e.what();
        }
    }
    {
        SystemState bad = st;
        bad.species[3] = 7;
        System t;
        build_restart_case(t);
        EXPECT_THROW(t.import_state(bad), InputError);
    }
    System other;  // built from another case: one wall instead of six
    other.add_species(grain("g"));
    other.add_species(grain("smp"));
    other.add_wall(geometry::make_half_space(Vec3(0, 0, -1), 0.0));
    EXPECT_THROW(other.import_state(st), InputError);
}

TEST(DemExternalLoad, ALoadChangedBetweenAdvancesActsFromTheFirstHalfKick) {
    Params p;
    p.gravity.setZero();
    System s(p);
    const int sp = s.add_species(grain());
    s.add_particle(Vec3::Zero(), 0.5e-3, sp);
    const double m = s.particles().m[0], dt = 1e-6;
    s.advance(1, dt);  // no load: stays at rest, forces evaluated (and stored) with zero load
    ASSERT_EQ(s.particles().v[0], Vec3::Zero());
    const Vec3 F(2e-3, 0, -1e-3), T(0, 1e-9, 0);
    s.set_external_load(0, F, T);
    const int nsub = 5;
    s.advance(nsub, dt);  // the load is held for every substep, the first half-kick included
    const double inv_i = s.particles().inv_i[0];
    EXPECT_NEAR((s.particles().v[0] - nsub * dt * F / m).norm(), 0.0, 1e-12 * (dt * F / m).norm());
    EXPECT_NEAR((s.particles().w[0] - nsub * dt * inv_i * T).norm(), 0.0,
                1e-12 * (dt * inv_i * T).norm());
    EXPECT_EQ(s.particles().f[0], F);
    // Writing the vector directly (the older coupling interface) is refreshed the same way.
    s.external_force()[0] = -F;
    s.external_torque()[0] = Vec3::Zero();
    const Vec3 v0 = s.particles().v[0];
    s.advance(1, dt);
    EXPECT_NEAR((s.particles().v[0] - (v0 - dt * F / m)).norm(), 0.0, 1e-12 * (dt * F / m).norm());
    // So is gravity changed between calls.
    s.external_force()[0].setZero();
    s.params().gravity = Vec3(0, 0, -9.81);
    const Vec3 v1 = s.particles().v[0];
    s.advance(2, dt);
    EXPECT_NEAR(s.particles().v[0].z() - v1.z(), -2 * dt * 9.81, 1e-15);
}

TEST(DemSort, SpatialSortRenumbersWithoutChangingTheMotion) {
    // Without the cdt rolling torque, which flips with the sign of ω_r and so turns a last-bit
    // difference into a different motion at once (Ai et al. 2011).
    System a, b;
    build_bed(a, 9, 1500, RollingLaw::None);
    build_bed(b, 9, 1500, RollingLaw::None);
    a.advance(200, 1e-6), b.advance(200, 1e-6);
    const std::size_t touching = b.pair_contacts();
    const auto order = b.sort_spatially();
    ASSERT_EQ(order.size(), b.particles().size());
    std::size_t moved = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
        moved += order[k] != k;
        ASSERT_EQ(b.particles().id[k], a.particles().id[order[k]]);
        ASSERT_EQ(b.particles().x[k], a.particles().x[order[k]]);
    }
    EXPECT_GT(moved, order.size() / 2);
    EXPECT_EQ(b.pair_contacts(), touching);  // history carried over to the new numbering
    a.advance(200, 1e-6), b.advance(200, 1e-6);
    double worst = 0;
    for (std::size_t k = 0; k < order.size(); ++k)
        worst = std::max(worst, (b.particles().x[k] - a.particles().x[order[k]]).norm());
    EXPECT_LT(worst, 1e-12);  // only the summation order changed: round-off, not a new motion
}

// The contact list carries each contact's whole force: summed over a grain's contacts, fn n +
// ft (n from the other centre, or the wall point, to the grain) is the DEM's contact force on
// it, also right after a removal (the lists are renumbered with their forces). The contacts VTP
// holds the arrays of dem/output.hpp, and a per-grain label goes onto the contacts whose grains
// share it.
TEST(DemContacts, ListAndVtpCarryNormalTangentialForceCohesionAndLabels) {
    Params p;
    p.gravity.setZero();
    System s(p);
    build_bed(s, 5, 800);
    s.advance(3000, 1e-6);
    auto check_sums = [&](const char* when) {
        const auto& P = s.particles();
        std::vector<Vec3> sum(P.size(), Vec3::Zero());
        double fmax = 0, tmax = 0;
        std::size_t pairs = 0, cohesive_pairs = 0;
        for (const auto& c : s.contacts()) {
            const Vec3 f = c.fn * (c.xi - c.xj).normalized() + c.ft;
            sum[std::size_t(c.i)] += f;
            if (c.j >= 0) sum[std::size_t(c.j)] -= f, ++pairs, cohesive_pairs += c.cohesive;
            fmax = std::max(fmax, f.norm()), tmax = std::max(tmax, c.ft.norm());
        }
        ASSERT_GT(pairs, 100u) << when;
        EXPECT_GT(tmax, 1e-3 * fmax) << when << ": friction acts in a stirred bed";
        EXPECT_EQ(cohesive_pairs, pairs) << when << ": sjkr with 1 MJ/m³ acts at every pair";
        double err = 0;
        for (std::size_t i = 0; i < P.size(); ++i) err = std::max(err, (sum[i] - P.f[i]).norm());
        EXPECT_LT(err, 1e-9 * fmax) << when;
    };
    check_sums("after 3000 steps");
    // Removing grains keeps the other contacts with their forces (by stable id and partner).
    auto keyed = [&] {
        const auto& P = s.particles();
        std::map<std::tuple<long long, long long, int>, std::pair<double, Vec3>> m;
        for (const auto& c : s.contacts())
            m[{P.id[std::size_t(c.i)], c.j >= 0 ? P.id[std::size_t(c.j)] : -1, c.j < 0 ? c.j : 0}] =
                {c.fn, c.ft};
        return m;
    };
    const auto before = keyed();
    std::set<long long> gone;
    for (std::size_t i = 0; i < s.particles().size(); i += 3) gone.insert(s.particles().id[i]);
    s.remove_particles([](std::size_t i) { return i % 3 == 0; });
    const auto after = keyed();
    std::size_t kept = 0;
    for (const auto& [k, v] : before)
        kept += !gone.count(std::get<0>(k)) && !gone.count(std::get<1>(k));
    EXPECT_EQ(after.size(), kept);
    for (const auto& [k, v] : after) {
        ASSERT_TRUE(before.count(k));
        EXPECT_EQ(v.first, before.at(k).first);
        EXPECT_EQ(v.second, before.at(k).second);
    }
    s.advance(10, 1e-6);
    check_sums("after the removal and 10 steps");

    // Label: grains 0–9 in group 7, others none; a contact is 7 when both its grains are (or its
    // one grain, at a wall).
    const std::size_t n = s.particles().size();
    std::vector<long long> group(n, -1);
    for (std::size_t i = 0; i < 10 && i < n; ++i) group[i] = 7;
    const auto cs = s.contacts();
    const std::string path =
        (std::filesystem::temp_directory_path() / "bridgelb_contacts_test.vtp").string();
    write_contacts_vtp(path, s, {}, {{"bridge", group}});
    vtkNew<vtkXMLPolyDataReader> r;
    r->SetFileName(path.c_str());
    r->Update();
    vtkPolyData* pd = r->GetOutput();
    ASSERT_EQ(pd->GetNumberOfLines(), vtkIdType(cs.size()));
    auto* cd = pd->GetCellData();
    for (const char* name : {"normal_force", "tangential_force", "cohesive", "wall", "bridge"})
        ASSERT_NE(cd->GetArray(name), nullptr) << name;
    EXPECT_EQ(cd->GetArray("tangential_force")->GetNumberOfComponents(), 3);
    for (std::size_t k = 0; k < cs.size(); ++k) {
        const auto& c = cs[k];
        const vtkIdType id = vtkIdType(k);
        EXPECT_EQ(cd->GetArray("normal_force")->GetTuple1(id), c.fn);
        EXPECT_EQ(cd->GetArray("tangential_force")->GetComponent(id, 1), c.ft.y());
        EXPECT_EQ(cd->GetArray("cohesive")->GetTuple1(id), c.cohesive ? 1.0 : 0.0);
        const bool in = group[std::size_t(c.i)] == 7 && (c.j < 0 || group[std::size_t(c.j)] == 7);
        EXPECT_EQ(cd->GetArray("bridge")->GetTuple1(id), in ? 7.0 : -1.0) << k;
    }
    std::filesystem::remove(path);
}

TEST(DemContacts, NoCohesionLawNoCohesiveContact) {
    Params p;
    p.gravity.setZero();
    System s(p);
    build_bed(s, 6, 400);
    s.default_pair().laws.cohesion = CohesionLaw::None;
    s.advance(2000, 1e-6);
    const auto cs = s.contacts();
    ASSERT_FALSE(cs.empty());
    for (const auto& c : cs) EXPECT_FALSE(c.cohesive);
}
