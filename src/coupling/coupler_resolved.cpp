// The resolved coupler: every grain a sphere on the lattice, coupled by the immersed boundary
// (ibm::ResolvedCoupling: multi-direct forcing, Breugem 2012; loads from the marker forces
// and the enclosed-fluid momentum). The one place of the resolved mode that converts between
// the DEM's SI and the lattice: positions x_lat = (x − origin)/dx − ½ (cell centres at integer
// coordinates), velocities u dt/dx, forces F ρ dx⁴/dt², torques T ρ dx⁵/dt². The grains'
// loads of the mode live here too: buoyancy and virtual mass (grain_loads) and the lubrication
// of the gaps below the lattice's resolution, per DEM substep (ibm/lubrication_loads.hpp).
//
// On MPI ranks the lattice is decomposed (every rank holds every grain, as the loop's DEM is
// replicated): the forcing and the enclosed momentum work on the rank's block in the global
// lattice's coordinates, their per-marker and per-grain sums completed exactly over the ranks
// (ibm::BlockFrame), so every rank gets one rank's loads bit for bit; the halo is exchanged once
// more before the forcing, whose predictor reads the neighbours' populations across the cuts.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/decomposed_fluid.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/dem/follow_ids.hpp"
#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/hydrodynamic_radius.hpp"
#include "bridgelb/ibm/lubrication_loads.hpp"
#include "bridgelb/ibm/motion.hpp"
#include "bridgelb/ibm/split_virtual_mass.hpp"
#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/parallel/halo.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/rheology/mapping.hpp"

namespace bridgelb::coupling {
namespace {

class ResolvedCoupler final : public Coupler {
  public:
    explicit ResolvedCoupler(const CouplerInput& in)
        : s_(in.setup),
          conv_(in.conv),
          fs_(make_fluid(in.c, in.setup, in.conv,
                         {parallel::size(), parallel::rank(), in.ranks_grid})),
          cp_(forcing_params(in.c)) {
        auto& fl = *fs_.fluid;
        mud_ = mud_on_lattice(s_, conv_);
        local_ = mud_ && !std::holds_alternative<rheology::Newtonian>(s_.mud->law);
        if (local_) fl.reset_local_viscosity(conv_.lattice_viscosity());
        internal_ = in.c.flag("coupling.internal_momentum");
        // The enclosed-fluid sums read the kernel's j + F/2 (3 values a cell, 24 B a cell more
        // written by each step) instead of gathering 18 populations a cell.
        if (internal_) fl.enable_momentum_field();
        if (decomposed()) decompose();
        mass0_ = parallel::sum(fl.total_mass());
        rho_f_ = in.c.real("fluid.density");
        gravity_ = in.dem.params().gravity;
        cv_ = in.c.real("coupling.virtual_mass");
        dem_ = &in.dem, d_max_ = in.d_max;
        if (in.c.flag("coupling.lubrication")) setup_lubrication(in);
    }

    std::string mode() const override { return "resolved"; }
    bool resolves_grains() const override { return true; }

    // Divided grains: a rank holds every grain whose markers' stencils, enclosed cells or
    // lubrication gaps reach its cells or its own grains. Markers lie inside the surface and
    // their stencils within 1.5√3 dx of a marker, so 3 dx beyond the radius; a gap force acts up
    // to the lubrication range beyond the two radii (set on the exchange, divide_grains).
    double grain_reach() const override { return 0.5 * d_max_ + 3 * conv_.dx(); }

    void divide_grains(parallel::DemExchange& exchange) override {
        exchange.set_reach_beyond_radius(3 * conv_.dx(), lub_ ? lub_->settings().range : 0.0);
        // The forcing's and the enclosed momenta's sums over the ranks holding each grain.
        parallel::DemExchange* ex = &exchange;
        const dem::System* dem = dem_;
        ibm::BlockFrame f = cp_.forcing().frame();
        f.sum_bodies = [ex, dem](std::span<double> v, std::span<const std::int64_t> offsets) {
            ex->sum_over_holders(*dem, v, offsets);
        };
        cp_.set_frame(std::move(f));
        grain_ranks_ = ex;
    }

    void grains_changed(const dem::System& dem) override {
        to_bodies(dem);
        cp_.initialise(*fs_.fluid, bodies_);
        enclosed_ids_ = dem.particles().id;
    }

    void before_fluid(const dem::System& dem) override {
        const ibm::ForcingTimings f0 = cp_.forcing().timings();
        {
            ScopedTimer t(timings_ ? &timings_->forcing : nullptr);
            if (halo_) halo_->exchange();  // the predictor's populations across the cuts
            to_bodies(dem);
            if (grain_ranks_) follow_enclosed(dem);
            cp_.before_fluid(*fs_.fluid, bodies_);
        }
        if (timings_) {  // the forcing times its own phases; the predictor is one of them
            const ibm::ForcingTimings& f1 = cp_.forcing().timings();
            timings_->predictor += f1.predict - f0.predict;
            timings_->forcing -= f1.predict - f0.predict;
            timings_->forcing_stencil += f1.stencil - f0.stencil;
            timings_->forcing_markers += f1.markers - f0.markers;
            timings_->forcing_sweeps += f1.sweeps - f0.sweeps;
        }
    }

    std::array<long long, 2> fluid_step() override {
        return step_mud(*fs_.fluid, mud_, local_);
    }

    void after_fluid(const dem::System& dem, std::span<Vec3> force,
                     std::span<Vec3> torque) override {
        ScopedTimer t(timings_ ? &timings_->enclosed : nullptr);
        const std::size_t n = bodies_.size();
        fl_force_.resize(n), fl_torque_.resize(n);
        cp_.after_fluid(*fs_.fluid, bodies_, fl_force_, fl_torque_, internal_);
        enclosed_ids_ = dem.particles().id;
        const double dx = conv_.dx(), dt = conv_.dt(), rho = conv_.density();
        const double fs = rho * dx * dx * dx * dx / (dt * dt), ts = fs * dx;
        for (std::size_t i = 0; i < n && i < force.size(); ++i) {
            force[i] = fs * Vec3(fl_force_[i][0], fl_force_[i][1], fl_force_[i][2]);
            torque[i] = ts * Vec3(fl_torque_[i][0], fl_torque_[i][1], fl_torque_[i][2]);
        }
    }

    // The lattice carries only the dynamic pressure, so each grain gets the buoyancy −ρ_f V g
    // explicitly. Virtual mass (Schwarz et al. 2015) on the fluid loads only
    // (ibm/split_virtual_mass.hpp): (m + C_V ρ_f V) δv = (F_h + F_b + m g) Δt + C_V ρ_f V δv_prev,
    // applied as the extra load C_V ρ_f V (δv_prev − δv)/Δt; contacts and lubrication act on
    // the grain's own mass inside the substeps, and the lagged δv_prev is the fluid part of the
    // last step's velocity change, never the contacts' share (feeding that back pumped the
    // grains' vibration on their contacts: quickstart seed 2, docs/study.md §1).
    void grain_loads(const dem::System& dem, std::span<const Vec3> fh, std::span<const Vec3> th,
                     VirtualMassMemory& memory, std::span<Vec3> fext,
                     std::span<Vec3> text) const override {
        const auto& P = dem.particles();
        const double dt = conv_.dt();
        const Vec3 g = gravity_;
        for (std::size_t i = 0; i < P.size(); ++i) {
            const double vol = 4.0 / 3.0 * M_PI * P.r[i] * P.r[i] * P.r[i];
            Vec3 f = fh[i], t = th[i];
            f -= rho_f_ * vol * g;
            // C_V < 0: the per-grain default of ibm/motion.hpp (stable for ρ_p/ρ_f 0.3 … 10).
            const double cvi = cv_ < 0 ? ibm::auto_virtual_mass(P.m[i] / (vol * rho_f_)) : cv_;
            if (cvi > 0 && !P.fixed[i]) {
                // Eigen vectors are not zeroed by default: a new grain starts with no history.
                auto& mem = memory.try_emplace(P.id[i], Vec3::Zero(), Vec3::Zero()).first->second;
                const double m = P.m[i], ma = cvi * rho_f_ * vol;
                const double I = 1.0 / P.inv_i[i], ia = cvi * rho_f_ / (m / vol) * I;
                const auto lin = ibm::split_virtual_mass<Vec3>(f + m * g, mem.first, m, ma, dt);
                const auto rot = ibm::split_virtual_mass<Vec3>(t, mem.second, I, ia, dt);
                f += lin.extra_load, t += rot.extra_load;
                mem = {lin.dv, rot.dv};
            }
            fext[i] = f, text[i] = t;
        }
    }

    // Lubrication, once per DEM substep from that substep's gaps and approach speeds.
    bool has_substep_loads() const override { return lub_.has_value(); }
    void begin_substeps() override {
        if (lub_)
            lub_->invalidate();  // candidates built at each fluid step: a restart repeats them
    }
    void add_substep_loads(const dem::System& dem, std::span<Vec3> fext) override {
        if (!lub_) return;
        ScopedTimer t(timings_ ? &timings_->lubrication : nullptr);
        const auto& P = dem.particles();
        lub_->add({P.x, P.v, P.r, P.m}, walls_, gap_viscosity_, fext);
        lub_pair_substeps_ += (long long)lub_->active_pairs();
        lub_wall_substeps_ += (long long)lub_->active_walls();
    }

    // On ranks (collective): coupling/decomposed_fluid.hpp, and sums over the blocks.
    double outflow(int face) const override { return outflow_through(fs_, conv_, face); }
    lbm::Health check_health(double u_limit) const override { return health_of(fs_, u_limit); }
    const lbm::Fluid<double>& fluid() const override { return *fs_.fluid; }

    Vec3 fluid_velocity(const Vec3& x) const override {
        return fluid_velocities(std::span<const Vec3>(&x, 1))[0];
    }
    // On ranks (collective): the rank holding the cell gives it, the others zero (exact sum).
    std::vector<Vec3> fluid_velocities(std::span<const Vec3> x) const override {
        return velocities(x, true);
    }
    // Divided grains: this rank's share, which the ranks holding a grain complete (Heat).
    std::vector<Vec3> fluid_velocities_here(std::span<const Vec3> x) const override {
        return velocities(x, false);
    }
    std::vector<Vec3> velocities(std::span<const Vec3> x, bool exchange) const {
        const auto& fl = *fs_.fluid;
        return velocities_at(
            fs_, s_.origin, conv_.dx(), x,
            [&](const std::array<int, 3>& c) {
                const auto v = fl.velocity(c[0], c[1], c[2]);
                return Vec3(conv_.to_si_velocity(v[0]), conv_.to_si_velocity(v[1]),
                            conv_.to_si_velocity(v[2]));
            },
            exchange);
    }

    Vec3 fluid_momentum() const override {
        auto m = fs_.fluid->total_momentum();
        const double dx = conv_.dx(), sc = conv_.density() * dx * dx * dx * dx / conv_.dt();
        return Vec3(parallel::sum(sc * m[0]), parallel::sum(sc * m[1]), parallel::sum(sc * m[2]));
    }

    double mass_drift() const override {
        return parallel::sum(fs_.fluid->total_mass()) / mass0_ - 1.0;
    }
    std::int64_t fluid_cells() const override {
        return parallel::sum(std::int64_t(fs_.fluid->fluid_cells()));
    }

    // On ranks: the rank's block (the frame writer joins the pieces).
    void fill_frame(const dem::System& dem, io::ImageData& img) const override {
        const auto& fl = *fs_.fluid;
        const std::size_t n = std::size_t(fl.grid().interior_cells());
        append_flow_fields(fl, conv_, img.fields);
        io::ImageField phi{"solid fraction", 1, std::vector<double>(n)};
        std::vector<ibm::Body> bodies = bodies_of(dem);
        ibm::fill_solid_fraction(fl, std::span<const ibm::Body>(bodies), phi.values,
                                 cp_.forcing().frame());
        img.fields.push_back(std::move(phi));
        if (local_) append_rheology_fields(fl, conv_, img.fields);
        img.flags.resize(n);
        fl.fill_flags(img.flags);
    }

    const parallel::Decomposition* decomposition() const override {
        return decomposed() ? &fs_.decomposition : nullptr;
    }
    void fill_pressure(std::vector<double>& pressure,
                       std::vector<std::uint8_t>& flags) const override {
        fill_pressure_and_flags(*fs_.fluid, conv_, pressure, flags);
    }

    void summarise(nlohmann::json& j) const override {
        j["coupling"]["forcing_sweeps"] = cp_.forcing().params().sweeps;
        j["coupling"]["internal_momentum"] = internal_;
        j["coupling"]["markers"] = markers();
        if (mud_) {
            j["rheology"] = rheology::to_json(*s_.mud);
            j["rheology_lattice"] = rheology::to_json(*mud_);
        }
        summarise_lattice(j, fs_, halo_.get(), 2);  // the step's halo and the predictor's
        j["lubrication"] = {{"enabled", lub_.has_value()}};
        if (lub_)
            j["lubrication"].update(
                {{"cutoff_dx", lub_->settings().cutoff / conv_.dx()},
                 {"film_offset_dx", lub_->settings().film_offset / conv_.dx()},
                 {"wall_cutoff_dx", lub_->settings().wall_cutoff / conv_.dx()},
                 {"wall_film_offset_dx", lub_->settings().wall_film_offset / conv_.dx()},
                 {"wall_reference_radius_dx", lub_->settings().wall_reference_radius / conv_.dx()},
                 {"range_dx", lub_->settings().range / conv_.dx()},
                 {"hydrodynamic_offset_dx", lub_->settings().offset / conv_.dx()},
                 {"viscosity_range_pa_s", {mu_lo_, mu_hi_}},
                 {"pair_gap_substeps", gap_substeps(lub_pair_substeps_)},
                 {"wall_gap_substeps", gap_substeps(lub_wall_substeps_)}});
    }

    std::pair<double, Vec3> forcing_gain() const override {
        // (collective among a grain's holders: a diverged grain's message on its own rank
        // cannot ask the others; divided grains give no gain)
        if (grain_ranks_) return {0.0, Vec3::Zero()};
        const auto g = cp_.forcing().gain();
        if (g.body < 0 || std::size_t(g.body) >= bodies_.size()) return {g.value, Vec3::Zero()};
        const auto& x = bodies_[std::size_t(g.body)].x;
        return {g.value, s_.origin + conv_.dx() * (Vec3(x[0], x[1], x[2]) + Vec3::Constant(0.5))};
    }
    void set_timings(StepTimings* t) override { timings_ = t; }

  private:
    bool decomposed() const { return coupling::decomposed(fs_); }

    // On ranks: the populations' halo (as the fluid mode's, overlapped with the step) and the
    // frame that completes the immersed boundary's sums over the ranks.
    void decompose() {
        const auto& d = fs_.decomposition;
        halo_ = std::make_unique<parallel::HaloExchange<lbm::Fluid<double>>>(d, parallel::rank(),
                                                                             *fs_.fluid, true);
        ibm::BlockFrame f;
        f.lo = fs_.block.lo, f.global = d.global(), f.periodic = d.periodic();
        for (int k = 0; k < 3; ++k) f.cuts[std::size_t(k)] = d.cuts(k);
        f.sum = [](std::span<double> v) { parallel::sum_disjoint(v); };
        cp_.set_frame(std::move(f));
    }

    static ibm::ForcingParams forcing_params(const config::Case& c) {
        ibm::ForcingParams p;
        p.sweeps = int(c.integer("coupling.forcing_sweeps"));
        return p;
    }

    std::vector<ibm::Body> bodies_of(const dem::System& dem) const {
        const auto& P = dem.particles();
        const double dx = conv_.dx(), dt = conv_.dt();
        std::vector<ibm::Body> b(P.size());
        for (std::size_t i = 0; i < P.size(); ++i) {
            const Vec3 x = (P.x[i] - s_.origin) / dx - Vec3::Constant(0.5);
            const Vec3 v = P.v[i] * (dt / dx), w = P.w[i] * dt;
            b[i] = ibm::Body{
                {x.x(), x.y(), x.z()}, {v.x(), v.y(), v.z()}, {w.x(), w.y(), w.z()}, P.r[i] / dx};
        }
        return b;
    }

    void to_bodies(const dem::System& dem) {
        bodies_ = bodies_of(dem);
        bodies_ghost_.assign(dem.particles().ghost.begin(), dem.particles().ghost.end());
    }

    // The markers of every grain (divided grains: each owner's, summed; collective then).
    long long markers() const {
        if (!grain_ranks_) return (long long)cp_.forcing().markers();
        std::int64_t own = 0;  // (the bodies of the last forcing, and which were copies)
        const std::size_t n = std::min(bodies_.size(), bodies_ghost_.size());
        for (std::size_t b = 0; b < n && b + 1 <= cp_.forcing().bodies(); ++b)
            if (!bodies_ghost_[b]) own += std::int64_t(cp_.forcing().body_markers(b));
        return (long long)parallel::sum(own);
    }
    // Divided grains: each rank's gaps, summed (a pair across a cut counts on both its ranks).
    long long gap_substeps(long long mine) const {
        return grain_ranks_ ? (long long)parallel::sum(std::int64_t(mine)) : mine;
    }

    // Divided grains: the DEM's list builds move grains between the ranks and lay the copies
    // out anew, so the enclosed momenta of the last step follow each grain by its id; every
    // rank holding a grain computes the same (the sums are completed among them), and a copy
    // new here takes its owner's.
    // The enclosed momenta of the last step (laid out as enclosed_ids_) for the grains `ids`,
    // linear then angular, 6 a grain; zero for a grain new here.
    std::vector<double> enclosed_by_id(std::span<const std::int64_t> ids) const {
        const auto& L = cp_.enclosed_momentum();
        const auto& A = cp_.enclosed_angular_momentum();
        std::vector<double> flat(6 * ids.size(), 0.0);
        if (L.size() != enclosed_ids_.size() || A.size() != L.size()) return flat;
        const auto place = dem::places_by_id(enclosed_ids_, ids);
        for (std::size_t i = 0; i < ids.size(); ++i)
            if (place[i] >= 0)
                for (std::size_t a = 0; a < 3; ++a)
                    flat[6 * i + a] = L[std::size_t(place[i])][a],
                                 flat[6 * i + 3 + a] = A[std::size_t(place[i])][a];
        return flat;
    }

    void follow_enclosed(const dem::System& dem) {
        const auto& ids = dem.particles().id;
        // (collective: every rank copies when any rank's grains moved)
        if (!grain_ranks_->any(ids != enclosed_ids_)) return;
        const std::size_t n = ids.size();
        std::vector<double> flat = enclosed_by_id(ids);
        grain_ranks_->copy_to_ghosts(dem, flat, 6);
        std::vector<ibm::V3> lin(n), ang(n);
        for (std::size_t i = 0; i < n; ++i)
            lin[i] = {flat[6 * i], flat[6 * i + 1], flat[6 * i + 2]},
            ang[i] = {flat[6 * i + 3], flat[6 * i + 4], flat[6 * i + 5]};
        cp_.restore_enclosed(std::move(lin), std::move(ang));
        enclosed_ids_ = ids;
    }

    void setup_lubrication(const CouplerInput& in) {
        const auto& conv = conv_;
        const auto& c = in.c;
        // (ε, h_c) of the calibration at the reference τ, unless the case sets them (≥ 0).
        const ibm::LubricationParams cal = ibm::lubrication_calibration(conv.tau());
        const double hc = c.real("coupling.lubrication_cutoff");
        const double eps = c.real("coupling.lubrication_film_offset");
        ibm::LubricationSettings ls;
        ls.cutoff = (hc < 0 ? cal.cutoff : hc) * conv.dx();
        ls.film_offset = (eps < 0 ? cal.film_offset : eps) * conv.dx();
        // The wall gaps' own (ε_w, h_c,w) (validation lubrication-wall); the keys set both.
        const ibm::LubricationParams cal_w = ibm::lubrication_wall_calibration(conv.tau());
        ls.wall_cutoff = (hc < 0 ? cal_w.cutoff : hc) * conv.dx();
        ls.wall_film_offset = (eps < 0 ? cal_w.film_offset : eps) * conv.dx();
        ls.wall_reference_radius = eps < 0 ? ibm::kLubricationWallReferenceRadius * conv.dx() : 0.0;
        ls.range = std::max({cal.range * conv.dx(), ls.cutoff, ls.wall_cutoff});
        ls.offset = ibm::hydrodynamic_offset(conv.tau()) * conv.dx();
        ls.dt = conv.dt() / in.substeps;
        // Skin of one cell: a grain moving further in a fluid step stops the run (the loop).
        lub_.emplace(ls, conv.dx());
        // The viscosity of a gap: the mud's law at the film's shear rate, within the viscosity
        // range the lattice applies (its clamp: a Bingham or power-law film at rest would
        // otherwise be infinitely stiff); a Newtonian fluid's own.
        const double mu_ref =
            conv.density() * conv.to_si_kinematic_viscosity(conv.lattice_viscosity());
        mu_lo_ = mu_hi_ = mu_ref;
        if (mud_) {
            mu_lo_ = conv.density() * conv.to_si_kinematic_viscosity(mud_->nu_min);
            mu_hi_ = conv.density() * conv.to_si_kinematic_viscosity(mud_->nu_max);
        }
        const double lo = mu_lo_, hi = mu_hi_;
        const auto* mud = s_.mud ? &*s_.mud : nullptr;
        gap_viscosity_ = [mud, lo, hi, mu_ref](const Vec3&, double shear) {
            if (!mud || lo == hi) return mu_ref;
            return std::clamp(rheology::eta(mud->law, shear), lo, hi);
        };
        walls_ = in.walls ? ibm::PointField(in.walls)
                          : ibm::PointField([](const Vec3&) { return -1e300; });
    }

  public:
    // Checkpoints: the fluid (with the IB force field it last stepped with), the enclosed-fluid
    // momenta of the previous step (the internal-momentum term differences them), mass0.
    bool can_checkpoint() const override { return true; }
    // The enclosed momenta of the grains the file holds, in its order: every rank's alike with
    // replicated grains; divided grains' are the owners', gathered in id order (the order of
    // the gathered grains; collective). A restart takes the whole system on every rank before
    // dividing it, and follow_enclosed then carries each grain's by its id.
    std::function<void(io::h5::Location&)> state_for_checkpoint() const override {
        auto lin = std::make_shared<std::vector<double>>(),
             ang = std::make_shared<std::vector<double>>();
        const auto& L = cp_.enclosed_momentum();
        const auto& A = cp_.enclosed_angular_momentum();
        if (grain_ranks_) {
            // The momenta are laid out as the grains of the last step (enclosed_ids_); a list
            // build since may have moved grains: each owned grain's by its id.
            const std::vector<double> mine = enclosed_by_id(dem_->particles().id);
            const auto all = parallel::gather_by_id(*dem_, mine, 6);
            for (std::size_t k = 0; k + 6 <= all.size(); k += 6) {
                lin->insert(lin->end(), all.begin() + std::ptrdiff_t(k),
                            all.begin() + std::ptrdiff_t(k + 3));
                ang->insert(ang->end(), all.begin() + std::ptrdiff_t(k + 3),
                            all.begin() + std::ptrdiff_t(k + 6));
            }
        } else {
            for (const auto& v : L) lin->insert(lin->end(), v.begin(), v.end());
            for (const auto& v : A) ang->insert(ang->end(), v.begin(), v.end());
        }
        return [this, lin, ang](io::h5::Location& g) {
            g.write("enclosed_momentum", std::span<const double>(*lin));
            g.write("enclosed_angular_momentum", std::span<const double>(*ang));
            g.write("mass0", std::span<const double>(&mass0_, 1));
        };
    }
    void save_block(io::h5::Location& g) const override { save_fluid_block(fs_, g); }
    void load_state(const io::h5::Location& g) override {
        if (decomposed())
            io::load_fluid(g.group("fluid"), *fs_.fluid, fs_.decomposition.global(), fs_.block.lo);
        else
            io::load_fluid(g.group("fluid"), *fs_.fluid);
        // Each step the forcing clears the cells it wrote the step before, then writes anew; a
        // restarted forcing has no list of those cells, so the field it starts from must be the
        // cleared one (it is the IB force alone: nothing else writes it).
        if (fs_.fluid->has_force_field()) std::ranges::fill(fs_.fluid->force_field(), 0.0);
        auto unflat = [](const std::vector<double>& v) {
            std::vector<ibm::V3> out(v.size() / 3);
            for (std::size_t i = 0; i < out.size(); ++i)
                out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
            return out;
        };
        auto lin = unflat(g.read<double>("enclosed_momentum")),
             ang = unflat(g.read<double>("enclosed_angular_momentum"));
        if (lin.size() != bodies_.size() || ang.size() != bodies_.size())
            throw InputError(fmt::format(
                "{}: the coupling state holds {} grains, the DEM state {}: the file is damaged",
                g.file_name(), lin.size(), bodies_.size()));
        cp_.restore_enclosed(std::move(lin), std::move(ang));
        mass0_ = g.read<double>("mass0").at(0);
    }

  private:
    const LatticeSetup& s_;
    const units::Converter& conv_;
    FluidSetup fs_;
    std::unique_ptr<parallel::HaloExchange<lbm::Fluid<double>>> halo_;
    std::optional<rheology::LatticeMap> mud_;
    bool local_ = false, internal_ = true;
    ibm::ResolvedCoupling cp_;
    std::vector<ibm::Body> bodies_;
    std::vector<std::uint8_t> bodies_ghost_;  // which of them were copies (divided grains)
    std::vector<ibm::V3> fl_force_, fl_torque_;
    double mass0_ = 1;
    double rho_f_ = 0, cv_ = 0;
    Vec3 gravity_ = Vec3::Zero();
    std::optional<ibm::LubricationLoads> lub_;
    ibm::GapViscosity gap_viscosity_;
    ibm::PointField walls_;
    double mu_lo_ = 0, mu_hi_ = 0;
    // Gaps that carried a force, summed over substeps (this run segment: not checkpointed).
    long long lub_pair_substeps_ = 0, lub_wall_substeps_ = 0;
    StepTimings* timings_ = nullptr;
    // Divided grains (divide_grains): the dem the loop passes, the exchange that lays it out,
    // and the grains of the enclosed momenta kept from the last step.
    const dem::System* dem_ = nullptr;
    parallel::DemExchange* grain_ranks_ = nullptr;
    std::vector<std::int64_t> enclosed_ids_;
    double d_max_ = 0;
};

// The resolution limit: below ~6 cells per diameter the regularised delta function smears
// the boundary over a large part of the grain and the drag is off by tens of percent.
void check_resolved(const CouplerInput& in) {
    // The unresolved mode's options that have no meaning here.
    if (in.c.flag("coupling.periodic_grains"))
        in.c.fail("coupling.periodic_grains",
                  "the resolved mode's immersed boundary does not wrap its forcing across a "
                  "periodic face, so a grain "
                  "cannot cross one: set coupling.periodic_grains = false (the periodic faces are "
                  "then DEM walls) or "
                  "use simulation.mode = \"unresolved\"");
    if (in.c.str("coupling.hydrostatic") != "fluid")
        in.c.fail("coupling.hydrostatic",
                  "the resolved mode resolves the grains in the fluid, whose buoyancy is the "
                  "fluid's own weight: "
                  "coupling.hydrostatic = \"mixture\" applies to the unresolved mode only; remove "
                  "the key");
    if (in.c.vec3("coupling.pressure_gradient") != Vec3::Zero())
        in.c.fail(
            "coupling.pressure_gradient",
            "the resolved mode resolves the pressure around each grain, so a mean gradient is a "
            "body force on the "
            "fluid: use fluid.body_force (N/m³, the negative of the gradient) and remove this key");
    const double need = in.c.real("coupling.min_cells_per_diameter");
    const double dx = in.conv.dx();
    if (in.d_min > 0 && in.d_min < need * dx * (1 - 1e-9))
        in.c.fail("lattice.dx", fmt::format("the smallest grain, d = {:.4g} mm, spans only {:.2f} "
                                            "cells at dx = {:.4g} mm; the resolved "
                                            "mode needs ≥ {:g} cells per diameter "
                                            "(coupling.min_cells_per_diameter): set lattice.dx ≤ "
                                            "{:.4g} mm, drop the small grains from the size "
                                            "distribution, or use simulation.mode = "
                                            "\"unresolved\"",
                                            in.d_min * 1e3, in.d_min / dx, dx * 1e3, need,
                                            in.d_min / need * 1e3));
}

std::unique_ptr<Coupler> make_resolved(const CouplerInput& in) {
    return std::make_unique<ResolvedCoupler>(in);
}

}  // namespace

BRIDGELB_COUPLER("resolved", make_resolved, check_resolved);

}  // namespace bridgelb::coupling
