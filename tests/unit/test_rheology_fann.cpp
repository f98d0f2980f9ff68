// fann-fit: dial readings generated from known laws must give the laws back.
// Conversions under test: 1.703 1/s per rpm (API RP 13D), 0.511 Pa per degree (Fann Model 35
// manual §7.1: the R1-B1-F1 dial reads cP at 300 rpm).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bridgelb/core/error.hpp"
#include "bridgelb/rheology/fann.hpp"

using namespace bridgelb;
using namespace bridgelb::rheology;

namespace {
const std::vector<double> kSix = {600, 300, 200, 100, 6, 3};

double param(const FannFit& f, const std::string& name) {
    for (auto& p : f.parameters)
        if (p.name == name) return p.value;
    ADD_FAILURE() << "no parameter " << name;
    return NAN;
}

template <class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}
}  // namespace

TEST(FannFit, ConversionsMatchTheInstrument) {
    // A Newtonian 1 cP... 50 cP oil reads its viscosity in cP at 300 rpm with R1-B1-F1.
    for (double mu_cp : {1.0, 14.5, 50.0}) {
        auto r = fann_readings(Newtonian{mu_cp * 1e-3}, {300});
        EXPECT_NEAR(r[0].dial, mu_cp, 2e-4 * mu_cp) << "dial at 300 rpm = viscosity in cP";
    }
    EXPECT_NEAR(600 * kFannShearRatePerRpm, 1021.8, 1e-9);
}

TEST(FannFit, PowerLawExactFromTheta600Theta300) {
    for (auto [K, n] : {std::pair{0.42, 0.55}, std::pair{2.0, 0.3}, std::pair{0.01, 1.5}}) {
        auto f = fit_fann(fann_readings(PowerLaw{K, n}, {600, 300}), "power-law");
        EXPECT_NEAR(param(f, "n"), n, 1e-12 * n);
        EXPECT_NEAR(param(f, "K"), K, 1e-12 * K);
        EXPECT_LT(f.max_rel_error, 1e-12);
        EXPECT_NE(f.method.find("API"), std::string::npos);
    }
}

TEST(FannFit, PowerLawFromSixReadingsUsesApiAndReportsFitError) {
    const PowerLaw truth{0.8, 0.45};
    auto f = fit_fann(fann_readings(truth, kSix), "power-law");
    EXPECT_NEAR(param(f, "n"), 0.45, 1e-12);
    EXPECT_NEAR(param(f, "K"), 0.8, 1e-12);
    EXPECT_LT(f.rms_error_pa, 1e-10);
    EXPECT_EQ(f.readings.size(), 6u);
    EXPECT_EQ(f.readings.front().rpm, 3);  // sorted ascending
}

TEST(FannFit, PowerLawLeastSquaresWithout600) {
    auto f = fit_fann(fann_readings(PowerLaw{0.3, 0.7}, {200, 100, 6, 3}), "power-law");
    EXPECT_NEAR(param(f, "n"), 0.7, 1e-10);
    EXPECT_NEAR(param(f, "K"), 0.3, 1e-10);
    EXPECT_NE(f.method.find("least squares"), std::string::npos);
}

TEST(FannFit, BinghamFromApiRelations) {
    // The reference study's SMP mud (its §3.1): PV = 14.5 mPa·s, YP = 22.5 lb/100ft².
    // API RP 13D dial readings: θ300 = PV + YP = 37, θ600 = 2 PV + YP = 51.5.
    auto f = fit_fann({{600, 51.5}, {300, 37}}, "bingham");
    ASSERT_EQ(f.field_units.size(), 2u);
    EXPECT_DOUBLE_EQ(f.field_units[0].value, 14.5);  // PV [cP] = θ600 − θ300
    EXPECT_DOUBLE_EQ(f.field_units[1].value, 22.5);  // YP [lb/100ft²] = θ300 − PV
    // SI with the instrument's own factors: PV = 0.511 (θ600−θ300)/(1.703·300) Pa·s.
    EXPECT_NEAR(param(f, "pv"), 14.5e-3 * 0.511 / 0.5109, 1e-12);
    // YP = tau300 − PV·gamma300 = 2 tau300 − tau600 = 0.511 (θ300 − PV) Pa.
    EXPECT_NEAR(param(f, "yp"), 0.511 * 22.5, 1e-12);
    // A generated Bingham mud comes back exactly.
    auto g = fit_fann(fann_readings(Bingham{0.02, 8.0, 100}, kSix), "bingham");
    EXPECT_NEAR(param(g, "pv"), 0.02, 1e-14);
    EXPECT_NEAR(param(g, "yp"), 8.0, 1e-11);
}

TEST(FannFit, HerschelBulkleyWithinOnePercent) {
    for (auto hb : {HerschelBulkley{5.0, 0.3, 0.7, 100}, HerschelBulkley{2.0, 1.2, 0.45, 100},
                    HerschelBulkley{10.0, 0.05, 0.9, 100}}) {
        auto f = fit_fann(fann_readings(hb, kSix), "herschel-bulkley");
        EXPECT_NEAR(param(f, "tau0"), hb.tau0, 0.01 * hb.tau0);
        EXPECT_NEAR(param(f, "K"), hb.K, 0.01 * hb.K);
        EXPECT_NEAR(param(f, "n"), hb.n, 0.01 * hb.n);
        EXPECT_LT(f.max_rel_error, 1e-3);
    }
}

TEST(FannFit, HerschelBulkleyFromRoundedReadingsStillClose) {
    // Dial readings are read to the nearest degree: the fit error must show it but stay small.
    auto r = fann_readings(HerschelBulkley{5.0, 0.3, 0.7, 100}, kSix);
    for (auto& x : r) x.dial = std::round(x.dial);
    auto f = fit_fann(r, "herschel-bulkley");
    EXPECT_GT(f.rms_error_pa, 0.0);
    EXPECT_LT(f.rms_error_pa, 0.511);  // below one dial degree
    EXPECT_NEAR(param(f, "n"), 0.7, 0.1);
}

TEST(FannFit, FormatAndJsonCarryParametersAndError) {
    auto f = fit_fann(fann_readings(PowerLaw{0.42, 0.55}, kSix), "power-law");
    const std::string s = format(f);
    EXPECT_NE(s.find("power-law"), std::string::npos);
    EXPECT_NE(s.find("rms error"), std::string::npos);
    EXPECT_NE(s.find("600"), std::string::npos);
    auto j = to_json(f);
    EXPECT_NEAR(j["parameters"]["n"]["value"].get<double>(), 0.55, 1e-12);
    EXPECT_EQ(j["readings"].size(), 6u);
    EXPECT_TRUE(j.contains("rms_error_pa"));
}

TEST(FannFit, BadReadingsAreInputErrors) {
    EXPECT_NE(message_of([] { fit_fann({{600, 50}}, "power-law"); }).find("at least two"), std::string::npos);
    EXPECT_NE(message_of([] { fit_fann({{600, 30}, {300, 40}}, "power-law"); }).find("not monotone"),
              std::string::npos);
    EXPECT_NE(message_of([] { fit_fann({{600, 50}, {300, 40}, {3, 45}}, "bingham"); }).find("not monotone"),
              std::string::npos);
    EXPECT_THROW(fit_fann({{600, 40}, {300, 40}}, "power-law"), InputError);  // all equal
    EXPECT_THROW(fit_fann({{600, -1}, {300, 40}}, "power-law"), InputError);
    EXPECT_NE(message_of([] { fit_fann({{600, 50}, {300, 30}}, "herschel-bulkley"); }).find("three"),
              std::string::npos);
    EXPECT_NE(message_of([] { fit_fann({{600, 50}, {300, 30}}, "carreau"); }).find("cannot be fitted"),
              std::string::npos);
    // Upward-bending readings give YP < 0 for a Bingham fit: refused as a negative yield stress.
    EXPECT_NE(message_of([] { fit_fann({{600, 80}, {300, 30}}, "bingham"); }).find("negative yield"),
              std::string::npos);
}
