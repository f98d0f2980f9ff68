// The law registries (rheology::Laws, the dem/laws.hpp lists, unresolved::DragLaws): an
// unknown name is refused naming the allowed ones, and every registered law, whatever it is,
// is consistent with the code generated from the registry. The rheology tests loop over
// `Laws`, so a new law is checked here without an edit (from its example()).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "bridgelb/config/case.hpp"
#include "bridgelb/config/schema.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/core/type_list.hpp"
#include "bridgelb/dem/laws.hpp"
#include "bridgelb/lbm/simd.hpp"
#include "bridgelb/rheology/fann.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/rheology/law.hpp"
#include "bridgelb/rheology/model.hpp"
#include "bridgelb/unresolved/drag_law.hpp"
#include "bridgelb/unresolved/options.hpp"

using namespace bridgelb;
using lbm::simd::vec8;

namespace {
template <class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// A TOML real that reads back bitwise (shortest round trip, always with a decimal point or
// an exponent so that TOML does not read an integer).
std::string toml_real(double v) {
    std::string s = fmt::format("{}", v);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}
}  // namespace

// ---------------------------------------------------------------- type lists

namespace {
struct A {
    static constexpr const char* name = "a";
};
struct B {
    static constexpr const char* name = "b";
};
}  // namespace

TEST(TypeList, IndexNamesAndDispatch) {
    using L = TypeList<A, B>;
    static_assert(index_of<B, L> == 1 && !in_list<int, L> && L::size == 2);
    static_assert(std::is_same_v<type_at<1, L>, B>);
    EXPECT_EQ(find_name<L>("b"), 1u);
    EXPECT_EQ(find_name<L>("c"), L::size);
    EXPECT_EQ(join_names<L>(), "a, b");
    EXPECT_EQ(join_names<L>(", ", " or "), "a or b");
    EXPECT_EQ(std::string(with_type_at<L>(1, []<class T>() { return T::name; })), "b");
    // No position means a type: past the end is an error, not the last type.
    EXPECT_THROW(with_type_at<L>(2, []<class T>() { return T::name; }), std::out_of_range);
}

// ---------------------------------------------------------------- rheology

TEST(RheologyRegistry, UnknownLawIsRefusedListingTheKnownNames) {
    const std::string e = message_of([] { rheology::law_by_name("no-such-law"); });
    EXPECT_TRUE(contains(e, "rheology.law")) << e;
    EXPECT_TRUE(contains(e, "\"no-such-law\"")) << e;
    for (const char* name : rheology::law_names) EXPECT_TRUE(contains(e, name)) << e;
    EXPECT_FALSE(rheology::find_law("no-such-law").has_value());

    // Through a case file (the schema's choices, generated from the same names) ...
    const std::string c = message_of([] {
        auto cs = config::Case::parse("[rheology]\nlaw = \"no-such-law\"\n", "mud.toml");
        rheology::from_case(cs);
    });
    EXPECT_TRUE(contains(c, "rheology.law")) << c;
    EXPECT_TRUE(contains(c, "no-such-law")) << c;
    for (const char* name : rheology::law_names) EXPECT_TRUE(contains(c, name)) << c;

    // ... and through the Fann fit, which takes the law by name too.
    const std::string f = message_of([] {
        rheology::fit_fann({{600, 50}, {300, 30}}, "no-such-law");
    });
    EXPECT_TRUE(contains(f, "no-such-law")) << f;
    for (const char* name : rheology::law_names) EXPECT_TRUE(contains(f, name)) << f;
}

TEST(RheologyRegistry, NamesVariantAndLookupAgree) {
    for_each_type<rheology::Laws>([]<class L>() {
        const auto law = rheology::law_by_name(L::name);
        EXPECT_TRUE(std::holds_alternative<L>(law)) << L::name;
        EXPECT_EQ(law.index(), (index_of<L, rheology::Laws>)) << L::name;
        EXPECT_EQ(rheology::law_name(law), L::name);
        const auto policy = rheology::make_policy(law, 0.01, 1.0, 1e-9);
        EXPECT_EQ(policy.index(), law.index()) << L::name;
    });
}

// The one η formula at double and at vec8 (the kernel's 8-cell path): for every law, in SI and
// in lattice units, over shear rates from far below the floor to far above any flow, in
// blocks of 8 that mix small and large rates (and so both sides of the Papanastasiou branch).
TEST(RheologyRegistry, ScalarAndVectorEtaAgreeForEveryLaw) {
    const double rho = 1200, dx = 2e-4, dt = 3e-5;
    for_each_type<rheology::Laws>([&]<class L>() {
        const L si = L::example();
        const L lat = std::get<L>(rheology::to_lattice(si, rho, dx, dt));
        const rheology::LatticeViscosity<L> pol{lat, 1e-4, 10.0, 1e-12};
        auto sweep = [&](const L& law, double lo_exp, double hi_exp, const char* what) {
            const int n = 8 * 16;
            for (int b = 0; b < n / 8; ++b) {
                vec8 g;
                for (int j = 0; j < 8; ++j) {
                    // interleave: lane j of block b takes sample (j * 16 + b)
                    const int k = j * (n / 8) + b;
                    g[j] = std::pow(10.0, lo_exp + (hi_exp - lo_exp) * k / (n - 1));
                }
                const vec8 v = law.eta(g);
                const vec8 vp = &law == &lat ? pol.nu(g) : v;
                for (int j = 0; j < 8; ++j) {
                    const double want = law.eta(g[j]);
                    ASSERT_TRUE(std::isfinite(want) && want > 0)
                        << L::name << " " << what << " at " << g[j];
                    const double rel = std::abs(v[j] - want) / std::abs(want);
                    EXPECT_LE(rel, 1e-14) << L::name << " " << what << " at gamma_dot " << g[j];
                    EXPECT_EQ(vp[j], v[j]) << L::name << " policy";
                }
            }
        };
        sweep(si, -6, 6, "SI");         // 1e-6 .. 1e6 1/s
        sweep(lat, -20, 1, "lattice");  // 1e-20 .. 10 per step (floor 1e-12; m g* < 1e-12 too)
        // The policy's scalar nu is the law's scalar eta, bitwise.
        EXPECT_EQ(pol.nu(1e-3), lat.eta(1e-3)) << L::name;
    });
}

TEST(RheologyRegistry, LatticeScalingIsConsistentForEveryLaw) {
    // nu*(g*) of the lattice law must equal eta(g)/rho · dt/dx² at g = g*/dt.
    const double rho = 1200, dx = 2e-4, dt = 3e-5;
    for_each_type<rheology::Laws>([&]<class L>() {
        const rheology::Law si = L::example();
        const rheology::Law lat = rheology::to_lattice(si, rho, dx, dt);
        for (double g : {0.05, 3.0, 511.0, 2e4}) {
            const double expect = rheology::eta(si, g) / rho * dt / (dx * dx);
            EXPECT_NEAR(rheology::eta(lat, g * dt), expect, 1e-12 * expect)
                << L::name << " at " << g;
        }
    });
}

// Each parameter is a case key of the schema with the parameter's unit, range and default; a
// case file giving the example's parameters reads back the example bitwise; check, to_json
// and describe cover every parameter.
TEST(RheologyRegistry, EveryParameterIsACaseKeyAndReadsBack) {
    const auto& schema = config::schema();
    for_each_type<rheology::Laws>([&]<class L>() {
        const L ex = L::example();
        EXPECT_NO_THROW(rheology::check(ex)) << L::name;
        std::string text = fmt::format("[rheology]\nlaw = \"{}\"\n", L::name);
        const nlohmann::json j = rheology::to_json(ex);
        EXPECT_EQ(j.at("law"), L::name);
        const std::string d = rheology::describe(ex);
        EXPECT_EQ(d.rfind(std::string(L::name) + ": ", 0), 0u) << d;
        for (const auto& p : L::params()) {
            const std::string path = std::string("rheology.") + p.key;
            const config::Key* k = schema.find(path);
            ASSERT_NE(k, nullptr) << path;
            EXPECT_EQ(k->unit, p.unit) << path;
            EXPECT_EQ(k->min, 0.0) << path;
            EXPECT_EQ(k->min_exclusive, p.bound == rheology::Bound::positive) << path;
            EXPECT_TRUE(contains(k->help, L::name)) << path << ": " << k->help;
            if (p.def) {
                ASSERT_TRUE(std::holds_alternative<double>(k->default_value)) << path;
                EXPECT_EQ(std::get<double>(k->default_value), *p.def) << path;
            } else {
                EXPECT_TRUE(std::holds_alternative<std::monostate>(k->default_value)) << path;
            }
            text += fmt::format("{} = {}\n", p.key, toml_real(ex.*p.member));
            EXPECT_EQ(j.at(p.key).at("value"), ex.*p.member) << path;
            EXPECT_EQ(j.at(p.key).at("unit"), p.unit) << path;
            EXPECT_TRUE(contains(d, p.shown())) << d;

            // A value outside the bound is refused naming the key.
            L bad = ex;
            bad.*p.member = p.bound == rheology::Bound::positive ? 0.0 : -1.0;
            EXPECT_TRUE(contains(message_of([&] { rheology::check(bad); }), path)) << path;
        }
        const auto m = rheology::from_case(config::Case::parse(text, "mud.toml"));
        ASSERT_TRUE(std::holds_alternative<L>(m.law)) << L::name;
        for (const auto& p : L::params())
            EXPECT_EQ(std::get<L>(m.law).*p.member, ex.*p.member) << p.key;
    });
}

TEST(RheologyRegistry, AKeyOfAnotherLawIsRefused) {
    // pv is bingham's: given with power-law it is named, with the keys power-law takes.
    const std::string e = message_of([] {
        rheology::from_case(config::Case::parse(
            "[rheology]\nlaw = \"power-law\"\nK = 0.4\nn = 0.5\npv = 0.1\n", "mud.toml"));
    });
    EXPECT_TRUE(contains(e, "rheology.pv")) << e;
    EXPECT_TRUE(contains(e, "it takes K, n")) << e;
    // A missing parameter is named.
    const std::string m = message_of([] {
        rheology::from_case(
            config::Case::parse("[rheology]\nlaw = \"bingham\"\npv = 0.02\n", "mud.toml"));
    });
    EXPECT_TRUE(contains(m, "needs rheology.yp")) << m;
}

// ---------------------------------------------------------------- DEM

namespace {
template <class Id>
void expect_family_refuses_unknown(Id (*lookup)(const std::string&)) {
    using F = dem::Family<Id>;
    const std::string e = message_of([&] { lookup("no-such-law"); });
    EXPECT_TRUE(contains(e, "no-such-law")) << e;
    EXPECT_TRUE(contains(e, F::name)) << e;
    for (const char* n : names_of<typename F::Laws>()) EXPECT_TRUE(contains(e, n)) << e;
    EXPECT_EQ(dem::known_laws(F::name), join_names<typename F::Laws>());
    // Every registered name finds its law, and back.
    for_each_type<typename F::Laws>([&]<class L>() {
        EXPECT_EQ(lookup(L::name), dem::law_id<L>()) << L::name;
        EXPECT_EQ(std::string(dem::law_name(dem::law_id<L>())), L::name);
    });
}

template <std::size_t... I>
void expect_index_round_trip(std::index_sequence<I...>) {
    auto one = []<int K>() {
        using L = dem::LawsOf<K>;
        const dem::LawSet s{
            dem::law_id<typename L::Normal>(), dem::law_id<typename L::Tangential>(),
            dem::law_id<typename L::Rolling>(), dem::law_id<typename L::Cohesion>()};
        EXPECT_EQ(s.index(), K);
    };
    (one.template operator()<int(I)>(), ...);
}
}  // namespace

TEST(DemRegistry, UnknownLawOfEveryFamilyIsRefusedListingTheKnownNames) {
    expect_family_refuses_unknown(dem::normal_law);
    expect_family_refuses_unknown(dem::tangential_law);
    expect_family_refuses_unknown(dem::rolling_law);
    expect_family_refuses_unknown(dem::cohesion_law);
}

TEST(DemRegistry, KernelIndexRoundTripsAndRegistryListsEveryLaw) {
    expect_index_round_trip(std::make_index_sequence<dem::LawSet::count>{});
    const std::size_t total = dem::NormalLaws::size + dem::TangentialLaws::size +
                              dem::RollingLaws::size + dem::CohesionLaws::size;
    EXPECT_EQ(dem::law_registry().size(), total);
    // The ids of the existing laws are their enum values from before the registry (new laws
    // are appended), and index() orders combinations lexicographically whatever the list
    // sizes, so the kernel groups the contacts of existing laws in the same order.
    EXPECT_EQ(int(dem::NormalLaw::Hooke), 0);
    EXPECT_EQ(int(dem::NormalLaw::Hertz), 1);
    EXPECT_EQ(int(dem::TangentialLaw::History), 1);
    EXPECT_EQ(int(dem::RollingLaw::Cdt), 1);
    EXPECT_EQ(int(dem::RollingLaw::Epsd), 2);
    EXPECT_EQ(int(dem::CohesionLaw::Sjkr), 1);
    using S = dem::LawSet;
    EXPECT_EQ((S{dem::NormalLaw::Hertz, dem::TangentialLaw::History, dem::RollingLaw::Epsd,
                 dem::CohesionLaw::Sjkr})
                  .index(),
              ((1 * S::kT + 1) * S::kR + 2) * S::kC + 1);
}

TEST(DemRegistry, CaseKeysListTheRegisteredLaws) {
    const auto& schema = config::schema();
    for (const char* family : {"normal", "tangential", "rolling", "cohesion"}) {
        const std::string names = dem::known_laws(family, " | ");
        const config::Key* k = schema.find(std::string("dem.") + family);
        ASSERT_NE(k, nullptr);
        EXPECT_TRUE(contains(k->help, names)) << k->help;
        const config::Key* p = schema.find(std::string("dem.pair[].") + family);
        ASSERT_NE(p, nullptr);
        EXPECT_TRUE(contains(p->help, names)) << p->help;
    }
}

// ---------------------------------------------------------------- drag

TEST(DragRegistry, UnknownLawIsRefusedListingTheKnownNames) {
    const std::string e = message_of([] { unresolved::drag_law("no-such-law"); });
    EXPECT_TRUE(contains(e, "unresolved.drag")) << e;
    EXPECT_TRUE(contains(e, "'no-such-law'")) << e;
    for (const char* n : names_of<unresolved::DragLaws>()) EXPECT_TRUE(contains(e, n)) << e;
    const std::string o =
        message_of([] { unresolved::make_options("no-such-law", 0, 1e-3, 1e-4, 0.3, 1.0); });
    EXPECT_TRUE(contains(o, "no-such-law")) << o;
    // The key's choices come from the same list.
    const config::Key* k = config::schema().find("unresolved.drag");
    ASSERT_NE(k, nullptr);
    EXPECT_EQ(k->choices.size(), unresolved::DragLaws::size);
}

TEST(DragRegistry, EveryLawDispatchesToItsOwnCoefficient) {
    for_each_type<unresolved::DragLaws>([]<class L>() {
        const unresolved::DragLaw id = unresolved::drag_law_id<L>;
        EXPECT_EQ(unresolved::drag_law(L::name), id);
        EXPECT_EQ(unresolved::drag_law_name(id), L::name);
        for (double eps : {0.4, 0.7, 0.95})
            for (double slip : {0.0, 1e-4, 0.05, 3.0}) {
                const double b = unresolved::drag_coefficient(id, 5e-4, eps, slip, 1000, 1e-3);
                EXPECT_EQ(b, L::coefficient(5e-4, eps, slip, 1000, 1e-3)) << L::name;
                EXPECT_TRUE(std::isfinite(b) && b > 0)
                    << L::name << " eps " << eps << " slip " << slip;
            }
    });
    EXPECT_THROW(unresolved::drag_coefficient(unresolved::DragLaw(int(unresolved::DragLaws::size)),
                                              5e-4, 0.5, 0.1, 1000, 1e-3),
                 std::out_of_range);
}
