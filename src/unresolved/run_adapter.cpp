#include "bridgelb/unresolved/run_adapter.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "bridgelb/app/developed_profile.hpp"
#include "bridgelb/app/fluid_setup.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/geometry/voxelise.hpp"
#include "bridgelb/rheology/mapping.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/unresolved/options.hpp"
#include "bridgelb/unresolved/porous_fluid.hpp"

namespace bridgelb::unresolved {
namespace {

// The case's face conditions in lattice units (the same keys and meaning as the fluid mode's).
lbm::FaceCondition face_from_case(const config::Case& c, const units::Converter& conv,
                                  const std::vector<std::uint8_t>& flags, int nx, int ny, int nz, int face) {
    const std::string key = std::string("boundary.") + app::kFaceNames[face];
    const std::string type = c.str(key + ".type");
    if (type == "periodic") {
        const std::string other = std::string("boundary.") + app::kFaceNames[face ^ 1] + ".type";
        if (c.str(other) != "periodic")
            c.fail(key + ".type", fmt::format("a periodic face needs its opposite face periodic too ({} is \"{}\")",
                                              other, c.str(other)));
        return lbm::FaceCondition::periodic();
    }
    if (type == "wall") return lbm::FaceCondition::wall();
    if (type == "pressure") return lbm::FaceCondition::pressure(conv.pressure_to_lattice_density(c.real(key + ".pressure")));
    const Vec3 u = c.vec3(key + ".velocity");
    std::array<double, 3> ul{conv.to_lattice_velocity(u[0]), conv.to_lattice_velocity(u[1]),
                             conv.to_lattice_velocity(u[2])};
    if (c.str(key + ".profile") != "developed") return lbm::FaceCondition::velocity(ul);
    const int axis = face / 2, n[3] = {nx, ny, nz};
    const int ia = axis == 0 ? 1 : 0, ib = axis == 2 ? 1 : 2;
    const int na = n[ia], nb = n[ib];
    std::vector<std::uint8_t> mask(std::size_t(na) * nb);
    for (int b = 0; b < nb; ++b)
        for (int a = 0; a < na; ++a) {
            int p[3];
            p[axis] = face % 2 ? n[axis] - 1 : 0, p[ia] = a, p[ib] = b;
            mask[a + std::size_t(na) * b] = flags[p[0] + std::size_t(nx) * (p[1] + std::size_t(ny) * p[2])] == lbm::kFluid;
        }
    const auto shape = app::developed_profile(mask, na, nb, 1.0);
    std::vector<double> prof(3 * shape.size());
    for (std::size_t i = 0; i < shape.size(); ++i)
        for (int k = 0; k < 3; ++k) prof[3 * i + k] = shape[i] * ul[k];
    return lbm::FaceCondition::velocity_profile(std::move(prof));
}

class UnresolvedCoupler final : public app::Coupler {
public:
    explicit UnresolvedCoupler(const app::CouplerInput& in)
        : conv_(in.conv), origin_(in.setup.origin), opt_(read_options(in.c, in.conv.dx(), in.d_max)),
          fl_(in.setup.nx, in.setup.ny, in.setup.nz), cpl_(opt_.coupling) {
        const auto& s = in.setup;
        fl_.set_viscosity(conv_.lattice_viscosity());
        auto vox = geometry::voxelise(*s.scene.fluid, s.origin, conv_.dx(), s.nx, s.ny, s.nz);
        fl_.set_flags(vox.flags);
        flags_ = vox.flags;
        for (int f = 0; f < 6; ++f) fl_.set_face(lbm::Face(f), face_from_case(in.c, conv_, vox.flags, s.nx, s.ny, s.nz, f));
        if (auto m = app::mud_on_lattice(s, conv_)) map_ = std::move(*m);
        // ∇P̄ = ρ_f g: the fluid gets −∇P̄ + ρ_f ε g (+ the case's driving body force)
        const Vec3 g = in.dem.params().gravity;
        const Vec3 fb = in.c.vec3("fluid.body_force");
        std::array<double, 3> body{}, body_eps{};
        for (int a = 0; a < 3; ++a) {
            gradp_[a] = conv_.to_lattice_force_density(conv_.density() * g[a]);
            grav_[a] = conv_.to_lattice_acceleration(g[a]);
            body[a] = -gradp_[a] + conv_.to_lattice_force_density(fb[a]);
            body_eps[a] = grav_[a];  // ρ_lat = 1
        }
        fl_.set_body_force(body);
        fl_.set_body_force_eps(body_eps);
        fl_.initialise(1.0, {0, 0, 0});
        mass0_ = fl_.total_mass();
    }

    std::string mode() const override { return "unresolved"; }

    void grains_changed(const dem::System& dem) override {
        have_prev_ = false;  // indices moved: no history for the contact-force estimate
        load_grains(dem);
    }

    void before_fluid(const dem::System& dem) override {
        load_grains(dem);
        vprev_ = dem.particles().v;
        GrainsView gv{xl_, vl_, dl_, ml_, fixed_, other_};
        cpl_.before_fluid(fl_, gv, gradp_);
    }

    std::array<long long, 2> fluid_step() override {
        std::array<long long, 2> clamped{0, 0};
        if (map_) clamped = update_viscosity();
        fl_.step();
        return clamped;
    }

    void after_fluid(const dem::System& dem, std::span<Vec3> force, std::span<Vec3> torque) override {
        const std::size_t n = dem.particles().size();
        flat_.resize(n);
        cpl_.after_fluid(fl_, flat_);
        fprev_.resize(n);
        for (std::size_t i = 0; i < n && i < force.size(); ++i) {
            for (int a = 0; a < 3; ++a) force[i][a] = conv_.to_si_force(flat_[i][a]);
            fprev_[i] = force[i];
            if (i < torque.size()) torque[i] = Vec3::Zero();  // drag laws give no torque
        }
        have_prev_ = vprev_.size() == n;
    }

    bool loads_include_buoyancy() const override { return true; }
    // No virtual mass: Eq. 7 of the study keeps drag, pressure gradient and viscous force, and
    // the implicit drag already keeps light grains stable; the driver's explicit virtual-mass
    // update (a resolved-mode stabilisation) fed back through the contact-force estimate of
    // load_grains and made light SMP grains diverge (docs/theory/unresolved.md).
    bool uses_virtual_mass() const override { return false; }

    double outflow(int face) const override {
        const int axis = face / 2, n[3] = {fl_.nx(), fl_.ny(), fl_.nz()};
        const bool hi = face % 2;
        const double q = fl_.volume_flux(axis, hi ? n[axis] - 1 : 0);
        return conv_.to_si_volume_flux(hi ? q : -q);
    }

    lbm::Health check_health(double u_limit) const override {
        lbm::Health h;
        const auto& rho = fl_.density();
        const auto& U = fl_.velocity();
        const auto solid = fl_.solid();
        for (std::int64_t l = 0; l < fl_.cells(); ++l) {
            if (solid[l]) continue;
            const double u2 = U[3 * l] * U[3 * l] + U[3 * l + 1] * U[3 * l + 1] + U[3 * l + 2] * U[3 * l + 2];
            const char* what = !std::isfinite(rho[l])    ? "non-finite density"
                               : !std::isfinite(u2)      ? "non-finite velocity"
                               : u2 > u_limit * u_limit ? "|u| above limit"
                                                         : nullptr;
            if (!what) continue;
            h.ok = false, h.what = what, h.value = std::isfinite(rho[l]) ? std::sqrt(u2) : rho[l];
            h.cell = {int(l % fl_.nx()), int((l / fl_.nx()) % fl_.ny()), int(l / (std::int64_t(fl_.nx()) * fl_.ny()))};
            return h;
        }
        return h;
    }

    Vec3 fluid_velocity(const Vec3& x) const override {
        const Vec3 p = (x - origin_) / conv_.dx();
        const int c[3] = {int(std::floor(p[0])), int(std::floor(p[1])), int(std::floor(p[2]))};
        if (!fl_.grid().interior(c[0], c[1], c[2])) return Vec3::Zero();
        const auto l = fl_.grid().linear(c[0], c[1], c[2]);
        if (fl_.solid()[l]) return Vec3::Zero();
        const double e = fl_.eps()[l];  // interstitial velocity u = U/ε
        const auto& U = fl_.velocity();
        return Vec3(conv_.to_si_velocity(U[3 * l] / e), conv_.to_si_velocity(U[3 * l + 1] / e),
                    conv_.to_si_velocity(U[3 * l + 2] / e));
    }

    Vec3 fluid_momentum() const override {
        const auto m = fl_.population_momentum();
        const double dx = conv_.dx(), s = conv_.density() * dx * dx * dx * dx / conv_.dt();
        return Vec3(m[0] * s, m[1] * s, m[2] * s);
    }

    double mass_drift() const override { return fl_.total_mass() / mass0_ - 1.0; }
    std::int64_t fluid_cells() const override { return fl_.fluid_cells(); }

    void fill_frame(const dem::System& dem, io::ImageData& img) const override {
        (void)dem;
        const std::int64_t C = fl_.cells();
        const auto& U = fl_.velocity();
        io::ImageField vel{"superficial velocity [m/s]", 3, std::vector<double>(3 * C)};
        io::ImageField p{"pressure [Pa]", 1, std::vector<double>(C)};
        io::ImageField eps{"void fraction [1]", 1, std::vector<double>(C)};
        for (std::int64_t l = 0; l < C; ++l) {
            const bool s = fl_.solid()[l];
            for (int a = 0; a < 3; ++a) vel.values[3 * l + a] = s ? 0.0 : conv_.to_si_velocity(U[3 * l + a]);
            p.values[l] = s ? 0.0 : conv_.lattice_density_to_pressure(fl_.density()[l]);
            eps.values[l] = s ? 0.0 : fl_.eps()[l];
        }
        img.fields.push_back(std::move(vel));
        img.fields.push_back(std::move(p));
        img.fields.push_back(std::move(eps));
        if (map_) {
            io::ImageField mu{"apparent viscosity [Pa s]", 1, std::vector<double>(C)};
            const double s = conv_.density() * conv_.dx() * conv_.dx() / conv_.dt();
            for (std::int64_t l = 0; l < C; ++l) mu.values[l] = fl_.solid()[l] ? 0.0 : fl_.nu_at(l) * s;
            img.fields.push_back(std::move(mu));
        }
        img.flags = flags_;
    }

    void fill_pressure(std::vector<double>& pressure, std::vector<std::uint8_t>& flags) const override {
        const std::int64_t C = fl_.cells();
        pressure.resize(std::size_t(C));
        for (std::int64_t l = 0; l < C; ++l)
            pressure[l] = fl_.solid()[l] ? 0.0 : conv_.lattice_density_to_pressure(fl_.density()[l]);
        flags = flags_;
    }

    void summarise(nlohmann::json& j) const override {
        const auto& o = cpl_.options();
        j["unresolved"] = {{"drag", drag_law_name(o.law)},
                           {"kernel_width_m", o.kernel_width * conv_.dx()},
                           {"kernel_width_cells", o.kernel_width},
                           {"void_fraction_clamp", {o.eps_min, o.eps_max}},
                           {"pressure_force", o.pressure_force},
                           {"viscous_force", o.viscous_force},
                           {"viscosity_clamped_cells_low", clamped_total_[0]},
                           {"viscosity_clamped_cells_high", clamped_total_[1]}};
    }

    // Checkpoints: the porous fluid (populations, ρ, U, applied force, ε of the last step,
    // local viscosity), the contact-force estimate's memory (v and F_h of the last step) and
    // the counters. The coupling itself keeps nothing from step to step (before_fluid rebuilds
    // weights, fields and drag), and the void fraction it rebuilds is stored only because the
    // inlet velocity of injected grains reads it between steps.
    bool can_checkpoint() const override { return true; }

    void save_state(io::h5::Location& g) const override {
        auto f = g.create_group("porous_fluid");
        f.write("populations", fl_.populations());
        f.write("density", std::span<const double>(fl_.density()));
        f.write("velocity", std::span<const double>(fl_.velocity()));
        f.write("applied_force", std::span<const double>(fl_.applied_force()));
        f.write("void_fraction", std::span<const double>(fl_.eps()));
        f.write("local_viscosity", std::span<const double>(fl_.local_viscosity()));
        const std::int64_t steps = fl_.steps_taken();
        f.write("steps", std::span<const std::int64_t>(&steps, 1));
        g.write("velocity_last_step", std::span<const double>(flatten(vprev_)));
        g.write("force_last_step", std::span<const double>(flatten(fprev_)));
        const std::uint8_t hp = have_prev_;
        g.write("have_last_step", std::span<const std::uint8_t>(&hp, 1));
        g.write("mass0", std::span<const double>(&mass0_, 1));
        const std::int64_t cl[2] = {clamped_total_[0], clamped_total_[1]};
        g.write("viscosity_clamped_cells", std::span<const std::int64_t>(cl, 2));
    }

    void load_state(const io::h5::Location& g) override {
        const auto f = g.group("porous_fluid");
        auto pops = f.read<double>("populations"), rho = f.read<double>("density"),
             U = f.read<double>("velocity"), F = f.read<double>("applied_force"),
             eps = f.read<double>("void_fraction"), nu = f.read<double>("local_viscosity");
        const auto steps = f.read<std::int64_t>("steps");
        const std::size_t C = std::size_t(fl_.cells());
        auto expect = [&](const char* what, std::size_t got, std::size_t want) {
            if (got != want)
                throw InputError(fmt::format(
                    "{}: the unresolved coupling's {} holds {} values where this case's lattice "
                    "has {}: the file is damaged or of another lattice",
                    g.file_name(), what, got, want));
        };
        expect("populations", pops.size(), fl_.populations().size());
        expect("density", rho.size(), C), expect("velocity", U.size(), 3 * C),
            expect("applied force", F.size(), 3 * C);
        expect("void fraction", eps.size(), C), expect("step count", steps.size(), 1);
        if (!nu.empty()) expect("local viscosity", nu.size(), C);
        fl_.restore(pops, rho, U, F, steps[0]);
        fl_.eps() = std::move(eps);
        fl_.local_viscosity() = std::move(nu);
        const std::size_t n = xl_.size();  // grains_changed() loaded the restored grains
        auto v = unflatten(g.read<double>("velocity_last_step")),
             fp = unflatten(g.read<double>("force_last_step"));
        const auto hp = g.read<std::uint8_t>("have_last_step");
        expect("grain memory", hp.size(), 1);
        have_prev_ = hp[0] != 0;
        if (have_prev_)
            expect("grain velocities", v.size(), n), expect("grain forces", fp.size(), n);
        vprev_ = std::move(v), fprev_ = std::move(fp);
        mass0_ = g.read<double>("mass0").at(0);
        const auto cl = g.read<std::int64_t>("viscosity_clamped_cells");
        expect("clamp counters", cl.size(), 2);
        clamped_total_ = {cl[0], cl[1]};
    }

private:
  static std::vector<double> flatten(const std::vector<Vec3>& v) {
      std::vector<double> out(3 * v.size());
      for (std::size_t i = 0; i < v.size(); ++i)
          for (int a = 0; a < 3; ++a) out[3 * i + a] = v[i][a];
      return out;
  }
  static std::vector<Vec3> unflatten(const std::vector<double>& v) {
      std::vector<Vec3> out(v.size() / 3);
      for (std::size_t i = 0; i < out.size(); ++i)
          out[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      return out;
  }

    void load_grains(const dem::System& dem) {
        const auto& p = dem.particles();
        const std::size_t n = p.size();
        have_prev_ = have_prev_ && vprev_.size() == n && fprev_.size() == n;
        const double dx = conv_.dx(), mscale = 1.0 / (conv_.density() * dx * dx * dx);
        const double fscale = conv_.to_si_force(1.0);
        xl_.resize(n), vl_.resize(n), other_.resize(n), dl_.resize(n), ml_.resize(n), fixed_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            xl_[i] = (p.x[i] - origin_) / dx;
            for (int a = 0; a < 3; ++a) vl_[i][a] = conv_.to_lattice_velocity(p.v[i][a]);
            dl_[i] = 2 * p.r[i] / dx;
            ml_[i] = p.m[i] * mscale;
            // gravity and contacts over the last fluid step (m Δv/Δt less the hydrodynamic load it
            // had): the known forces of the implicit drag's velocity prediction, so a grain resting
            // on a wall is not predicted to fall (cfd_dem.cpp does the same)
            other_[i] = ml_[i] * grav_;
            if (have_prev_) other_[i] = (p.m[i] * (p.v[i] - vprev_[i]) / conv_.dt() - fprev_[i]) / fscale;
            fixed_[i] = p.fixed[i];
        }
    }

    // Apparent viscosity of the mud from the strain rate of the interstitial velocity
    // u = U/ε (central differences; one-sided next to walls and solids), clamped as the
    // fluid mode clamps it; returns the cells clamped low and high.
    std::array<long long, 2> update_viscosity() {
        const int nx = fl_.nx(), ny = fl_.ny(), nz = fl_.nz();
        const std::int64_t C = fl_.cells();
        auto& nu = fl_.local_viscosity();
        if (std::int64_t(nu.size()) != C) nu.assign(std::size_t(C), conv_.lattice_viscosity());
        const auto& U = fl_.velocity();
        const auto& E = fl_.eps();
        const auto solid = fl_.solid();
        const auto per = fl_.periodic();
        const double floor_ = map_->shear_rate_floor, lo = map_->nu_min, hi = map_->nu_max;
        long long nlo = 0, nhi = 0;
        const int n[3] = {nx, ny, nz};
#pragma omp parallel for collapse(2) schedule(static) reduction(+ : nlo, nhi)
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x) {
                    const std::int64_t l = (std::int64_t(z) * ny + y) * nx + x;
                    if (solid[l]) continue;
                    double grad[3][3];  // grad[a][b] = ∂_a u_b
                    const int c[3] = {x, y, z};
                    for (int a = 0; a < 3; ++a) {
                        std::int64_t nb[2];
                        double h = 0;
                        for (int s = 0; s < 2; ++s) {
                            int q[3] = {c[0], c[1], c[2]};
                            q[a] += s ? 1 : -1;
                            if (q[a] < 0 || q[a] >= n[a]) {
                                if (per[a]) q[a] = (q[a] + n[a]) % n[a];
                                else { nb[s] = l; continue; }
                            }
                            const std::int64_t k = (std::int64_t(q[2]) * ny + q[1]) * nx + q[0];
                            nb[s] = solid[k] ? l : k;
                        }
                        h = (nb[0] != l) + (nb[1] != l);
                        for (int b = 0; b < 3; ++b)
                            grad[a][b] = h > 0 ? (U[3 * nb[1] + b] / E[nb[1]] - U[3 * nb[0] + b] / E[nb[0]]) / h : 0.0;
                    }
                    double ss = 0;
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b) {
                            const double sab = 0.5 * (grad[a][b] + grad[b][a]);
                            ss += sab * sab;
                        }
                    const double gdot = std::max(std::sqrt(2 * ss), floor_);
                    double v = rheology::visit(map_->policy, [&](const auto& p) { return p.nu(gdot); });
                    if (v < lo) v = lo, ++nlo;
                    else if (v > hi) v = hi, ++nhi;
                    nu[l] = v;
                }
        clamped_total_[0] += nlo, clamped_total_[1] += nhi;
        return {nlo, nhi};
    }

    const units::Converter& conv_;
    Vec3 origin_;
    CaseOptions opt_;
    PorousFluid fl_;
    Coupling cpl_;
    std::optional<rheology::LatticeMap> map_;
    std::vector<std::uint8_t> flags_;
    Vec3 gradp_ = Vec3::Zero(), grav_ = Vec3::Zero();
    double mass0_ = 1;
    std::vector<Vec3> xl_, vl_, other_, flat_, vprev_, fprev_;
    bool have_prev_ = false;
    std::vector<double> dl_, ml_;
    std::vector<std::uint8_t> fixed_;
    std::array<long long, 2> clamped_total_{0, 0};
};

}  // namespace

void check_unresolved_case(const app::CouplerInput& in) {
    (void)read_options(in.c, in.conv.dx(), in.d_max);
    const auto& c = in.c;
    if (c.has("coupling.virtual_mass") && c.real("coupling.virtual_mass") > 0)
        c.fail("coupling.virtual_mass",
               fmt::format(
                   "{:g} asks for the resolved mode's virtual-mass stabilisation, which the "
                   "unresolved mode does "
                   "not apply: its grain-fluid force is Eq. 7 of the study (drag, pressure "
                   "gradient, viscous; "
                   "virtual mass neglected) with the drag implicit, which keeps light grains "
                   "stable without it "
                   "(docs/theory/unresolved.md). Remove the key or set coupling.virtual_mass = 0",
                   c.real("coupling.virtual_mass")));
}

std::unique_ptr<app::Coupler> make_unresolved_coupler(const app::CouplerInput& in) {
    return std::make_unique<UnresolvedCoupler>(in);
}

BRIDGELB_COUPLER("unresolved", make_unresolved_coupler, check_unresolved_case);

}  // namespace bridgelb::unresolved
