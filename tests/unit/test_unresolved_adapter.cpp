// The unresolved mode behind the coupled driver's coupling::Coupler interface
// (coupler_unresolved.cpp), driven the way run_coupled.cpp drives it: a small periodic box of mud
// with grains moving through it, grains added and removed between steps, and the momentum the fluid
// gains equal to minus what the grains get.
#include <gtest/gtest.h>

#include <cmath>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/coupler_unresolved.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/dem/setup.hpp"

using namespace bridgelb;

namespace {

// 4 × 4 × 4 mm of a Newtonian mud at dx = 0.5 mm, every face periodic, no gravity: the only
// force on the fluid is the coupling, so its momentum changes by exactly what the grains lose.
const char* kCase = R"(
[simulation]
mode = "unresolved"
[geometry]
shape = "box"
domain_min = [0.0, 0.0, 0.0]
domain_max = [4e-3, 4e-3, 4e-3]
gravity = [0.0, 0.0, 0.0]
[lattice]
dx = 5e-4
tau = 0.8
[fluid]
density = 1000.0
viscosity = 0.01
velocity_scale = 0.02
[boundary.x_min]
type = "periodic"
[boundary.x_max]
type = "periodic"
[boundary.y_min]
type = "periodic"
[boundary.y_max]
type = "periodic"
[boundary.z_min]
type = "periodic"
[boundary.z_max]
type = "periodic"
[coupling]
virtual_mass = 0.0
[dem]
dt = 1e-6
rolling = "none"
cohesion = "none"
[[dem.species]]
name = "grain"
density = 2500.0
youngs_modulus = 1e7
diameters = [0.4e-3]
fractions = [1.0]
)";

struct Box {
    config::Case c;
    coupling::LatticeSetup s;
    units::Converter conv;
    dem::CaseSetup dem;
    std::unique_ptr<coupling::Coupler> cp;
    std::vector<Vec3> f, t;
    explicit Box(const std::string& extra = "")
        : c(config::Case::parse(std::string(kCase) + extra, "adapter.toml")),
          s(coupling::lattice_setup(c)),
          conv(s.converter_input),
          dem(dem::setup_from_case(c)) {
        coupling::CouplerInput in{c, s, conv, *dem.system, 0.4e-3, 0.4e-3, 1, {}};
        cp = coupling::make_unresolved_coupler(in);
    }
    dem::System& sys() { return *dem.system; }
    std::size_t add(const Vec3& x, const Vec3& v) { return sys().add_particle(x, 0.2e-3, 0, v); }
    // One fluid step as the driver does it (the DEM is not advanced: the grains keep their
    // velocity, so the exchange is measured against a fixed state).
    Vec3 step() {
        cp->before_fluid(sys());
        cp->fluid_step();
        const std::size_t n = sys().particles().size();
        f.assign(n, Vec3::Zero()), t.assign(n, Vec3::Zero());
        cp->after_fluid(sys(), f, t);
        Vec3 sum = Vec3::Zero();
        for (auto& fi : f) sum += fi;
        return sum;
    }
    double min_void_fraction() const {
        io::ImageData img;
        img.nx = s.nx, img.ny = s.ny, img.nz = s.nz;
        cp->fill_frame(*dem.system, img);
        for (auto& fld : img.fields)
            if (fld.name == "void fraction [1]")
                return *std::min_element(fld.values.begin(), fld.values.end());
        return -1;
    }
};

TEST(UnresolvedAdapter, Interface) {
    Box b;
    EXPECT_EQ(b.cp->mode(), "unresolved");
    EXPECT_FALSE(b.cp->has_substep_loads());
    EXPECT_TRUE(b.cp->can_checkpoint());
    EXPECT_EQ(b.cp->fluid_cells(), 8 * 8 * 8);
}

// The unresolved loads are complete as the coupling gives them: buoyancy inside the
// pressure-gradient force, no virtual mass (its memory stays empty), so the DEM holds exactly
// the hydrodynamic loads.
TEST(UnresolvedAdapter, GrainLoadsAreTheHydrodynamicLoads) {
    Box b;
    b.add(Vec3(1.1e-3, 2.0e-3, 2.2e-3), Vec3(0.01, 0, 0));
    b.cp->grains_changed(b.sys());
    b.step();
    std::vector<Vec3> fe(1), te(1);
    coupling::VirtualMassMemory mem;
    b.cp->grain_loads(b.sys(), b.f, b.t, mem, fe, te);
    EXPECT_EQ(fe[0], b.f[0]);
    EXPECT_EQ(te[0], b.t[0]);
    EXPECT_TRUE(mem.empty());
}

TEST(UnresolvedAdapter, MomentumExchangeIsEqualAndOpposite) {
    Box b;
    b.add(Vec3(1.1e-3, 2.0e-3, 2.2e-3), Vec3(0.01, 0, 0));
    b.add(Vec3(2.9e-3, 1.7e-3, 1.6e-3), Vec3(0, -0.008, 0.004));
    b.add(Vec3(2.0e-3, 3.1e-3, 3.0e-3), Vec3::Zero());
    b.cp->grains_changed(b.sys());
    const double dt = b.conv.dt();
    for (int k = 0; k < 20; ++k) {
        const Vec3 p0 = b.cp->fluid_momentum();
        const Vec3 fg = b.step();
        const Vec3 dp = b.cp->fluid_momentum() - p0;
        // the fluid gains what the grains lose: dp = −Σ F_i Δt, to round-off
        EXPECT_LT((dp + fg * dt).norm(), 1e-9 * (fg.norm() * dt) + 1e-30) << "step " << k;
        // a grain moving through still mud is dragged back
        if (k == 0) {
            EXPECT_LT(b.f[0].x(), 0.0);
        }
    }
    EXPECT_GT(b.cp->fluid_momentum().x(), 0.0);  // and the mud follows the first grain
}

TEST(UnresolvedAdapter, GrainsAddedAndRemovedBetweenSteps) {
    Box b;
    EXPECT_DOUBLE_EQ(b.min_void_fraction(), 1.0);
    b.cp->grains_changed(b.sys());
    b.step();
    EXPECT_TRUE(b.f.empty());
    EXPECT_DOUBLE_EQ(b.min_void_fraction(), 1.0);
    // inserted (the injector's case): the void fraction drops under the new grain
    b.add(Vec3(2.0e-3, 2.0e-3, 2.0e-3), Vec3(0, 0, 0.01));
    b.add(Vec3(1.0e-3, 1.0e-3, 1.0e-3), Vec3(0.006, 0, 0));
    b.cp->grains_changed(b.sys());
    b.step();
    ASSERT_EQ(b.f.size(), 2u);
    EXPECT_LT(b.min_void_fraction(), 1.0);
    EXPECT_LT(b.f[0].z(), 0.0);
    // removed (the outlet's case): grain 0 leaves, grain 1 is now index 0 and keeps its load
    b.sys().remove_particles([](std::size_t i) { return i == 0; });
    b.cp->grains_changed(b.sys());
    const double dt = b.conv.dt();
    const Vec3 p0 = b.cp->fluid_momentum();
    const Vec3 fg = b.step();
    ASSERT_EQ(b.f.size(), 1u);
    EXPECT_LT(fg.x(), 0.0);  // the remaining grain, moving along x, is dragged back
    EXPECT_LT((b.cp->fluid_momentum() - p0 + fg * dt).norm(),
              1e-9 * fg.norm() * dt + 1e-14 * p0.norm());
    EXPECT_LT(b.min_void_fraction(), 1.0);
    b.sys().remove_particles([](std::size_t) { return true; });
    b.cp->grains_changed(b.sys());
    b.step();
    EXPECT_TRUE(b.f.empty());
    EXPECT_DOUBLE_EQ(b.min_void_fraction(), 1.0);
}

TEST(UnresolvedAdapter, RefusesVirtualMass) {
    Box b;  // a valid case builds
    const auto c =
        config::Case::parse(std::string(kCase) + "", "adapter.toml", {"coupling.virtual_mass=0.5"});
    const auto s = coupling::lattice_setup(c);
    units::Converter conv(s.converter_input);
    auto d = dem::setup_from_case(c);
    coupling::CouplerInput in{c, s, conv, *d.system, 0.4e-3, 0.4e-3, 1, {}};
    EXPECT_THROW(coupling::check_unresolved_case(in), InputError);
}

}  // namespace
