// Rheology laws, their lattice scaling and the converter mapping onto tau.
#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/rheology/mapping.hpp"
#include "bridgelb/rheology/model.hpp"

using namespace bridgelb;
using namespace bridgelb::rheology;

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
const std::vector<Law> kLaws = {Newtonian{0.01}, PowerLaw{0.4, 0.5}, Bingham{0.0145, 10.8, 50},
                                HerschelBulkley{4.0, 0.3, 0.7, 80}, Carreau{1.0, 0.005, 0.8, 0.4}};
}  // namespace

TEST(RheologyLaws, ApparentViscosityFormulas) {
    EXPECT_DOUBLE_EQ(eta(PowerLaw{2.0, 0.5}, 4.0), 1.0);  // 2·4^-0.5
    // Papanastasiou Bingham: finite at rest (PV + YP m), ideal Bingham at high rate.
    const Bingham b{0.02, 8.0, 100};
    EXPECT_NEAR(b.eta(0.0), 0.02 + 800.0, 1e-9);
    EXPECT_NEAR(b.eta(1e-9), 0.02 + 800.0, 1e-3);
    EXPECT_NEAR(stress(b, 1000.0), 8.0 + 20.0, 1e-12);
    // Herschel–Bulkley with tau0 = 0 is the power law; with n = 1 it is Bingham.
    EXPECT_NEAR(eta(HerschelBulkley{0, 0.4, 0.6, 100}, 7.0), eta(PowerLaw{0.4, 0.6}, 7.0), 1e-15);
    EXPECT_NEAR(eta(HerschelBulkley{8.0, 0.02, 1.0, 100}, 7.0), b.eta(7.0), 1e-14);
    // Carreau plateaus.
    const Carreau c{1.0, 0.01, 2.0, 0.3};
    EXPECT_NEAR(c.eta(0.0), 1.0, 1e-15);
    EXPECT_NEAR(c.eta(1e9), 0.01, 1e-5);
}

TEST(RheologyLaws, NamesTableMatchesVariantOrder) {
    for (std::size_t i = 0; i < kLaws.size(); ++i) EXPECT_EQ(law_name(kLaws[i]), law_names[kLaws[i].index()]);
    EXPECT_EQ(law_name(PowerLaw{}), "power-law");
    EXPECT_EQ(law_name(HerschelBulkley{}), "herschel-bulkley");
}

TEST(RheologyLaws, LatticeScalingIsConsistentForEveryLaw) {
    // nu*(g*) of the lattice law must equal eta(g)/rho · dt/dx² at g = g*/dt.
    const double rho = 1200, dx = 2e-4, dt = 3e-5;
    for (const Law& law : kLaws) {
        const Law lat = to_lattice(law, rho, dx, dt);
        for (double g : {0.05, 3.0, 511.0, 2e4}) {
            const double expect = eta(law, g) / rho * dt / (dx * dx);
            EXPECT_NEAR(eta(lat, g * dt), expect, 1e-12 * expect) << law_name(law) << " at " << g;
        }
    }
}

TEST(RheologyLaws, PolicyHoldsClampAndFloor) {
    auto p = make_policy(to_lattice(PowerLaw{0.4, 0.5}, 1000, 1e-4, 1e-5), 0.003, 1.5, 1e-8);
    visit(p, [](const auto& v) {
        static_assert(std::decay_t<decltype(v)>::kLocal);
        EXPECT_EQ(v.nu_min, 0.003);
        EXPECT_EQ(v.nu_max, 1.5);
        EXPECT_EQ(v.shear_rate_floor, 1e-8);
        EXPECT_GT(v.nu(1e-3), v.nu(1e-2));  // shear-thinning
    });
    EXPECT_EQ(p.index(), 1u);
}

TEST(RheologyLaws, BadParametersAreInputErrors) {
    EXPECT_NE(message_of([] { check(PowerLaw{0.4, 0.0}); }).find("n > 0"), std::string::npos);
    EXPECT_NE(message_of([] { check(PowerLaw{0.4, -0.5}); }).find("n > 0"), std::string::npos);
    EXPECT_NE(message_of([] { check(HerschelBulkley{-1.0, 0.3, 0.7, 100}); }).find("negative yield"),
              std::string::npos);
    EXPECT_NE(message_of([] { check(Bingham{0.02, -3.0, 100}); }).find("negative yield"), std::string::npos);
    EXPECT_THROW(check(Newtonian{0.0}), InputError);
    EXPECT_THROW(check(Bingham{0.02, 3.0, 0.0}), InputError);
    EXPECT_THROW(check(Carreau{0.01, 1.0, 1.0, 0.5}), InputError);  // eta_inf > eta0 while thinning
    for (const Law& l : kLaws) EXPECT_NO_THROW(check(l));
}

TEST(RheologyMapping, MapsTheRangeOntoTau) {
    // Power law K = 0.4 Pa·s^0.5, rho = 1000: nu(g) = 4e-4 g^-0.5 m²/s.
    const PowerLaw pl{0.4, 0.5};
    const double rho = 1000, dx = 1e-4, dt = 2e-5;
    auto m = map_to_lattice(pl, rho, dx, dt, {10, 1000}, {});
    const double nu_hi = 4e-4 / std::sqrt(10.0), nu_lo = 4e-4 / std::sqrt(1000.0);
    EXPECT_NEAR(m.tau_hi, 0.5 + 3 * nu_hi * dt / (dx * dx), 1e-12);
    EXPECT_NEAR(m.tau_lo, 0.5 + 3 * nu_lo * dt / (dx * dx), 1e-12);
    EXPECT_NEAR(m.nu_min, (0.51 - 0.5) / 3, 1e-15);  // default clamp = the tau window
    EXPECT_NEAR(m.nu_max, (5.0 - 0.5) / 3, 1e-15);
    EXPECT_NEAR(m.shear_rate_floor, 1e-3 * dt, 1e-20);
    EXPECT_NE(format(m).find("tau"), std::string::npos);
}

TEST(RheologyMapping, RefusesAnUnstableRangeNamingShearRatesAndKnob) {
    const PowerLaw pl{0.4, 0.5};
    // dt too large: tau above 5 at the low shear rates; the message names where and the knob.
    std::string e = message_of([&] { map_to_lattice(pl, 1000, 1e-4, 2e-4, {10, 1000}, {}); });
    EXPECT_NE(e.find("Shear rates 10"), std::string::npos) << e;
    EXPECT_NE(e.find("reduce dt"), std::string::npos) << e;
    // nu = 4e-4 g^-0.5; tau = 5 at nu* = 1.5 → nu = 1.5·dx²/dt = 7.5e-4 → g = (4e-4/7.5e-4)² = 0.284…
    // so with range 0.1..1000 at dt = 2e-5 the part 0.1..0.284 1/s is refused.
    e = message_of([&] { map_to_lattice(pl, 1000, 1e-4, 2e-5, {0.1, 1000}, {}); });
    EXPECT_NE(e.find("Shear rates 0.1–0.2844"), std::string::npos) << e;
    // dt too small: tau below 0.51 at the high shear rates.
    e = message_of([&] { map_to_lattice(pl, 1000, 1e-4, 1e-8, {10, 1000}, {}); });
    EXPECT_NE(e.find("down to"), std::string::npos) << e;
    EXPECT_NE(e.find("raise dt"), std::string::npos) << e;
    // A range too wide for any dt.
    e = message_of([&] { map_to_lattice(pl, 1000, 1e-4, 2e-6, {1e-4, 1e4}, {}); });
    EXPECT_NE(e.find("narrow rheology.shear_rate_min"), std::string::npos) << e;
}

TEST(RheologyModel, FromCaseWithFannReadings) {
    auto c = config::Case::parse(R"(
[rheology]
law = "power-law"
fann = { rpm600 = 51.5, rpm300 = 37.0, rpm3 = 4.0 }
)",
                                 "mud.toml");
    // Some core keys may be required by the loader; the rheology section is what matters here.
    auto m = from_case(c);
    ASSERT_TRUE(m.fann.has_value());
    const auto& pl = std::get<PowerLaw>(m.law);
    EXPECT_NEAR(pl.n, std::log2(51.5 / 37.0), 1e-12);
    EXPECT_NE(format(m).find("Fann fit"), std::string::npos);
    EXPECT_TRUE(to_json(m).contains("fann_fit"));
}

#include <filesystem>
#include <fstream>

#include "bridgelb/app/setup.hpp"
#include "bridgelb/units/converter.hpp"

// The broken case files of tests/bad_cases/rheology_*.toml, through this module's own
// functions (what `bridgelb check` must do): load, from_case, then the lattice mapping at
// the case's dx and dt. Each must give an InputError with its "# expect:" fragment.
TEST(RheologyModel, BadCaseFilesAreRefusedWithTheirMessage) {
    namespace fs = std::filesystem;
    int seen = 0;
    for (auto& e : fs::directory_iterator(fs::path(BRIDGELB_SOURCE_DIR) / "tests" / "bad_cases")) {
        const std::string name = e.path().filename().string();
        if (name.rfind("rheology_", 0) != 0 || e.path().extension() != ".toml") continue;
        std::ifstream in(e.path());
        std::string first;
        std::getline(in, first);
        ASSERT_EQ(first.rfind("# expect: ", 0), 0u) << name;
        const std::string fragment = first.substr(10);
        const std::string msg = message_of([&] {
            auto c = config::Case::load(e.path().string());
            auto model = from_case(c);
            auto setup = app::lattice_setup(c);
            units::ConverterInput ci = setup.converter_input;
            units::Converter conv(ci);
            map_to_lattice(model, conv.density(), conv.dx(), conv.dt());
        });
        EXPECT_NE(msg.find(fragment), std::string::npos) << name << ": " << msg;
        ++seen;
    }
    EXPECT_GE(seen, 5);
}
