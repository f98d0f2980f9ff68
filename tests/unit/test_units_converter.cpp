#include <gtest/gtest.h>

#include "bridgelb/core/error.hpp"
#include "bridgelb/units/converter.hpp"

using namespace bridgelb;

TEST(Converter, TauRuleGivesDtFromViscosity) {
    units::ConverterInput in;
    in.dx = 1e-4, in.density = 1000, in.viscosity = 1e-3, in.velocity = 0.1, in.target_tau = 0.8;
    units::Converter c(in);
    // ν_lat = 0.1, ν = 1e-6 → dt = 0.1·1e-8/1e-6 = 1e-3 s
    EXPECT_NEAR(c.dt(), 1e-3, 1e-15);
    EXPECT_NEAR(c.tau(), 0.8, 1e-14);
    EXPECT_NEAR(c.to_si_velocity(c.to_lattice_velocity(0.37)), 0.37, 1e-15);
    EXPECT_NEAR(c.lattice_density_to_pressure(c.pressure_to_lattice_density(123.4)), 123.4, 1e-9);
}

TEST(Converter, VelocityRuleAndMachRefusal) {
    units::ConverterInput in;
    in.dx = 1e-4, in.density = 1000, in.viscosity = 1e-3, in.velocity = 0.1,
    in.target_lattice_velocity = 0.05;
    units::Converter c(in);
    EXPECT_NEAR(c.lattice_velocity(), 0.05, 1e-15);
    EXPECT_NO_THROW(c.check_stability({}));
    in.target_lattice_velocity = 0.2;
    units::Converter fast(in);
    EXPECT_THROW(fast.check_stability({}), InputError);
}

TEST(Converter, RefusesTauBelowMinimum) {
    units::ConverterInput in;
    in.dx = 1e-3, in.density = 1000, in.viscosity = 1e-3, in.velocity = 0.01,
    in.target_lattice_velocity = 0.01;  // dt = 1e-3 s → ν_lat = 1e-6·1e-3/1e-6 = 1e-3, τ ≈ 0.503
    units::Converter c(in);
    try {
        c.check_stability({});
        FAIL() << "expected refusal";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("below the stable minimum"), std::string::npos);
    }
}
