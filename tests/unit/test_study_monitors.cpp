// Loss monitor of the plugging study (include/bridgelb/study/monitors.hpp), against numbers
// worked by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "bridgelb/core/error.hpp"
#include "bridgelb/study/monitors.hpp"

using namespace bridgelb;
using namespace bridgelb::study;

namespace {

LossSample sample(double t, double q, double dp, std::size_t n_frac = 0, std::size_t n_bridges = 0,
                  double front = kNaN) {
    LossSample s;
    s.t = t, s.q_out = q, s.dp = dp, s.n_wellbore = 10, s.n_fracture = n_frac;
    s.n_bridges = n_bridges, s.plug_front = front;
    return s;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line.substr(0, line.find('\n')));
    for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
    return out;
}

}  // namespace

TEST(StudyMonitors, HandWorkedLossHistory) {
    LossMonitor m({.fracture_volume = 1e-6, .plug_threshold = 0.1});
    // t = 0: fluid at rest. Q0 = 0 for now, Q/Q0 undefined, nothing passed.
    auto r0 = m.add(sample(0, 0, 100));
    EXPECT_TRUE(std::isnan(r0.q_ratio));
    EXPECT_EQ(r0.passed_volume, 0);
    // t = 1 s, Q = 2e-6: still no grain in the fracture → Q0 = 2e-6.
    // V = ½(0 + 2e-6)·1 = 1e-6 m³ = one fracture volume; t* = 1·2e-6/1e-6 = 2.
    auto r1 = m.add(sample(1, 2e-6, 100));
    EXPECT_DOUBLE_EQ(r1.q0, 2e-6);
    EXPECT_DOUBLE_EQ(r1.q_ratio, 1.0);
    EXPECT_DOUBLE_EQ(r1.passed_volume, 1e-6);
    EXPECT_DOUBLE_EQ(r1.passed_ratio, 1.0);
    EXPECT_DOUBLE_EQ(r1.t_dimensionless, 2.0);
    EXPECT_EQ(m.q0_rule(), "pre-arrival");
    EXPECT_FALSE(m.q0_frozen());
    // t = 2 s: grains arrive; Q0 stays the t = 1 value. V = 1e-6 + 2e-6 = 3e-6.
    auto r2 = m.add(sample(2, 2e-6, 100, 3));
    EXPECT_TRUE(m.q0_frozen());
    EXPECT_DOUBLE_EQ(r2.q0, 2e-6);
    EXPECT_DOUBLE_EQ(r2.passed_volume, 3e-6);
    EXPECT_DOUBLE_EQ(r2.t_dimensionless, 4.0);
    // t = 3 s: a bridge at 2 mm, Q halves, Δp rises to 120 Pa.
    // V = 3e-6 + ½(2e-6 + 1e-6) = 4.5e-6; conductance (1e-6/120)/(2e-6/100) = 5/12.
    auto s3 = sample(3, 1e-6, 120, 5, 1, 2e-3);
    s3.bridge_wall_force = 0.8;
    auto r3 = m.add(s3);
    EXPECT_DOUBLE_EQ(r3.q_ratio, 0.5);
    EXPECT_DOUBLE_EQ(r3.passed_volume, 4.5e-6);
    EXPECT_NEAR(r3.conductance_ratio, 5.0 / 12.0, 1e-15);
    EXPECT_FALSE(r3.plugged);  // bridge present but Q/Q0 = 0.5 ≥ 0.1
    EXPECT_DOUBLE_EQ(m.first_bridge_time(), 3.0);
    EXPECT_DOUBLE_EQ(m.first_bridge_distance(), 2e-3);
    EXPECT_TRUE(std::isnan(m.plug_time()));
    // t = 4 s: Q = 1e-7 → Q/Q0 = 0.05 with a bridge: plugged. V = 4.5e-6 + ½(1.1e-6) = 5.05e-6.
    auto s4 = sample(4, 1e-7, 120, 6, 1, 2.5e-3);
    s4.bridge_wall_force = 0.6;
    auto r4 = m.add(s4);
    EXPECT_NEAR(r4.q_ratio, 0.05, 1e-15);
    EXPECT_TRUE(r4.plugged);
    EXPECT_NEAR(r4.passed_volume, 5.05e-6, 1e-20);
    EXPECT_NEAR(r4.passed_ratio, 5.05, 1e-13);
    EXPECT_DOUBLE_EQ(m.plug_time(), 4.0);

    auto j = m.summary();
    EXPECT_DOUBLE_EQ(j["q0_m3_s"].get<double>(), 2e-6);
    EXPECT_EQ(j["q0_rule"], "pre-arrival");
    EXPECT_DOUBLE_EQ(j["first_bridge_time_s"].get<double>(), 3.0);
    EXPECT_DOUBLE_EQ(j["first_bridge_distance_m"].get<double>(), 2e-3);
    EXPECT_DOUBLE_EQ(j["plug_time_s"].get<double>(), 4.0);
    EXPECT_TRUE(j["plugged"].get<bool>());
    EXPECT_NEAR(j["passed_ratio"].get<double>(), 5.05, 1e-13);
    EXPECT_NEAR(j["min_q_ratio"].get<double>(), 0.05, 1e-15);  // over t = 2, 3, 4
    EXPECT_DOUBLE_EQ(j["max_q_ratio"].get<double>(), 1.0);
    EXPECT_EQ(j["samples"], 5);
    EXPECT_DOUBLE_EQ(j["final_bridge_wall_force_N"].get<double>(), 0.6);
    EXPECT_DOUBLE_EQ(j["max_bridge_wall_force_N"].get<double>(), 0.8);

    // CSV: as many fields as header names, values as computed.
    auto head = split(LossMonitor::csv_header());
    auto row = split(LossMonitor::csv_row(m.rows().back()));
    ASSERT_EQ(head.size(), row.size());
    auto col = [&](const std::string& name) {
        for (std::size_t i = 0; i < head.size(); ++i)
            if (head[i] == name) return row[i];
        ADD_FAILURE() << "no column " << name;
        return std::string();
    };
    EXPECT_NEAR(std::stod(col("q_ratio")), 0.05, 1e-9);
    EXPECT_NEAR(std::stod(col("passed_ratio")), 5.05, 1e-8);
    EXPECT_EQ(col("plugged"), "1");
    EXPECT_EQ(col("n_bridges"), "1");
    EXPECT_EQ(col("n_fracture"), "6");
    EXPECT_NEAR(std::stod(col("bridge_wall_force_N")), 0.6, 1e-12);
    // Q/Q0 before Q0 is measured, and the plug front without a bridge: empty fields, not "nan"
    const auto first = split(LossMonitor::csv_row(m.rows().front()));
    EXPECT_EQ(first[3], "");
    EXPECT_EQ(first[13], "");
}

TEST(StudyMonitors, NoBridgeNoPlugEvenAtLowFlow) {
    LossMonitor m({.fracture_volume = 1e-6, .plug_threshold = 0.1, .q0 = 1e-6});
    EXPECT_EQ(m.q0_rule(), "fixed");
    auto r = m.add(sample(0.5, 1e-8, kNaN, 4, 0));
    EXPECT_DOUBLE_EQ(r.q_ratio, 0.01);
    EXPECT_FALSE(r.plugged);
    EXPECT_TRUE(std::isnan(r.conductance_ratio));  // no Δp
    EXPECT_TRUE(m.summary()["first_bridge_time_s"].is_null());
    EXPECT_FALSE(m.summary()["plugged"].get<bool>());
}

TEST(StudyMonitors, GrainsAlreadyInTheFractureUseTheFirstSample) {
    LossMonitor m({.fracture_volume = 2e-6});
    m.add(sample(0, 4e-6, 50, 2));
    EXPECT_EQ(m.q0_rule(), "first-sample");
    auto r = m.add(sample(1, 1e-6, 50, 2));
    EXPECT_DOUBLE_EQ(r.q_ratio, 0.25);
    EXPECT_DOUBLE_EQ(r.conductance_ratio, 0.25);
    EXPECT_DOUBLE_EQ(r.passed_volume, 2.5e-6);  // ½(4e-6 + 1e-6)·1
    EXPECT_DOUBLE_EQ(r.passed_ratio, 1.25);
}

TEST(StudyMonitors, DriverIntegratedVolumeIsTakenAsGiven) {
    LossMonitor m({.fracture_volume = 1e-6});
    auto s = sample(1, 1e-6, 10);
    s.passed_volume = 0.7e-6;
    EXPECT_DOUBLE_EQ(m.add(s).passed_ratio, 0.7);
}

TEST(StudyMonitors, RefusesBadInput) {
    EXPECT_THROW(LossMonitor({.fracture_volume = 0}), InputError);
    EXPECT_THROW(LossMonitor({.fracture_volume = 1e-6, .plug_threshold = 0}), InputError);
    EXPECT_THROW(LossMonitor({.fracture_volume = 1e-6, .plug_threshold = 1.5}), InputError);
    LossMonitor m({.fracture_volume = 1e-6});
    m.add(sample(1, 0, 0));
    EXPECT_THROW(m.add(sample(1, 0, 0)), InputError);
}

// What an ensemble reads from a run: the spurt loss (V/V_f before the plug), how long the
// plug has held, and Q/Q0 at stated V/V_f — numbers worked by hand below.
TEST(StudyMonitors, SpurtLossPlugHoldAndLossCurveAtStatedVolumes) {
    LossMonitor m({.fracture_volume = 1e-6,
                   .plug_threshold = 0.1,
                   .q0 = 2e-6,
                   .report_passed_ratios = {0.5, 2.0, 100.0}});
    auto at = [](double t, double v, double q, std::size_t bridges) {
        LossSample s = sample(t, q, kNaN, 3, bridges);
        s.passed_volume = v;
        return s;
    };
    m.add(at(0.0, 0.0, 2e-6, 0));     // V/V_f 0,   Q/Q0 1
    m.add(at(1.0, 1e-6, 1e-6, 1));    // V/V_f 1,   Q/Q0 0.5, bridged, not plugged
    m.add(at(2.0, 1.5e-6, 1e-7, 1));  // V/V_f 1.5, Q/Q0 0.05: plugged
    EXPECT_DOUBLE_EQ(m.spurt_loss_ratio(), 1.5);
    EXPECT_DOUBLE_EQ(m.plugged_since(), 2.0);
    m.add(at(3.0, 1.6e-6, 1e-7, 1));  // still plugged: held 1 s since t = 2
    EXPECT_DOUBLE_EQ(m.plugged_since(), 2.0);
    m.add(at(4.0, 2.6e-6, 1e-6, 1));  // the plug breaks: Q/Q0 0.5
    EXPECT_TRUE(std::isnan(m.plugged_since()));
    m.add(at(5.0, 2.7e-6, 1e-7, 1));  // plugged again: a new hold from t = 5
    EXPECT_DOUBLE_EQ(m.plugged_since(), 5.0);
    EXPECT_DOUBLE_EQ(m.spurt_loss_ratio(), 1.5);  // the first plug's
    // V/V_f 0.5 lies halfway between the samples at 0 and 1: Q/Q0 ½(1 + 0.5) = 0.75.
    EXPECT_DOUBLE_EQ(m.q_ratio_at_passed_ratio(0.5), 0.75);
    // V/V_f 2 between 1.6 (0.05) and 2.6 (0.5): 0.05 + 0.4·0.45 = 0.23.
    EXPECT_NEAR(m.q_ratio_at_passed_ratio(2.0), 0.23, 1e-12);
    EXPECT_TRUE(std::isnan(m.q_ratio_at_passed_ratio(100.0)));  // never lost that much
    auto j = m.summary();
    EXPECT_DOUBLE_EQ(j["spurt_loss_ratio"].get<double>(), 1.5);
    EXPECT_NEAR(j["spurt_loss_m3"].get<double>(), 1.5e-6, 1e-20);
    EXPECT_DOUBLE_EQ(j["plugged_since_s"].get<double>(), 5.0);
    ASSERT_EQ(j["q_ratio_at_passed_ratio"].size(), 3u);
    EXPECT_DOUBLE_EQ(j["q_ratio_at_passed_ratio"][0]["passed_ratio"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(j["q_ratio_at_passed_ratio"][0]["q_ratio"].get<double>(), 0.75);
    EXPECT_TRUE(j["q_ratio_at_passed_ratio"][2]["q_ratio"].is_null());
}

TEST(StudyMonitors, NeverPluggedHasNoSpurtLoss) {
    LossMonitor m({.fracture_volume = 1e-6, .q0 = 1e-6});
    m.add(sample(1, 1e-6, kNaN, 2, 1));
    EXPECT_TRUE(std::isnan(m.spurt_loss_ratio()));
    EXPECT_TRUE(std::isnan(m.plugged_since()));
    EXPECT_TRUE(m.summary()["spurt_loss_ratio"].is_null());
    EXPECT_TRUE(m.summary()["q_ratio_at_passed_ratio"].empty());
}
