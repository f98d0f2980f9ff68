// The mud's temperature field of a case and the grains it heats (coupling/heat.hpp).
#include "bridgelb/coupling/heat.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/dem/grain_heating.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/parallel/digest.hpp"

namespace bridgelb::coupling {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Above this grid Péclet number a magic product below 1/4 was measured to diverge (random field
// in uniform flow, 3000 steps: Λ = 1/12 blew up at U dx/α = 30 and at 50, held at 20).
constexpr double kPecletLimitBelowQuarter = 10.0;
// Above this grid Péclet number (Λ = 1/4) the temperature field is not monotone. Measured on
// cases/fluid/slot_flow.toml with the fracture faces 120 K above the mud, t = 0.1 s: the mud's
// range overshoots the walls' by 0.5 % at U dx/α = 2, 2 % at 4.75, 17 % at 9.5 and by 170 % at
// 47.5 (checkerboard oscillations in the sheared flow along the faces); a front carried in
// through an open face alone stays within 1.5 % up to 40 (docs/theory/thermal.md §4).
constexpr double kPecletLimit = 5.0;
}  // namespace

ThermalParams thermal_params(const config::Case& c, const LatticeSetup& s,
                             const units::Converter& conv) {
    ThermalParams p;
    if (c.str("simulation.mode") == "dem")
        c.fail("thermal.enabled",
               "a dry DEM run (simulation.mode = \"dem\") has no mud to carry a temperature; "
               "use a lattice mode (fluid, resolved, unresolved) or set thermal.enabled = false");
    p.conductivity = c.real("thermal.conductivity");
    p.heat_capacity = c.real("thermal.heat_capacity");
    p.density = conv.density();
    p.diffusivity = p.conductivity / (p.density * p.heat_capacity);
    p.initial = c.real("thermal.initial_temperature");
    p.inflow =
        c.has("thermal.inflow_temperature") ? c.real("thermal.inflow_temperature") : p.initial;
    p.fixed_walls = c.str("thermal.walls") == "temperature";
    p.wall = c.has("thermal.wall_temperature") ? c.real("thermal.wall_temperature") : p.initial;
    p.fracture =
        c.has("thermal.fracture_temperature") ? c.real("thermal.fracture_temperature") : p.wall;
    if (!p.fixed_walls)
        for (const char* k : {"thermal.wall_temperature", "thermal.fracture_temperature"})
            if (c.has(k))
                c.fail(k,
                       "has no effect with thermal.walls = \"adiabatic\"; remove it or set "
                       "thermal.walls = "
                       "\"temperature\"");
    if (c.has("thermal.fracture_temperature") && s.scene.kind != "wellbore")
        c.fail("thermal.fracture_temperature",
               fmt::format("applies to the wellbore shape's fracture faces; geometry.shape = "
                           "\"{}\" has none: use "
                           "thermal.wall_temperature",
                           s.scene.kind));
    // A face's own temperature must have a face to act on.
    for (const char* f : kFaceNames) {
        const std::string key = std::string("boundary.") + f + ".temperature";
        if (!c.has(key)) continue;
        const std::string type = c.str(std::string("boundary.") + f + ".type");
        if (type == "periodic")
            c.fail(key,
                   "a periodic face has no temperature of its own; remove it or make the face a "
                   "wall, pressure or velocity face");
        if (type == "wall" && !p.fixed_walls)
            c.fail(key,
                   "a wall face with thermal.walls = \"adiabatic\" has no temperature; set "
                   "thermal.walls = \"temperature\" or remove it");
    }
    p.magic = c.real("thermal.magic");
    p.lattice_diffusivity = p.diffusivity * conv.dt() / (conv.dx() * conv.dx());
    p.tau = p.lattice_diffusivity / lbm::d3q7::ce + 0.5;
    p.grid_peclet = conv.characteristic_velocity() * conv.dx() / p.diffusivity;
    p.prandtl = conv.to_si_kinematic_viscosity(conv.lattice_viscosity()) / p.diffusivity;
    if (p.grid_peclet > kPecletLimit)
        c.fail(
            "thermal.conductivity",
            fmt::format(
                "{:g} W/(m K) gives a grid Péclet number U dx / α = {:.3g} (α = {:.3g} m²/s, U = "
                "fluid.velocity_scale, dx = {:.3g} m) above {:g}, where the thermal lattice no "
                "longer "
                "keeps the temperature within the walls' range (measured, docs/theory/thermal.md "
                "§4). Refine lattice.dx, or "
                "raise thermal.conductivity to at least {:.3g} W/(m K) as a scaled regime (the "
                "mud's "
                "Prandtl number falls from {:.3g}; say so in the case header)",
                p.conductivity, p.grid_peclet, p.diffusivity, conv.dx(), kPecletLimit,
                p.conductivity * p.grid_peclet / kPecletLimit, p.prandtl));
    if (p.magic < 0.25 && p.grid_peclet > kPecletLimitBelowQuarter)
        c.fail("thermal.magic",
               fmt::format("{:g} with a grid Péclet number U dx / α = {:.3g} > {:g}: the thermal "
                           "lattice is unstable "
                           "there (measured); set thermal.magic = 0.25 (stable at every Péclet "
                           "number measured), or "
                           "raise the diffusivity (thermal.conductivity) or refine lattice.dx",
                           p.magic, p.grid_peclet, kPecletLimitBelowQuarter));
    return p;
}

std::string describe_thermal(const ThermalParams& p) {
    std::string s = fmt::format(
        "  thermal: α = {:.4g} m²/s (k {:g} W/(m K), c_p {:g} J/(kg K), ρ {:g} kg/m³), Pr = "
        "{:.4g}\n"
        "    lattice: D = {:.4g}, τ_T = {:.6g}, Λ = {:g}; grid Péclet U dx/α = {:.3g}\n"
        "    temperatures: initial {:g} K, inflow {:g} K, walls {}\n",
        p.diffusivity, p.conductivity, p.heat_capacity, p.density, p.prandtl, p.lattice_diffusivity,
        p.tau, p.magic, p.grid_peclet, p.initial, p.inflow,
        p.fixed_walls ? fmt::format("{:g} K, fracture faces {:g} K", p.wall, p.fracture)
                      : std::string("adiabatic"));
    if (p.grid_peclet > 2)
        s += fmt::format(
            "    note: grid Péclet {:.3g} > 2: temperature jumps at the walls overshoot by up to 2 "
            "% at U dx/α "
            "≤ 5 (measured, docs/theory/thermal.md §4)\n",
            p.grid_peclet);
    return s;
}

void refuse_unused_thermal_keys(const config::Case& c) {
    for (const char* k :
         {"thermal.conductivity", "thermal.heat_capacity", "thermal.initial_temperature",
          "thermal.inflow_temperature", "thermal.walls", "thermal.wall_temperature",
          "thermal.fracture_temperature", "thermal.magic"})
        if (c.has(k))
            c.fail(k,
                   "has no effect while thermal.enabled = false; set thermal.enabled = true or "
                   "remove it");
    for (const char* f : kFaceNames)
        if (const std::string k = std::string("boundary.") + f + ".temperature"; c.has(k))
            c.fail(k,
                   "has no effect while thermal.enabled = false; set thermal.enabled = true or "
                   "remove it");
}

Heat::Heat(const ThermalParams& p, const LatticeSetup& s, const units::Converter& conv,
           const parallel::Block& b)
    : p_(p),
      origin_(s.origin + Vec3(b.lo[0], b.lo[1], b.lo[2]) * conv.dx()),  // the block's corner
      lattice_origin_(s.origin),
      dx_(conv.dx()),
      nx_(b.n[0]),
      ny_(b.n[1]),
      nz_(b.n[2]),
      lo_(b.lo),
      global_{s.nx, s.ny, s.nz},
      th_(b.n[0], b.n[1], b.n[2]),
      rho_f_(conv.density()) {}

std::unique_ptr<Heat> Heat::from_case(const config::Case& c, const LatticeSetup& s,
                                      const units::Converter& conv, const lbm::Fluid<double>& fluid,
                                      const std::array<std::string, 6>& face_type,
                                      const parallel::Decomposition* dec) {
    if (!c.flag("thermal.enabled")) {
        refuse_unused_thermal_keys(c);
        return nullptr;
    }
    const ThermalParams p = thermal_params(c, s, conv);
    const bool blocks = dec && dec->ranks() > 1;
    const parallel::Block blk =
        blocks ? dec->block(parallel::rank()) : parallel::Block{{0, 0, 0}, {s.nx, s.ny, s.nz}};
    std::unique_ptr<Heat> h(new Heat(p, s, conv, blk));
    h->block_ = blk;
    h->reference_ = p.initial;
    auto& th = h->th_;
    th.set_diffusivity(p.lattice_diffusivity, p.magic);
    th.set_flags(fluid.flags());
    for (int f = 0; f < 6; ++f) {
        // A face's own temperature (boundary.<face>.temperature) replaces the walls' or the
        // inflow's.
        const std::string key = std::string("boundary.") + kFaceNames[f] + ".temperature";
        const bool own = c.has(key);  // checked by thermal_params
        const double T =
            (own ? c.real(key) : (face_type[f] == "wall" ? p.wall : p.inflow)) - h->reference_;
        lbm::ThermalFace tf;
        if (face_type[f] == "periodic")
            tf.type = lbm::ThermalFaceType::periodic;
        else if (face_type[f] == "wall")
            tf = p.fixed_walls ? lbm::ThermalFace{lbm::ThermalFaceType::temperature, T}
                               : lbm::ThermalFace{lbm::ThermalFaceType::adiabatic, 0.0};
        else
            tf = {lbm::ThermalFaceType::open, T};  // pressure, velocity
        // A face between blocks of a decomposed lattice: the neighbour's cells lie behind it.
        if (fluid.face(lbm::Face(f)).type == lbm::FaceType::halo) {
            tf = {lbm::ThermalFaceType::halo, 0.0};
            h->decomposed_ = true;
        }
        th.set_face(lbm::Face(f), tf);
    }
    for (int a = 0; a < 3; ++a) h->periodic_[a] = face_type[2 * a] == "periodic";
    // The wellbore's formation: solid cells beyond the pipe wall, where the fracture's faces
    // are, take the fracture temperature; the pipe's wall the wall temperature. By the global
    // row y of the cell (wrapped on a periodic axis: a ghost across a seam).
    const bool wellbore = s.scene.kind == "wellbore";
    const double R = 0.5 * s.scene.pipe_diameter, half_aperture = 0.5 * s.scene.aperture;
    const double y_mouth =
        wellbore ? std::sqrt(std::max(R * R - half_aperture * half_aperture, 0.0)) : 0.0;
    auto wall_T = [&](int global_y) {
        if (h->periodic_[1]) global_y = (global_y % s.ny + s.ny) % s.ny;
        const double yc = s.origin.y() + (global_y + 0.5) * conv.dx();
        return (wellbore && yc > y_mouth ? p.fracture : p.wall) - h->reference_;
    };
    const int bx = blk.n[0], by = blk.n[1], bz = blk.n[2];
    if (p.fixed_walls) {
        const auto flags = fluid.flags();
        std::vector<double> Tw(flags.size(), kNaN);
        for (int z = 0; z < bz; ++z)
            for (int y = 0; y < by; ++y)
                for (int x = 0; x < bx; ++x) {
                    const std::size_t l =
                        std::size_t(x) + std::size_t(bx) * (std::size_t(y) + std::size_t(by) * z);
                    if (flags[l] == lbm::kFluid) continue;
                    Tw[l] = wall_T(blk.lo[1] + y);
                }
        th.set_wall_temperature(Tw);
    }
    if (h->decomposed_) {
        // The ghosts behind halo faces: the fluid's flags of them, and the wall temperature a
        // solid one has on the rank that holds it.
        const auto ghost = fluid.halo_flags();
        const lbm::Grid& g = th.grid();
        std::vector<double> ghost_T;
        if (p.fixed_walls) {
            ghost_T.assign(std::size_t(g.cells), kNaN);
            for (int z = -1; z <= bz; ++z)
                for (int y = -1; y <= by; ++y)
                    for (int x = -1; x <= bx; ++x) {
                        if (g.interior(x, y, z)) continue;
                        const std::size_t i = std::size_t(g.index(x, y, z));
                        if (ghost[i] != lbm::kFluid) ghost_T[i] = wall_T(blk.lo[1] + y);
                    }
        }
        th.set_halo(ghost, ghost_T);
    }
    th.initialise(0.0);  // p.initial − reference_
    h->advective_form_ = c.str("simulation.mode") == "resolved";
    if (h->decomposed_) {
        if (!blocks)
            throw RunError(
                "thermal set-up: the fluid has halo faces but no decomposition was given");
        const auto ghost = fluid.halo_flags();
        h->ghost_flags_.assign(ghost.begin(), ghost.end());
        h->u_halo_ = std::make_unique<parallel::FieldHalo>(*dec, parallel::rank());
        h->halo_ =
            std::make_unique<parallel::HaloExchange<lbm::Thermal>>(*dec, parallel::rank(), th);
    }
    return h;
}

Heat::~Heat() = default;

void Heat::step(const lbm::Fluid<double>& fluid) {
    if (!fluid.has_velocity_field())
        throw RunError(
            "thermal step: the fluid writes no velocity field (enable_velocity_field was not "
            "called)");
    // The porous fluid's superficial U is not divergence-free where the void fraction changes
    // (∇·U = −∂ε/∂t as grains move), nor is the velocity the immersed boundary forces around a
    // resolved grain (its smeared forcing moves mud across the surface): advected in
    // conservative form, ∇·(U T), a uniform temperature would change by T ∇·U (measured: a
    // settling grain's cell at 351.5 K in mud held at 350 K, validation thermal-grain-path; in
    // resolved mode, a grain settling in a closed box of mud at 415 K: the mud at 408.8–421.8 K
    // and the grain 0.82 K off, 414.1–416.0 K and 0.06 K with the source, both with the lattice
    // carrying T itself; reference_ now removes the uniform part). The source T ∇·U makes it U·∇T.
    if (!fluid.porous() && !advective_form_) {
        th_.step(fluid.velocity_field());
        return;
    }
    const auto U = fluid.velocity_field();
    const auto flags = th_.flags();
    const int n[3] = {nx_, ny_, nz_};
    // A decomposed lattice: the neighbours' planes of U behind the halo faces (the other two
    // axes' cells, the lower axis fastest), read where a one-rank lattice reads its own cell.
    std::array<std::vector<double>, 6> ghost_U;
    if (decomposed_) ghost_U = u_halo_->exchange(U, 3);
    const lbm::Grid& grid = th_.grid();
    divu_.assign(flags.size(), 0.0);
    auto lin = [&](int x, int y, int z) {
        return std::size_t(x) + std::size_t(nx_) * (std::size_t(y) + std::size_t(ny_) * z);
    };
#pragma omp parallel for schedule(static)
    for (int z = 0; z < nz_; ++z)
        for (int y = 0; y < ny_; ++y)
            for (int x = 0; x < nx_; ++x) {
                const std::size_t l = lin(x, y, z);
                if (flags[l] != lbm::kFluid) continue;
                double div = 0;
                for (int a = 0; a < 3; ++a) {
                    // Central difference; a solid or outside neighbour takes the cell's own U
                    // (one-sided).
                    int c[3] = {x, y, z};
                    auto side = [&](int s) {
                        int m[3] = {c[0], c[1], c[2]};
                        m[a] += s;
                        if (m[a] < 0 || m[a] >= n[a]) {
                            const int f = 2 * a + (s > 0 ? 1 : 0);
                            if (decomposed_ && u_halo_->has(f)) {
                                if (ghost_flags_[std::size_t(grid.index(m[0], m[1], m[2]))] !=
                                    lbm::kFluid)
                                    return U[3 * l + a];
                                const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
                                const std::size_t k =
                                    std::size_t(m[v]) * std::size_t(n[u]) + std::size_t(m[u]);
                                return ghost_U[std::size_t(f)][3 * k + std::size_t(a)];
                            }
                            if (!periodic_[a]) return U[3 * l + a];
                            m[a] = (m[a] + n[a]) % n[a];
                        }
                        const std::size_t k = lin(m[0], m[1], m[2]);
                        return flags[k] == lbm::kFluid ? U[3 * k + a] : U[3 * l + a];
                    };
                    div += 0.5 * (side(1) - side(-1));
                }
                divu_[l] = div;
            }
    th_.step(U, divu_);
}

double Heat::temperature_at(const Vec3& x) const {
    return sample(std::span<const Vec3>(&x, 1), nullptr).temperature[0];
}

Heat::Samples Heat::sample(std::span<const Vec3> points, const lbm::Fluid<double>* fluid) const {
    auto v = block_samples(points, fluid);
    if (decomposed_) parallel::sum_disjoint(v);
    return finish_samples(points, v, fluid != nullptr);
}

std::vector<double> Heat::block_samples(std::span<const Vec3> points,
                                        const lbm::Fluid<double>* fluid) const {
    // Per point: the 8 cells' temperatures around it, whether each is a fluid cell of this
    // block, and ν of the cell holding it; the cells of the whole lattice, each rank filling
    // those of its block (zero elsewhere, so the sum over the ranks is exact).
    constexpr std::size_t kPer = kSampleValues;
    const std::size_t np = points.size();
    std::vector<double> v(np * kPer, 0.0);
    const auto flags = th_.flags();
    const int lo[3] = {lo_[0], lo_[1], lo_[2]}, n[3] = {nx_, ny_, nz_};
    auto local = [&](int i, int j, int k, std::size_t& l) {
        const int c[3] = {i - lo[0], j - lo[1], k - lo[2]};
        for (int a = 0; a < 3; ++a)
            if (c[a] < 0 || c[a] >= n[a]) return false;
        l = std::size_t(c[0]) + std::size_t(nx_) * (std::size_t(c[1]) + std::size_t(ny_) * c[2]);
        return true;
    };
    for (std::size_t p = 0; p < np; ++p) {
        double* e = &v[p * kPer];
        // Cell centres at origin + (i + ½) dx: trilinear over the 8 around x, fluid cells only.
        const Vec3 g = (points[p] - lattice_origin_) / dx_ - Vec3(0.5, 0.5, 0.5);
        const int i0 = int(std::floor(g.x())), j0 = int(std::floor(g.y())),
                  k0 = int(std::floor(g.z()));
        int slot = 0;
        for (int dk = 0; dk < 2; ++dk)
            for (int dj = 0; dj < 2; ++dj)
                for (int di = 0; di < 2; ++di, ++slot) {
                    std::size_t l = 0;
                    if (!local(i0 + di, j0 + dj, k0 + dk, l) || flags[l] != lbm::kFluid) continue;
                    const int c[3] = {i0 + di - lo[0], j0 + dj - lo[1], k0 + dk - lo[2]};
                    e[slot] = th_.temperature(c[0], c[1], c[2]), e[8 + slot] = 1;
                }
        if (fluid) {
            // The mud's local ν at the cell holding the point (the law's, for a non-Newtonian mud).
            const Vec3 q = (points[p] - lattice_origin_) / dx_;
            const int c[3] = {std::clamp(int(q.x()), 0, global_[0] - 1),
                              std::clamp(int(q.y()), 0, global_[1] - 1),
                              std::clamp(int(q.z()), 0, global_[2] - 1)};
            std::size_t l = 0;
            if (local(c[0], c[1], c[2], l)) e[16] = fluid->viscosity_at(std::int64_t(l));
        }
    }
    return v;
}

Heat::Samples Heat::finish_samples(std::span<const Vec3> points, std::span<const double> v,
                                   bool viscosity) const {
    constexpr std::size_t kPer = kSampleValues;
    const std::size_t np = points.size();
    Samples out;
    out.temperature.resize(np);
    if (viscosity) out.viscosity.resize(np);
    for (std::size_t p = 0; p < np; ++p) {
        const double* e = &v[p * kPer];
        const Vec3 g = (points[p] - lattice_origin_) / dx_ - Vec3(0.5, 0.5, 0.5);
        const double fx = g.x() - std::floor(g.x()), fy = g.y() - std::floor(g.y()),
                     fz = g.z() - std::floor(g.z());
        double sw = 0, sT = 0;
        int slot = 0;
        for (int dk = 0; dk < 2; ++dk)
            for (int dj = 0; dj < 2; ++dj)
                for (int di = 0; di < 2; ++di, ++slot) {
                    if (e[8 + slot] == 0) continue;
                    const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
                    sw += w, sT += w * e[slot];
                }
        out.temperature[p] = sw > 1e-12 ? reference_ + sT / sw : kNaN;
        if (viscosity) out.viscosity[p] = e[16];
    }
    return out;
}

void Heat::heat_one(dem::System& dem, std::size_t i, double T_f, const Vec3& u_f, double nu_f,
                    double dt) {
    auto& P = dem.particles();
    const auto& sp = dem.species()[std::size_t(P.species[i])];
    double& Tp = dem.temperature()[i];
    if (std::isnan(Tp)) {  // a new grain enters at the mud's temperature
        Tp = T_f;
        return;
    }
    const double d = 2 * P.r[i];
    const double mu = rho_f_ * nu_f;
    const double Re = rho_f_ * (u_f - P.v[i]).norm() * d / mu;
    const double Pr = mu * p_.heat_capacity / p_.conductivity;
    const double Nu = dem::ranz_marshall_nusselt(Re, Pr);
    const double rho_p = P.m[i] / (4.0 / 3.0 * std::numbers::pi * P.r[i] * P.r[i] * P.r[i]);
    const double tau = dem::heating_time(rho_p, sp.heat_capacity, d, Nu, p_.conductivity);
    Tp = dem::lumped_temperature(Tp, T_f, dt, tau);
    min_tau_ = heated_ == 0 ? tau : std::min(min_tau_, tau);
    max_grain_T_ = heated_ == 0 ? Tp : std::max(max_grain_T_, Tp);
    ++heated_;
}

void Heat::heat_grains(
    dem::System& dem, const lbm::Fluid<double>& fluid, double dt, bool resolved,
    const std::function<std::vector<Vec3>(std::span<const Vec3>)>& fluid_velocities) {
    auto& P = dem.particles();
    heated_ = 0;
    if (grain_ranks_) {
        heat_own_grains(dem, fluid, dt, resolved, fluid_velocities);
        return;
    }
    // Sampled for all grains at once (one exchange on ranks).
    const int per = resolved ? 6 : 1;
    const std::vector<Vec3> where = mud_points(dem, resolved);
    // The lattice ν at each centre's cell: with the temperatures when they are sampled at the
    // centres (one pass and one exchange), apart for a resolved grain's six points.
    auto at_points = sample(where, resolved ? nullptr : &fluid);
    const auto T_at = std::move(at_points.temperature);
    const auto nu_at = resolved ? sample(P.x, &fluid).viscosity : std::move(at_points.viscosity);
    // The mud's velocity where it has a temperature (every rank alike: one exchange on ranks).
    std::vector<Vec3> wet;
    for (std::size_t k = 0; k < where.size(); ++k)
        if (!std::isnan(T_at[k])) wet.push_back(where[k]);
    const auto u_wet = fluid_velocities(wet);
    std::size_t next_wet = 0;
    for (std::size_t i = 0; i < P.x.size(); ++i) {
        const Vec3 c = P.x[i];
        const auto& ex = dem.species()[std::size_t(P.species[i])].expansion;
        if (ex.enabled && ex.trigger == dem::Expansion::Trigger::Temperature && P.active[i] &&
            activated_ids_.insert(P.id[i]).second)
            activations_.push_back({P.id[i], P.t_active[i], c});
        double T_f = 0;
        Vec3 u = Vec3::Zero();
        int n = 0;
        for (int k = 0; k < per; ++k) {
            const std::size_t at = i * std::size_t(per) + std::size_t(k);
            if (std::isnan(T_at[at])) continue;
            T_f += T_at[at], u += u_wet[next_wet++], ++n;
        }
        if (n == 0) continue;  // no mud around it (in a wall): its temperature is kept
        T_f /= n, u /= n;
        const double nu = nu_at[i] * dx_ * dx_ / dt;  // the thermal step is the fluid step
        heat_one(dem, i, T_f, u, nu, dt);
    }
}

std::vector<Vec3> Heat::mud_points(const dem::System& dem, bool resolved) const {
    const auto& P = dem.particles();
    std::vector<Vec3> where;
    where.reserve(P.x.size() * (resolved ? 6 : 1));
    for (std::size_t i = 0; i < P.x.size(); ++i) {
        const Vec3 c = P.x[i];
        if (!resolved) {
            where.push_back(c);
            continue;
        }
        const double r = P.r[i] + 1.5 * dx_;
        for (int a = 0; a < 3; ++a)
            for (int sgn : {-1, 1}) {
                Vec3 q = c;
                q[a] += sgn * r;
                where.push_back(q);
            }
    }
    return where;
}

void Heat::divide_grains(parallel::DemExchange& exchange) {
    grain_ranks_ = &exchange;
}

void Heat::heat_own_grains(
    dem::System& dem, const lbm::Fluid<double>& fluid, double dt, bool resolved,
    const std::function<std::vector<Vec3>(std::span<const Vec3>)>& fluid_velocities) {
    auto& P = dem.particles();
    const std::size_t n = P.size(), per = resolved ? 6 : 1;
    // Every rank samples its cells for the grains it holds (its own and its copies; the points
    // of heat_grains); the owner adds the copies' parts. Each cell is one rank's, and every cell
    // a grain's points read lies within the copies' reach (r + 3 dx in the resolved mode), so
    // the sums are exact and the owner's samples are one rank's bit for bit.
    const std::vector<Vec3> where = mud_points(dem, resolved);
    auto v = block_samples(where, resolved ? nullptr : &fluid);
    grain_ranks_->sum_to_owners(dem, v, int(per * kSampleValues));
    const auto at = finish_samples(where, v, !resolved);
    std::vector<double> nu_cell;  // the lattice ν at each centre's cell
    if (resolved) {
        auto c = block_samples(P.x, &fluid);
        grain_ranks_->sum_to_owners(dem, c, int(kSampleValues));
        nu_cell = finish_samples(P.x, c, true).viscosity;
    } else {
        nu_cell = at.viscosity;
    }
    std::vector<double> u(3 * per * n);
    {
        const auto part = fluid_velocities(where);  // this rank's cells' share
        for (std::size_t k = 0; k < part.size(); ++k)
            for (int a = 0; a < 3; ++a) u[3 * k + std::size_t(a)] = part[k][a];
    }
    grain_ranks_->sum_to_owners(dem, u, int(3 * per));
    std::vector<double> fresh;  // the activations found here: id, time, x
    for (std::size_t i = 0; i < n; ++i) {
        if (P.ghost[i]) continue;
        const auto& ex = dem.species()[std::size_t(P.species[i])].expansion;
        if (ex.enabled && ex.trigger == dem::Expansion::Trigger::Temperature && P.active[i] &&
            !activated_ids_.count(P.id[i]))
            fresh.insert(fresh.end(),
                         {double(P.id[i]), P.t_active[i], P.x[i].x(), P.x[i].y(), P.x[i].z()});
        // The mean over the points with mud, summed in heat_grains' order.
        double T_f = 0;
        Vec3 u_f = Vec3::Zero();
        int wet = 0;
        for (std::size_t k = i * per; k < (i + 1) * per; ++k) {
            if (std::isnan(at.temperature[k])) continue;
            T_f += at.temperature[k], u_f += Vec3(u[3 * k], u[3 * k + 1], u[3 * k + 2]), ++wet;
        }
        if (wet == 0) continue;  // no mud around it: its temperature kept
        T_f /= wet, u_f /= wet;
        const double nu = nu_cell[i] * dx_ * dx_ / dt;
        heat_one(dem, i, T_f, u_f, nu, dt);
    }
    // The copies take their owner's temperature: they activate with it in the DEM's step.
    grain_ranks_->copy_to_ghosts(dem, dem.temperature(), 1);
    // Every rank keeps every activation, in id order within a step as one rank records them.
    share_activations(fresh);
}

void Heat::share_activations(const std::vector<double>& fresh) {
    constexpr std::size_t kPer = 5;
    const auto counts = parallel::all_gather(std::int64_t(fresh.size() / kPer));
    const std::int64_t most = *std::max_element(counts.begin(), counts.end());
    if (most == 0) return;
    std::vector<double> padded(fresh);
    padded.resize(std::size_t(most) * kPer, kNaN);
    const auto all = parallel::all_gather(padded);
    std::vector<Activation> found;
    for (std::size_t k = 0; k + kPer <= all.size(); k += kPer)
        if (!std::isnan(all[k]))
            found.push_back(
                {std::int64_t(all[k]), all[k + 1], Vec3(all[k + 2], all[k + 3], all[k + 4])});
    std::sort(found.begin(), found.end(),
              [](const Activation& a, const Activation& b) { return a.id < b.id; });
    for (const auto& a : found)
        if (activated_ids_.insert(a.id).second) activations_.push_back(a);
}

void Heat::adopt_new_grains(dem::System& dem) const {
    auto& P = dem.particles();
    auto& T = dem.temperature();
    if (grain_ranks_) {
        // Divided grains: the owners sample their own grains (as heat_own_grains), the copies
        // take their owner's.
        auto v = block_samples(P.x, nullptr);
        grain_ranks_->sum_to_owners(dem, v, int(kSampleValues));
        const auto Tf = finish_samples(P.x, v, false).temperature;
        for (std::size_t i = 0; i < P.size(); ++i)
            if (!P.ghost[i] && std::isnan(T[i])) T[i] = std::isnan(Tf[i]) ? p_.initial : Tf[i];
        grain_ranks_->copy_to_ghosts(dem, T, 1);
        return;
    }
    std::vector<std::size_t> fresh;
    std::vector<Vec3> where;
    for (std::size_t i = 0; i < P.x.size(); ++i)
        if (std::isnan(T[i])) fresh.push_back(i), where.push_back(P.x[i]);
    const auto Tf = sample(where, nullptr).temperature;
    for (std::size_t k = 0; k < fresh.size(); ++k)
        T[fresh[k]] = std::isnan(Tf[k]) ? p_.initial : Tf[k];
}

void Heat::append_fields(std::vector<io::ImageField>& out) const {
    io::ImageField T{"temperature [K]", 1,
                     std::vector<double>(std::size_t(th_.grid().interior_cells()))};
    th_.fill_temperature(T.values, (p_.fixed_walls ? p_.wall : p_.initial) - reference_);
    for (double& v : T.values) v += reference_;
    out.push_back(std::move(T));
}

std::vector<double> Heat::block_cells() const {
    const lbm::Grid& g = th_.grid();
    const auto pop = th_.raw_populations();
    const auto flags = th_.flags();
    constexpr int Q = lbm::d3q7::Q;
    std::vector<double> out(std::size_t(g.interior_cells()) * Q, 0.0);
    for (int z = 0; z < g.nz; ++z)
        for (int y = 0; y < g.ny; ++y)
            for (int x = 0; x < g.nx; ++x) {
                const std::size_t l = std::size_t(g.linear(x, y, z));
                if (flags[l] != lbm::kFluid) continue;  // rebuilt by the links each step
                for (int q = 0; q < Q; ++q)
                    out[l * Q + std::size_t(q)] = pop[std::size_t(th_.slot(q, g.index(x, y, z)))];
            }
    return out;
}

io::h5::CellBox Heat::box() const {
    io::h5::CellBox b;
    const lbm::Grid& g = th_.grid();
    const std::array<int, 3> n{g.nx, g.ny, g.nz};
    for (std::size_t a = 0; a < 3; ++a) b.lattice[a] = global_[a], b.lo[a] = lo_[a], b.n[a] = n[a];
    b.per_cell = lbm::d3q7::Q;
    return b;
}

void Heat::save(io::h5::Location& g) const {
    // The first block (rank 0's) describes the lattice and the activations (every rank's alike).
    if (!g.has("shape")) {
        const std::int64_t shape[4] = {global_[0], global_[1], global_[2], lbm::d3q7::Q};
        g.write("shape", std::span<const std::int64_t>(shape, 4));
        const std::int64_t steps = th_.steps_taken();
        g.write("steps_taken", std::span<const std::int64_t>(&steps, 1));
        g.write("reference_temperature", std::span<const double>(&reference_, 1));
        std::vector<std::int64_t> ids;
        std::vector<double> tx;
        for (const auto& a : activations_)
            ids.push_back(a.id), tx.insert(tx.end(), {a.time, a.x.x(), a.x.y(), a.x.z()});
        g.write("activation_id", std::span<const std::int64_t>(ids));
        g.write("activation_time_xyz", std::span<const double>(tx));
    }
    const auto mine = block_cells();
    g.write_box("cell_populations", box(), std::span<const double>(mine));
}

void Heat::load(const io::h5::Location& g) {
    const auto shape = g.read<std::int64_t>("shape");
    if (shape.size() != 4 || shape[0] != global_[0] || shape[1] != global_[1] ||
        shape[2] != global_[2] || shape[3] != lbm::d3q7::Q)
        throw InputError(
            "--restart: the checkpoint's thermal lattice does not match this case's lattice");
    // The populations carry T − reference_ (checkpoints before 2026-12-24 carry T itself).
    const double ref =
        g.has("reference_temperature") ? g.read<double>("reference_temperature").at(0) : 0.0;
    if (ref != reference_)
        throw InputError(
            fmt::format("--restart: the checkpoint's thermal lattice carries T − {:g} K, this "
                        "case's T − {:g} K "
                        "(thermal.initial_temperature); restart with the checkpoint's own case",
                        ref, reference_));
    // The parity first: it says where each cell's populations go (Thermal::slot()).
    th_.set_steps_taken(g.read<std::int64_t>("steps_taken").at(0));
    auto raw = th_.raw_populations();
    if (g.has("cell_populations")) {
        // Only this block's slabs (any rank count wrote the file).
        const auto mine = g.read_box<double>("cell_populations", box());
        constexpr int Q = lbm::d3q7::Q;
        const lbm::Grid& gr = th_.grid();
        std::size_t l = 0;
        for (int z = 0; z < gr.nz; ++z)
            for (int y = 0; y < gr.ny; ++y)
                for (int x = 0; x < gr.nx; ++x, ++l)
                    for (int q = 0; q < Q; ++q)
                        raw[std::size_t(th_.slot(q, gr.index(x, y, z)))] =
                            mine[l * Q + std::size_t(q)];
    } else {
        // Checkpoints before the per-cell form hold the padded array of one lattice.
        const auto pops = g.read<double>("populations");
        if (decomposed_ || pops.size() != raw.size())
            throw InputError(fmt::format(
                "--restart: the checkpoint's thermal lattice holds {} values in the padded layout "
                "of one rank, this case's {}{}",
                pops.size(), raw.size(), decomposed_ ? " (restart it on one rank)" : ""));
        std::copy(pops.begin(), pops.end(), raw.begin());
    }
    const auto ids = g.read<std::int64_t>("activation_id");
    const auto tx = g.read<double>("activation_time_xyz");
    if (tx.size() != 4 * ids.size())
        throw InputError("--restart: the checkpoint's thermal activation record is inconsistent");
    activations_.clear(), activated_ids_.clear();
    for (std::size_t k = 0; k < ids.size(); ++k) {
        activations_.push_back(
            {ids[k], tx[4 * k], Vec3(tx[4 * k + 1], tx[4 * k + 2], tx[4 * k + 3])});
        activated_ids_.insert(ids[k]);
    }
}

nlohmann::json Heat::summary() const {
    nlohmann::json j;
    j["diffusivity_m2_s"] = p_.diffusivity, j["tau"] = p_.tau, j["magic"] = p_.magic;
    j["grid_peclet"] = p_.grid_peclet, j["prandtl"] = p_.prandtl;
    // The ranks' parts in rank order (one rank: its own).
    const double n = double(std::max<std::int64_t>(parallel::sum(th_.fluid_cells()), 1));
    j["mean_fluid_temperature_K"] = reference_ + parallel::sum(th_.total_heat()) / n;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const auto flags = th_.flags();
    for (int z = 0; z < nz_; ++z)
        for (int y = 0; y < ny_; ++y)
            for (int x = 0; x < nx_; ++x)
                if (flags[std::size_t(x) +
                          std::size_t(nx_) * (std::size_t(y) + std::size_t(ny_) * z)] ==
                    lbm::kFluid) {
                    const double T = reference_ + th_.temperature(x, y, z);
                    lo = std::min(lo, T), hi = std::max(hi, T);
                }
    const auto ranks = parallel::all_gather(std::vector<double>{lo, hi});
    for (std::size_t r = 0; r < ranks.size(); r += 2)
        lo = std::min(lo, ranks[r]), hi = std::max(hi, ranks[r + 1]);
    if (hi >= lo) j["min_fluid_temperature_K"] = lo, j["max_fluid_temperature_K"] = hi;
    long long heated = heated_;
    double min_tau = heated_ > 0 ? min_tau_ : std::numeric_limits<double>::infinity(),
           max_T = heated_ > 0 ? max_grain_T_ : -std::numeric_limits<double>::infinity();
    if (grain_ranks_)  // divided grains: each rank heated its own
        heated = (long long)parallel::sum(std::int64_t(heated)), min_tau = parallel::min(min_tau),
        max_T = parallel::max(max_T);
    if (heated > 0) j["grains"] = {{"min_heating_time_s", min_tau}, {"max_temperature_K", max_T}};
    j["activated"] = activations_.size();
    // parallel/digest.hpp: every cell's populations, equal across rank counts when they are
    j["populations_digest"] = fmt::format(
        "{:016x}", parallel::sum_wrapping(parallel::populations_digest(th_, block_, global_)));
    if (halo_) {
        const double ranks = double(parallel::size());
        j["halo"] = {{"bytes_per_step", parallel::sum(double(halo_->bytes_sent_per_step()))},
                     {"seconds_per_step", parallel::sum(halo_->seconds()) / ranks /
                                              double(std::max<long long>(halo_->exchanges(), 1))}};
    }
    return j;
}

std::string Heat::health() const {
    auto h = th_.check_health();
    if (decomposed_) {  // the lowest rank's bad cell, in the whole lattice's cells
        const auto all = parallel::all_gather(
            std::vector<double>{h.ok ? 0.0 : 1.0, double(lo_[0] + h.cell[0]),
                                double(lo_[1] + h.cell[1]), double(lo_[2] + h.cell[2])});
        h.ok = true;
        for (std::size_t r = 0; r < all.size() && h.ok; r += 4)
            if (all[r] != 0)
                h.ok = false, h.cell = {int(all[r + 1]), int(all[r + 2]), int(all[r + 3])};
    }
    if (h.ok) return "";
    return fmt::format("temperature non-finite at cell ({}, {}, {})", h.cell[0], h.cell[1],
                       h.cell[2]);
}

}  // namespace bridgelb::coupling
