#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/dem/psd.hpp"

using namespace bridgelb;
using namespace bridgelb::dem;

namespace {
Species grain(const std::string& n) {
    Species s;
    s.name = n, s.density = 2500, s.youngs_modulus = 1e7;
    return s;
}
}  // namespace

TEST(DemPsd, TenThousandInsertedParticlesReproduceD10D50D90) {
    // Request by volume, like the reference study's SMP (D50 = 1.637 mm, 0.6–2.14 mm; Lee et
    // al. 2022 §2.4): d10 = 1.25 mm, d50 = 1.637 mm, d90 = 2.144 mm (lognormal: d50² = d10·d90).
    // Volume percentiles of a number sample are noisy in the upper tail, hence a PSD no
    // wider than the study's; the wide number-basis case is checked below.
    const double d10 = 1.25e-3, d50 = 1.637e-3, d90 = 2.144e-3;
    System s;
    const int a = s.add_species(grain("lcm"));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(0.15, 0.15, 0.15));
    req.count = 10000;
    req.seed = 2024;
    req.mix = {{a, 1.0, SizeDistribution::lognormal(d10, d50, d90, SizeDistribution::Basis::Volume)}};
    auto rep = insert_random(s, req);
    ASSERT_EQ(rep.inserted, 10000u);
    std::vector<double> d;
    for (double r : s.particles().r) d.push_back(2 * r);
    EXPECT_NEAR(volume_percentile(d, 0.1) / d10, 1.0, 0.03);
    EXPECT_NEAR(volume_percentile(d, 0.5) / d50, 1.0, 0.03);
    EXPECT_NEAR(volume_percentile(d, 0.9) / d90, 1.0, 0.03);
    // A wide PSD by number (d90/d10 = 7, the study spans 0.2–2.6 mm): number percentiles.
    {
        System s2;
        const int b = s2.add_species(grain("wide"));
        InsertRequest r2 = req;
        r2.region = geometry::make_box(Vec3(0, 0, 0), Vec3(0.12, 0.12, 0.12));
        r2.mix = {{b, 1.0, SizeDistribution::lognormal(0.3e-3, 0.8e-3, 0.8e-3 * 0.8 / 0.3, SizeDistribution::Basis::Number)}};
        insert_random(s2, r2);
        std::vector<double> dn;
        for (double r : s2.particles().r) dn.push_back(2 * r);
        std::sort(dn.begin(), dn.end());
        EXPECT_NEAR(dn[1000] / 0.3e-3, 1.0, 0.03);
        EXPECT_NEAR(dn[5000] / 0.8e-3, 1.0, 0.03);
        EXPECT_NEAR(dn[9000] / (0.8e-3 * 0.8 / 0.3), 1.0, 0.03);
    }
    // No two inserted particles overlap.
    const auto& P = s.particles();
    std::size_t bad = 0;
    for (std::size_t i = 0; i < 2000; ++i)
        for (std::size_t j = i + 1; j < P.size(); ++j) bad += (P.x[i] - P.x[j]).norm() < P.r[i] + P.r[j];
    EXPECT_EQ(bad, 0u);
}

TEST(DemPsd, DiscreteClassesAndSieveByVolume) {
    std::mt19937_64 rng(1);
    // Equal volume of 1 mm and 2 mm grains: 8 small per large by number.
    auto c = SizeDistribution::classes({1e-3, 2e-3}, {0.5, 0.5}, SizeDistribution::Basis::Volume);
    int small = 0, n = 90000;
    for (int k = 0; k < n; ++k) small += c.sample(rng) < 1.5e-3;
    EXPECT_NEAR(double(small) / n, 8.0 / 9.0, 0.01);
    // Sieve table: half the volume between 0.5 and 1 mm, half between 1 and 2 mm.
    auto s = SizeDistribution::sieve({0.5e-3, 1e-3, 2e-3}, {0.0, 0.5, 1.0}, SizeDistribution::Basis::Volume);
    std::vector<double> d;
    for (int k = 0; k < 200000; ++k) d.push_back(s.sample(rng));
    EXPECT_NEAR(volume_percentile(d, 0.5) / 1e-3, 1.0, 0.03);
}

TEST(DemPsd, FractionsNotSummingToOneAreRefused) {
    try {
        SizeDistribution::classes({1e-3, 2e-3}, {0.5, 0.6}, SizeDistribution::Basis::Volume);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("PSD fractions sum to 1.1, not 1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(SizeDistribution::sieve({1e-3, 2e-3}, {0.0, 0.9}, SizeDistribution::Basis::Volume), InputError);
    EXPECT_THROW(SizeDistribution::lognormal(1e-3, 0.5e-3, 2e-3, SizeDistribution::Basis::Volume), InputError);
}

TEST(DemInsert, ImpossibleVolumeFractionSaysHowFarItGot) {
    System s;
    const int a = s.add_species(grain("g"));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(10e-3, 10e-3, 10e-3));
    req.volume_fraction = 0.6;  // above random sequential addition's jamming limit (≈ 0.38)
    req.max_attempts = 300;
    req.mix = {{a, 1.0, SizeDistribution::classes({1e-3}, {1.0}, SizeDistribution::Basis::Volume)}};
    try {
        insert_random(s, req);
        FAIL();
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("insertion stopped at volume fraction"), std::string::npos) << m;
        EXPECT_NE(m.find("of the requested 0.6"), std::string::npos) << m;
    }
}

TEST(DemInsert, CentrePlacementFillsABoxThinnerThanTheGrains) {
    // A 1 mm thick box cannot hold a whole 2 mm grain; with placement by centre it holds their
    // centres, each grain inside the container, clear of the others.
    System s;
    const int a = s.add_species(grain("g"));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 2e-3), Vec3(20e-3, 20e-3, 3e-3));
    req.count = 20;
    req.mix = {{a, 1.0, SizeDistribution::classes({2e-3}, {1.0}, SizeDistribution::Basis::Volume)}};
    EXPECT_THROW(insert_random(s, req), InputError);  // whole grains: no room at all
    System s2;
    const int b = s2.add_species(grain("g"));
    req.mix[0].species = b;
    req.whole_grain_inside = false;
    req.container = geometry::make_box(Vec3(0, 0, 0), Vec3(20e-3, 20e-3, 3.5e-3));
    const auto rep = insert_random(s2, req);
    ASSERT_EQ(rep.inserted, 20u);
    const auto& P = s2.particles();
    for (std::size_t i = 0; i < P.size(); ++i) {
        EXPECT_GE(P.x[i].z(), 2e-3);
        EXPECT_LE(P.x[i].z(), 3e-3);
        EXPECT_LE(req.container->sdf(P.x[i]), -P.r[i] + 1e-15);  // the whole grain in the container
        EXPECT_LE(P.x[i].z() + P.r[i], 3.5e-3 + 1e-15);
        for (std::size_t j = 0; j < i; ++j) EXPECT_GE((P.x[i] - P.x[j]).norm(), P.r[i] + P.r[j]);
    }
    // some grains reach out of the box (above z = 3 mm), as the rule allows
    bool out = false;
    for (std::size_t i = 0; i < P.size(); ++i) out = out || P.x[i].z() + P.r[i] > 3e-3;
    EXPECT_TRUE(out);
}

TEST(DemInsert, SpeciesMixedByVolume) {
    System s;
    const int a = s.add_species(grain("smp")), b = s.add_species(grain("caco3"));
    InsertRequest req;
    req.region = geometry::make_box(Vec3(0, 0, 0), Vec3(30e-3, 30e-3, 30e-3));
    req.volume_fraction = 0.2;
    req.mix = {{a, 0.3, SizeDistribution::classes({1.6e-3}, {1.0}, SizeDistribution::Basis::Volume)},
               {b, 0.7, SizeDistribution::classes({0.4e-3, 0.8e-3}, {0.5, 0.5}, SizeDistribution::Basis::Volume)}};
    auto rep = insert_random(s, req);
    EXPECT_NEAR(rep.volume_fraction, 0.2, 0.01);
    double va = 0, vb = 0;
    for (std::size_t i = 0; i < s.particles().size(); ++i)
        (s.particles().species[i] == a ? va : vb) += std::pow(s.particles().r[i], 3);
    EXPECT_NEAR(va / (va + vb), 0.3, 0.01);
}

TEST(DemInject, StreamCarriesTheSetSolidsFlux) {
    Params p;
    p.gravity.setZero();
    System s(p);
    const int a = s.add_species(grain("g"));
    InjectRequest r;
    r.centre = Vec3(0, 0, 0), r.direction = Vec3(1, 0, 0), r.axis_u = Vec3(0, 1, 0);
    r.half_u = r.half_v = 5e-3;
    r.concentration = 0.05, r.speed = 0.5;
    r.mix = {{a, 1.0, SizeDistribution::classes({0.5e-3}, {1.0}, SizeDistribution::Basis::Volume)}};
    Injector inj(r);
    double t = 0;
    for (int k = 0; k < 100; ++k) {
        inj.step(s);
        s.advance(100, 1e-6);
        t += 1e-4;
    }
    inj.step(s);
    const double v = s.particles().size() * M_PI / 6 * std::pow(0.5e-3, 3);
    const double expect = r.concentration * r.speed * inj.area() * s.time();
    EXPECT_NEAR(v / expect, 1.0, 0.02);
}

// coupling.inject_rate = "fluid": the driver sets the stream speed from the fluid each step.
// The solids volume then follows the integral of that speed, and an outward flow injects none.
TEST(DemInject, RateFollowsTheSpeedSetEachStep) {
    Params p;
    p.gravity.setZero();
    System s(p);
    const int a = s.add_species(grain("g"));
    InjectRequest r;
    r.centre = Vec3(0, 0, 0), r.direction = Vec3(1, 0, 0), r.axis_u = Vec3(0, 1, 0);
    r.radius = 6e-3;
    r.concentration = 0.05, r.speed = 0.5;
    r.mix = {{a, 1.0, SizeDistribution::classes({0.5e-3}, {1.0}, SizeDistribution::Basis::Volume)}};
    Injector inj(r);
    inj.set_speed(-0.2);  // flowing out: nothing enters
    for (int k = 0; k < 20; ++k) inj.step(s), s.advance(100, 1e-6);
    inj.step(s);
    EXPECT_EQ(s.particles().size(), 0u);
    // Each step() books the time since the previous call at the speed set just before it.
    double carried = 0, t_prev = s.time();
    for (int k = 0; k < 100; ++k) {
        const double u = 0.1 + 0.4 * (k % 2);  // alternating 0.1 / 0.5 m/s
        inj.set_speed(u);
        inj.step(s);
        carried += u * (s.time() - t_prev), t_prev = s.time();
        s.advance(100, 1e-6);
    }
    inj.set_speed(0.1);
    inj.step(s);
    carried += 0.1 * (s.time() - t_prev);
    const double v = s.particles().size() * M_PI / 6 * std::pow(0.5e-3, 3);
    EXPECT_NEAR(v / (r.concentration * carried * inj.area()), 1.0, 0.03);
    // Sample points cover the disk: 32, all inside, their mean at the centre.
    const auto pts = inj.inlet_points();
    ASSERT_EQ(pts.size(), 32u);
    Vec3 mean = Vec3::Zero();
    for (const Vec3& x : pts) {
        EXPECT_LT(x.norm(), r.radius);
        EXPECT_NEAR(x.x(), 0.0, 1e-15);
        mean += x / double(pts.size());
    }
    EXPECT_LT(mean.norm(), 1e-4 * r.radius);
}

TEST(DemExpansion, GrowsByTheTimeLawAfterActivation) {
    Params p;
    p.gravity.setZero();
    System s(p);
    Species g = grain("smp");
    g.expansion.enabled = true;
    g.expansion.ratio = 1.5;
    g.expansion.activation_time = 1e-3;
    g.expansion.law = Expansion::Law::Linear;
    g.expansion.duration = 2e-3;
    g.expansion.conserve_mass = true;
    const int a = s.add_species(g);
    s.add_particle(Vec3::Zero(), 1e-3, a);
    const double m0 = s.particles().m[0];
    s.advance(500, 1e-6);  // t = 0.5 ms: not active yet
    EXPECT_EQ(s.particles().active[0], 0);
    EXPECT_DOUBLE_EQ(s.particles().r[0], 1e-3);
    s.advance(1500, 1e-6);  // t = 2 ms: halfway through the ramp
    EXPECT_EQ(s.particles().active[0], 1);
    EXPECT_NEAR(s.particles().r[0], 1.25e-3, 1e-8);
    EXPECT_DOUBLE_EQ(s.particles().m[0], m0);  // mass kept: density falls
    s.advance(3000, 1e-6);
    EXPECT_NEAR(s.particles().r[0], 1.5e-3, 1e-12);

    // Temperature activation through the coupling hook.
    System s2(p);
    g.expansion.trigger = Expansion::Trigger::Temperature;
    g.expansion.activation_temperature = 422;
    g.expansion.conserve_mass = false;
    const int b = s2.add_species(g);
    s2.add_particle(Vec3::Zero(), 1e-3, b);
    s2.advance(100, 1e-6);
    EXPECT_EQ(s2.particles().active[0], 0);
    s2.temperature()[0] = 430;
    s2.advance(2100, 1e-6);
    EXPECT_EQ(s2.particles().active[0], 1);
    EXPECT_GT(s2.particles().m[0], 1.5 * 2500 * 4.0 / 3.0 * M_PI * 1e-9);  // density kept: mass grew
}

// The reference-study blend (cases/reference-study/*: granular 0.2/0.5/1.0 mm at 0.2/0.4/0.4 by
// volume, SMP lognormal d10/d50/d90 = 1.25/1.637/2.144 mm in 0.6–2.6 mm; 1:1 by volume, Lee et
// al. 2022 §2.4), injected at 15 vol%. The keys are volume shares: the injected solids must
// split 1:1 by volume between the species (drawn by number, as before this test, the stream
// was ~99 vol% SMP) and along each PSD by volume, and carry concentration × speed × area.
// The grains are cleared after each call, as if the stream carried them off, so the test runs
// the injector alone (no DEM steps).
TEST(DemInject, BlendOfTwoSpeciesSplitsByVolume) {
    Params p;
    p.gravity.setZero();
    System s(p);
    const int gran = s.add_species(grain("granular")), smp = s.add_species(grain("smp"));
    const auto V = SizeDistribution::Basis::Volume;
    InjectRequest r;
    r.centre = Vec3(0, 0, 0), r.direction = Vec3(1, 0, 0), r.axis_u = Vec3(0, 1, 0);
    r.half_u = r.half_v = 10e-3;
    r.concentration = 0.15, r.speed = 0.5;
    r.mix = {
        {gran, 0.5, SizeDistribution::classes({0.2e-3, 0.5e-3, 1.0e-3}, {0.2, 0.4, 0.4}, V)},
        {smp, 0.5, SizeDistribution::lognormal(1.25e-3, 1.637e-3, 2.144e-3, V, 0.6e-3, 2.6e-3)}};
    Injector inj(r);
    const double dt = 1e-4;
    const int calls = 4000;
    double v_species[2] = {0, 0}, v_class[3] = {0, 0, 0};
    std::size_t n_species[2] = {0, 0};
    std::vector<double> d_smp;
    for (int k = 1; k <= calls; ++k) {
        s.set_time(k * dt);
        inj.step(s);
        const auto& P = s.particles();
        for (std::size_t i = 0; i < P.size(); ++i) {
            const double d = 2 * P.r[i], v = M_PI / 6 * d * d * d;
            const int q = P.species[i] == gran ? 0 : 1;
            v_species[q] += v, ++n_species[q];
            if (q == 0)
                v_class[d < 0.35e-3 ? 0 : d < 0.75e-3 ? 1 : 2] += v;
            else
                d_smp.push_back(d);
        }
        s.remove_particles([](std::size_t) { return true; });
    }
    const double v_total = v_species[0] + v_species[1];
    std::printf(
        "injected %zu granular + %zu SMP grains; SMP share %.4f of the solids volume; "
        "granular classes %.4f/%.4f/%.4f; rate / (c u A) = %.5f\n",
        n_species[0], n_species[1], v_species[1] / v_total, v_class[0] / v_species[0],
        v_class[1] / v_species[0], v_class[2] / v_species[0],
        v_total / (r.concentration * r.speed * inj.area() * calls * dt));
    ASSERT_GE(n_species[0] + n_species[1], 2000u);
    // Species by volume, within 2 % of the keys' 0.5 / 0.5.
    EXPECT_NEAR(v_species[1] / v_total / 0.5, 1.0, 0.02);
    EXPECT_NEAR(v_species[0] / v_total / 0.5, 1.0, 0.02);
    // The solids rate: concentration × the stream's volume flux through the inlet, within 2 %.
    EXPECT_NEAR(v_total / (r.concentration * r.speed * inj.area() * calls * dt), 1.0, 0.02);
    // Within each species, its PSD by volume. Granular classes: the volume share f of a class
    // drawn with number share p scatters by ~f·sqrt((1 − p)/(N p)) over N grains: for the 1 mm
    // class (p = 0.014, ~4600 of N ≈ 330000 grains) 0.006, so 0.02 is 3.4 sigma.
    EXPECT_NEAR(v_class[0] / v_species[0], 0.2, 0.02);
    EXPECT_NEAR(v_class[1] / v_species[0], 0.4, 0.02);
    EXPECT_NEAR(v_class[2] / v_species[0], 0.4, 0.02);
    // SMP: the volume percentiles of the lognormal key (the truncation to 0.6–2.6 mm moves them
    // by < 0.5 %), within 3 % as for dem.insert above.
    EXPECT_NEAR(volume_percentile(d_smp, 0.1) / 1.25e-3, 1.0, 0.03);
    EXPECT_NEAR(volume_percentile(d_smp, 0.5) / 1.637e-3, 1.0, 0.03);
    EXPECT_NEAR(volume_percentile(d_smp, 0.9) / 2.144e-3, 1.0, 0.03);
}
