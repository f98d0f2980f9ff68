#include "bridgelb/unresolved/cfd_dem.hpp"

#include <cmath>

namespace bridgelb::unresolved {

CfdDem::CfdDem(lbm::Fluid<double>& fluid, dem::System& dem, const units::Converter& conv, CouplingOptions opt,
               const Vec3& origin, int dem_substeps)
    : fl_(fluid), dem_(dem), conv_(conv), cpl_(opt), origin_(origin), nsub_(std::max(1, dem_substeps)) {
    set_mean_pressure_gradient(Vec3::Zero());
}

void CfdDem::set_mean_pressure_gradient(const Vec3& g) {
    gradp_ = g;
    const Vec3 grav = dem_.params().gravity;
    std::array<double, 3> b{};
    for (int a = 0; a < 3; ++a) {
        b[a] = -conv_.to_lattice_force_density(g[a]);
        force_eps_[a] = conv_.to_lattice_acceleration(grav[a]);  // ρ_lat = 1
    }
    fl_.set_body_force(b);
    fl_.enable_porous();
}

void CfdDem::step() {
    auto& p = dem_.particles();
    const std::size_t n = p.size();
    const double dx = conv_.dx(), rho = conv_.density();
    const double mscale = 1.0 / (rho * dx * dx * dx);
    const double fscale = conv_.to_si_force(1.0);
    have_prev_ = have_prev_ && vprev_.size() == n && fhyd_.size() == n;
    xl_.resize(n), vl_.resize(n), other_.resize(n), flat_.resize(n), fhyd_.resize(n);
    dl_.resize(n), ml_.resize(n), fixed_.resize(n);
    const Vec3 gl(conv_.to_lattice_acceleration(dem_.params().gravity[0]),
                  conv_.to_lattice_acceleration(dem_.params().gravity[1]),
                  conv_.to_lattice_acceleration(dem_.params().gravity[2]));
    for (std::size_t i = 0; i < n; ++i) {
        xl_[i] = to_lattice(p.x[i]);
        for (int a = 0; a < 3; ++a) vl_[i][a] = conv_.to_lattice_velocity(p.v[i][a]);
        dl_[i] = 2 * p.r[i] / dx;
        ml_[i] = p.m[i] * mscale;
        // the other forces the grain feels over the step (gravity and its contacts): their mean
        // over the last fluid step, m Δv/Δt less the hydrodynamic load it had. Without the
        // contacts a grain resting on a floor would be predicted to fall and drag the fluid down.
        other_[i] = ml_[i] * gl;
        if (have_prev_) other_[i] = (p.m[i] * (p.v[i] - vprev_[i]) / conv_.dt() - fhyd_[i]) / fscale;
        fixed_[i] = p.fixed[i];
    }
    vprev_ = p.v;
    GrainsView gv{xl_, vl_, dl_, ml_, fixed_, other_};
    Vec3 gpl;
    for (int a = 0; a < 3; ++a) gpl[a] = conv_.to_lattice_force_density(gradp_[a]);
    cpl_.before_fluid(fl_, gv, gpl, force_eps_);
    fl_.step();
    cpl_.after_fluid(fl_, flat_);
    for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) fhyd_[i][a] = conv_.to_si_force(flat_[i][a]);
        // the DEM's first half-kick uses the stored total force: swap the old load for the new
        p.f[i] += fhyd_[i] - p.fext[i];
        p.fext[i] = fhyd_[i];
    }
    dem_.advance(nsub_, conv_.dt() / nsub_);
    have_prev_ = true;
}

void CfdDem::wrap_periodic() {
    auto& p = dem_.particles();
    const int nn[3] = {fl_.nx(), fl_.ny(), fl_.nz()};
    const auto per = periodic_axes(fl_);
    for (auto& x : p.x)
        for (int a = 0; a < 3; ++a) {
            if (!per[a]) continue;
            const double L = nn[a] * conv_.dx();
            double r = x[a] - origin_[a];
            r -= L * std::floor(r / L);
            x[a] = origin_[a] + r;
        }
}

Vec3 CfdDem::fluid_momentum() const {
    const auto m = fl_.population_momentum();
    const double dx = conv_.dx(), dt = conv_.dt();
    const double s = conv_.density() * dx * dx * dx * dx / dt;
    return Vec3(m[0] * s, m[1] * s, m[2] * s);
}

Vec3 CfdDem::grain_momentum() const {
    const auto& p = dem_.particles();
    Vec3 s = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) s += p.m[i] * p.v[i];
    return s;
}

}  // namespace bridgelb::unresolved
