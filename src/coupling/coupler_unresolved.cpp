#include "bridgelb/coupling/coupler_unresolved.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <unordered_map>

#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/decomposed_fluid.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/dem/follow_ids.hpp"
#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/field_halo.hpp"
#include "bridgelb/parallel/halo.hpp"
#include "bridgelb/rheology/lattice.hpp"
#include "bridgelb/rheology/mapping.hpp"
#include "bridgelb/unresolved/coupling.hpp"
#include "bridgelb/unresolved/options.hpp"

namespace bridgelb::coupling {
namespace {

class UnresolvedCoupler final : public Coupler {
  public:
    explicit UnresolvedCoupler(const CouplerInput& in)
        : conv_(in.conv),
          origin_(in.setup.origin),
          opt_(unresolved::read_options(in.c, in.conv.dx(), in.d_max)),
          fs_(make_fluid(in.c, in.setup, in.conv,
                         {parallel::size(), parallel::rank(), in.ranks_grid})),
          cpl_(opt_.coupling),
          walls_(in.walls) {
        dem_ = &in.dem;
        // The case's fluid as every mode builds it (faces, Bouzidi walls, collision), with the
        // volume-averaged formulation of Guo & Zhao (2002) switched on.
        auto& fl = *fs_.fluid;
        fl.enable_porous();
        mud_ = mud_on_lattice(in.setup, conv_);
        local_ = mud_ && !std::holds_alternative<rheology::Newtonian>(in.setup.mud->law);
        if (local_) fl.reset_local_viscosity(conv_.lattice_viscosity());
        if (decomposed()) decompose();
        // ∇P̄ = ρ g + the imposed coupling.pressure_gradient: the fluid gets −∇P̄ + ρ_f ε g (+ the
        // case's driving body force), with ρ the fluid's density or, coupling.hydrostatic =
        // "mixture", the mixture's (set_gradient)
        gravity_ = in.dem.params().gravity;
        mixture_ = in.c.str("coupling.hydrostatic") == "mixture";
        imposed_ = in.c.vec3("coupling.pressure_gradient");
        body0_ = fl.body_force();
        for (int a = 0; a < 3; ++a) grav_[a] = conv_.to_lattice_acceleration(gravity_[a]);
        // Not initialised again: make_fluid left the mud at rest with no force, which is what the
        // first step sees once the coupling adds ρ_f ε g to the −∇P̄ above (they cancel at ε = 1).
        set_gradient(conv_.density());
        mass0_ = parallel::sum(fl.total_mass());
    }

    std::string mode() const override { return "unresolved"; }

    double grain_reach() const override {
        // The kernel's cells lie within half its width of the grain's centre along each axis,
        // so their centres within h√3 of it.
        return 0.5 * opt_.coupling.kernel_width * std::sqrt(3.0) * conv_.dx();
    }

    void divide_grains(parallel::DemExchange& exchange) override {
        // Per-grain sums complete between the ranks holding the grain (unresolved/coupling.hpp).
        parallel::DemExchange* ex = &exchange;
        const dem::System* dem = dem_;
        place_.to_owners = [this, ex, dem](std::span<double> v, int stride) {
            ScopedTimer t(&exchange_s_);
            exchange_bytes_ += 8.0 * double(v.size());
            ex->sum_to_owners(*dem, v, stride);
        };
        place_.to_ghosts = [this, ex, dem](std::span<double> v, int stride) {
            ScopedTimer t(&exchange_s_);
            exchange_bytes_ += 8.0 * double(v.size());
            ex->copy_to_ghosts(*dem, v, stride);
        };
        cpl_.set_block(place_);
        divided_ = true;
    }

    void grains_changed(const dem::System& dem) override {
        have_prev_ = false;  // indices moved: no history for the contact-force estimate
        load_grains(dem);
        if (mixture_) {
            // ρ_mix = ρ_f + Σ (m_i − ρ_f V_i) / V over the fluid volume: the box as a whole does
            // not accelerate (a periodic suspension; validation terminal-unresolved)
            const auto& P = dem.particles();
            const double dx = conv_.dx(), rho_f = conv_.density();
            double excess = 0;
            for (std::size_t i = 0; i < P.size(); ++i)
                if (!P.ghost[i])  // divided grains: each rank's own, summed over the ranks
                    excess += P.m[i] - rho_f * 4.0 / 3.0 * M_PI * P.r[i] * P.r[i] * P.r[i];
            if (divided_) excess = parallel::sum(excess);
            set_gradient(rho_f + excess / (double(fluid_cells()) * dx * dx * dx));
        }
    }

    void before_fluid(const dem::System& dem) override {
        load_grains(dem);
        vprev_ = dem.particles().v;
        prev_id_ = dem.particles().id;
        // Divided grains: a copy keeps its owner's velocity and (after_fluid) load of this step,
        // so that the rank a grain moves to at the next list build carries on its estimate of
        // the other forces (load_grains) as its last owner would. (A copy's own velocity lags
        // its owner's by the last half-kick of the DEM step.)
        if (divided_) copy_to_ghosts(vprev_);
        const std::span<const std::uint8_t> ghost =
            divided_ ? std::span<const std::uint8_t>(dem.particles().ghost)
                     : std::span<const std::uint8_t>();
        unresolved::GrainsView gv{xl_, vl_, dl_, ml_, fixed_, other_, gap_, ghost};
        cpl_.before_fluid(*fs_.fluid, gv, gradp_, grav_);  // ρ_lat = 1: ρ_f ε g = ε g_lat
    }

    std::array<long long, 2> fluid_step() override {
        ++steps_;
        const auto clamp = step_mud(*fs_.fluid, mud_, local_);
        clamped_total_[0] += clamp[0], clamped_total_[1] += clamp[1];
        return clamp;
    }

    void after_fluid(const dem::System& dem, std::span<Vec3> force,
                     std::span<Vec3> torque) override {
        const std::size_t n = dem.particles().size();
        flat_.resize(n);
        cpl_.after_fluid(*fs_.fluid, flat_);
        fprev_.resize(n);
        for (std::size_t i = 0; i < n && i < force.size(); ++i) {
            for (int a = 0; a < 3; ++a) force[i][a] = conv_.to_si_force(flat_[i][a]);
            fprev_[i] = force[i];
            if (i < torque.size()) torque[i] = Vec3::Zero();  // drag laws give no torque
        }
        if (divided_) copy_to_ghosts(fprev_);  // (the DEM does not integrate the copies)
        have_prev_ = vprev_.size() == n;
    }

    // grain_loads: the base class's, the hydrodynamic loads as they are. They hold the
    // buoyancy (−V_p ∇P̄ with ∇P̄ = ρ_f g, in the pressure-gradient force), and no virtual mass
    // is added: Eq. 7 of the study keeps drag, pressure gradient and viscous force, and the
    // implicit drag already keeps light grains stable; the resolved mode's explicit
    // virtual-mass update fed back through the contact-force estimate of load_grains and made
    // light SMP grains diverge (docs/theory/unresolved.md). No substep loads: the drag law
    // holds no gaps (coupling.lubrication does not apply).

    // On ranks (collective): coupling/decomposed_fluid.hpp.
    double outflow(int face) const override { return outflow_through(fs_, conv_, face); }
    lbm::Health check_health(double u_limit) const override { return health_of(fs_, u_limit); }
    const lbm::Fluid<double>& fluid() const override { return *fs_.fluid; }

    // On ranks (collective): the rank holding the cell gives it, the others zero (exact sum).
    Vec3 fluid_velocity(const Vec3& x) const override {
        return fluid_velocities(std::span<const Vec3>(&x, 1))[0];
    }

    std::vector<Vec3> fluid_velocities(std::span<const Vec3> x) const override {
        return velocities(x, true);
    }
    std::vector<Vec3> fluid_velocities_here(std::span<const Vec3> x) const override {
        return velocities(x, false);
    }
    std::vector<Vec3> velocities(std::span<const Vec3> x, bool exchange) const {
        const auto& fl = *fs_.fluid;
        return velocities_at(
            fs_, origin_, conv_.dx(), x,
            [&](const std::array<int, 3>& c) {
                const auto l = fl.grid().linear(c[0], c[1], c[2]);
                const double e = fl.void_fraction()[l];  // interstitial velocity u = U/ε
                const auto U = fl.porous_velocity();
                return Vec3(conv_.to_si_velocity(U[3 * l] / e),
                            conv_.to_si_velocity(U[3 * l + 1] / e),
                            conv_.to_si_velocity(U[3 * l + 2] / e));
            },
            exchange);
    }

    Vec3 fluid_momentum() const override {
        const auto m = fs_.fluid->population_momentum();
        const double dx = conv_.dx(), s = conv_.density() * dx * dx * dx * dx / conv_.dt();
        return Vec3(parallel::sum(m[0] * s), parallel::sum(m[1] * s), parallel::sum(m[2] * s));
    }

    double mass_drift() const override {
        return parallel::sum(fs_.fluid->total_mass()) / mass0_ - 1.0;
    }
    std::int64_t fluid_cells() const override {
        return parallel::sum(std::int64_t(fs_.fluid->fluid_cells()));
    }

    void fill_frame(const dem::System& dem, io::ImageData& img) const override {
        (void)dem;
        const auto& fl = *fs_.fluid;
        const std::size_t C = std::size_t(fl.grid().interior_cells());
        const std::size_t first = img.fields.size();
        append_flow_fields(fl, conv_, img.fields);
        img.fields[first].name = "superficial velocity [m/s]";  // U = ε u in this mode
        io::ImageField eps{"void fraction [1]", 1, std::vector<double>(C)};
        const auto E = fl.void_fraction();
        const auto flags = fl.flags();
        for (std::size_t l = 0; l < C; ++l) eps.values[l] = flags[l] == lbm::kFluid ? E[l] : 0.0;
        img.fields.push_back(std::move(eps));
        if (local_) append_rheology_fields(fl, conv_, img.fields);
        img.flags.resize(C);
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
        const auto& o = cpl_.options();
        j["unresolved"] = {
            {"drag", unresolved::drag_law_name(o.law)},
            {"kernel_width_m", o.kernel_width * conv_.dx()},
            {"kernel_width_cells", o.kernel_width},
            {"void_fraction_clamp", {o.eps_min, o.eps_max}},
            {"pressure_force", o.pressure_force},
            {"viscous_force", o.viscous_force},
            {"wall_correction",
             {{"enabled", o.wall.enabled},
              {"amplitude", o.wall.amplitude},
              {"range_d", o.wall.range}}},
            {"viscosity_clamped_cells_low", parallel::sum(std::int64_t(clamped_total_[0]))},
            {"viscosity_clamped_cells_high", parallel::sum(std::int64_t(clamped_total_[1]))},
            {"hydrostatic", mixture_ ? "mixture" : "fluid"}};
        j["lubrication"] = {{"enabled", false}};
        summarise_lattice(j, fs_, halo_.get());
        if (decomposed()) {
            const auto& d = fs_.decomposition;
            // the coupling's exchanges: the ghost planes of ρ and U, and the samples completed
            // at the kernel cells (the array every rank contributes to the sum)
            const double n = double(std::max<long long>(steps_, 1));
            j["coupling_exchange"] = {
                {"seconds_per_step", parallel::sum(exchange_s_) / d.ranks() / n},
                {"sample_bytes_per_step", exchange_bytes_ / n}};
        }
    }

    // Checkpoints: the fluid with its porous state (populations, ω, ε, K and the U of the last
    // step), the contact-force estimate's memory (v and F_h of the last step) and the counters.
    // The coupling itself keeps nothing from step to step (before_fluid rebuilds weights,
    // fields and drag); the void fraction is stored because the inlet velocity of injected
    // grains reads it between steps.
    bool can_checkpoint() const override { return true; }

    // The clamp counts summed over the ranks, so the group is the one a single rank writes.
    // The grains' memory is every rank's alike, or with divided grains each owner's, gathered
    // in id order (the order of the gathered grains).
    std::function<void(io::h5::Location&)> state_for_checkpoint() const override {
        const std::array<long long, 2> clamped{
            (long long)parallel::sum(std::int64_t(clamped_total_[0])),
            (long long)parallel::sum(std::int64_t(clamped_total_[1]))};
        auto memory = std::make_shared<GrainMemory>(
            divided_ ? gathered_memory() : GrainMemory{vprev_, fprev_, have_prev_});
        return [this, clamped, memory](io::h5::Location& g) { write_state(g, clamped, *memory); };
    }
    void save_block(io::h5::Location& g) const override { save_fluid_block(fs_, g); }

    void load_state(const io::h5::Location& g) override {
        if (decomposed())
            io::load_fluid(g.group("fluid"), *fs_.fluid, fs_.decomposition.global(), fs_.block.lo);
        else
            io::load_fluid(g.group("fluid"), *fs_.fluid);
        auto expect = [&](const char* what, std::size_t got, std::size_t want) {
            if (got != want)
                throw InputError(fmt::format(
                    "{}: the unresolved coupling's {} holds {} values where this case has {}: the "
                    "file is damaged or of another case",
                    g.file_name(), what, got, want));
        };
        const std::size_t n = xl_.size();  // grains_changed() loaded the restored grains
        auto v = unflatten(g.read<double>("velocity_last_step")),
             fp = unflatten(g.read<double>("force_last_step"));
        const auto hp = g.read<std::uint8_t>("have_last_step");
        expect("grain memory", hp.size(), 1);
        have_prev_ = hp[0] != 0;
        if (have_prev_)
            expect("grain velocities", v.size(), n), expect("grain forces", fp.size(), n);
        vprev_ = std::move(v), fprev_ = std::move(fp);
        // The memory's grains, should they be divided between the ranks next (load_grains
        // then finds each grain's by its id).
        prev_id_ = dem_->particles().id;
        mass0_ = g.read<double>("mass0").at(0);
        const auto cl = g.read<std::int64_t>("viscosity_clamped_cells");
        expect("clamp counters", cl.size(), 2);
        // The counts are the lattice's totals: rank 0 carries them on.
        const bool root = parallel::rank() == 0;
        clamped_total_ = {root ? cl[0] : 0, root ? cl[1] : 0};
    }

  private:
    bool decomposed() const { return coupling::decomposed(fs_); }

    // The contact-force estimate's memory (load_grains): each grain's velocity and load of the
    // last step, in the order of the grains the file holds.
    struct GrainMemory {
        std::vector<Vec3> v, f;
        bool valid = false;
    };

    // Divided grains (collective): the owners' memory of their grains, on rank 0 in id order.
    // A grain's copies hold its owner's (before_fluid, after_fluid), so the rank a grain moved
    // to since before_fluid has it; the memory is invalid when any owner lacks a grain's.
    GrainMemory gathered_memory() const {
        const auto& P = dem_->particles();
        bool valid =
            have_prev_ && vprev_.size() == prev_id_.size() && fprev_.size() == prev_id_.size();
        const auto place = valid ? dem::places_by_id(prev_id_, P.id) : std::vector<int>{};
        std::vector<double> mine(6 * P.size(), 0.0);  // v, F per grain (the owned ones taken)
        for (std::size_t i = 0; i < P.size() && valid; ++i) {
            if (P.ghost[i]) continue;
            if (place[i] < 0) {
                valid = false;
                break;
            }
            const std::size_t k = std::size_t(place[i]);
            for (int a = 0; a < 3; ++a)
                mine[6 * i + std::size_t(a)] = vprev_[k][a],
                             mine[6 * i + 3 + std::size_t(a)] = fprev_[k][a];
        }
        valid = parallel::min(valid ? 1.0 : 0.0) > 0;
        const auto all = parallel::gather_by_id(*dem_, mine, 6);
        GrainMemory m;
        if (parallel::rank() != 0 || !valid) return m;
        for (std::size_t k = 0; k + 6 <= all.size(); k += 6)
            m.v.emplace_back(all[k], all[k + 1], all[k + 2]),
                m.f.emplace_back(all[k + 3], all[k + 4], all[k + 5]);
        m.valid = true;
        return m;
    }

    void write_state(io::h5::Location& g, const std::array<long long, 2>& clamped,
                     const GrainMemory& memory) const {
        g.write("velocity_last_step", std::span<const double>(flatten(memory.v)));
        g.write("force_last_step", std::span<const double>(flatten(memory.f)));
        const std::uint8_t hp = memory.valid;
        g.write("have_last_step", std::span<const std::uint8_t>(&hp, 1));
        g.write("mass0", std::span<const double>(&mass0_, 1));
        const std::int64_t cl[2] = {clamped[0], clamped[1]};
        g.write("viscosity_clamped_cells", std::span<const std::int64_t>(cl, 2));
    }

    // On ranks: the populations' halo (as the fluid mode's, overlapped), the coupling's ghost
    // planes of ρ and U (parallel::FieldHalo) and its exact completion of the kernel samples.
    void decompose() {
        auto& fl = *fs_.fluid;
        const auto& d = fs_.decomposition;
        const int me = parallel::rank();
        halo_ = std::make_unique<parallel::HaloExchange<lbm::Fluid<double>>>(d, me, fl, true);
        field_halo_ = std::make_unique<parallel::FieldHalo>(d, me);
        unresolved::BlockPlace place;
        place.global = d.global(), place.lo = fs_.block.lo, place.periodic = d.periodic();
        place.rank = me;
        for (int a = 0; a < 3; ++a) place.cuts[std::size_t(a)] = d.cuts(a);
        const auto& g = d.global();
        place.global_flags.assign(std::size_t(g[0]) * g[1] * g[2], 0);
        const auto flags = fl.flags();
        const auto& b = fs_.block;
        std::size_t k = 0;
        for (int z = 0; z < b.n[2]; ++z)
            for (int y = 0; y < b.n[1]; ++y)
                for (int x = 0; x < b.n[0]; ++x, ++k)
                    place.global_flags[std::size_t(b.lo[0] + x) +
                                       std::size_t(g[0]) *
                                           (std::size_t(b.lo[1] + y) +
                                            std::size_t(g[1]) * std::size_t(b.lo[2] + z))] =
                        flags[k];
        parallel::or_each(place.global_flags);
        for (int f = 0; f < 6; ++f) place.halo[std::size_t(f)] = field_halo_->has(f);
        // timed: the summary's coupling_exchange (seconds and bytes per step)
        const parallel::FieldHalo* h = field_halo_.get();
        place.ghosts = [h, this](std::span<const double> v, int per_cell) {
            ScopedTimer t(&exchange_s_);
            return h->exchange(v, per_cell);
        };
        place.complete = [this](std::span<double> v) {
            ScopedTimer t(&exchange_s_);
            exchange_bytes_ += 8.0 * double(v.size());
            parallel::sum_disjoint(v);
        };
        place_ = place;
        cpl_.set_block(std::move(place));
    }

    // Divided grains: each copy's vector becomes its owner's.
    void copy_to_ghosts(std::vector<Vec3>& v) const {
        std::vector<double> flat = flatten(v);
        place_.to_ghosts(flat, 3);
        v = unflatten(flat);
    }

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

    // ∇P̄ = ρ g (lattice) and the fluid's body force −∇P̄ on top of the case's own.
    void set_gradient(double rho) {
        auto body = body0_;
        for (int a = 0; a < 3; ++a) {
            gradp_[a] = conv_.to_lattice_force_density(rho * gravity_[a] + imposed_[a]);
            body[a] -= gradp_[a];
        }
        fs_.fluid->set_body_force(body);
    }

    void load_grains(const dem::System& dem) {
        const auto& p = dem.particles();
        const std::size_t n = p.size();
        const std::size_t m = divided_ ? prev_id_.size() : n;  // divided: the last step's grains
        have_prev_ = have_prev_ && vprev_.size() == m && fprev_.size() == m;
        // Divided grains move between ranks at the DEM's list builds: the last step's velocity
        // and load follow a grain by its id (one that just arrived has none here).
        std::vector<int> prev_at;
        if (divided_ && have_prev_ && prev_id_ != p.id) prev_at = dem::places_by_id(prev_id_, p.id);
        const double dx = conv_.dx(), mscale = 1.0 / (conv_.density() * dx * dx * dx);
        const double fscale = conv_.to_si_force(1.0);
        xl_.resize(n), vl_.resize(n), other_.resize(n), dl_.resize(n), ml_.resize(n),
            fixed_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            xl_[i] = (p.x[i] - origin_) / dx;
            for (int a = 0; a < 3; ++a) vl_[i][a] = conv_.to_lattice_velocity(p.v[i][a]);
            dl_[i] = 2 * p.r[i] / dx;
            ml_[i] = p.m[i] * mscale;
            // gravity and contacts over the last fluid step (m Δv/Δt less the hydrodynamic load it
            // had): the known forces of the implicit drag's velocity prediction, so a grain resting
            // on a wall is not predicted to fall
            other_[i] = ml_[i] * grav_;
            const int k = prev_at.empty() ? int(i) : prev_at[i];
            if (have_prev_ && k >= 0)
                other_[i] = (p.m[i] * (p.v[i] - vprev_[std::size_t(k)]) / conv_.dt() -
                             fprev_[std::size_t(k)]) /
                            fscale;
            fixed_[i] = p.fixed[i];
        }
        // the wall correction's variable: the surface gap to the grains' walls, over d
        gap_.clear();
        if (opt_.coupling.wall.enabled && walls_) {
            gap_.resize(n);
            for (std::size_t i = 0; i < n; ++i) gap_[i] = (-walls_(p.x[i]) - p.r[i]) / (2 * p.r[i]);
        }
    }

    const units::Converter& conv_;
    Vec3 origin_;
    // Grains divided between the ranks (divide_grains): the dem the loop passes, whose layout
    // the exchange completes per-grain values over; the block's place with those hooks.
    const dem::System* dem_ = nullptr;
    bool divided_ = false;
    unresolved::BlockPlace place_;
    std::vector<std::int64_t> prev_id_;  // the grains of vprev_ / fprev_ (before_fluid's)
    unresolved::CaseOptions opt_;
    FluidSetup fs_;
    unresolved::Coupling cpl_;
    std::unique_ptr<parallel::HaloExchange<lbm::Fluid<double>>> halo_;
    std::unique_ptr<parallel::FieldHalo> field_halo_;
    double exchange_s_ = 0, exchange_bytes_ = 0;  // the coupling's ghost planes and samples
    long long steps_ = 0;
    WallDistance walls_;
    std::optional<rheology::LatticeMap> mud_;
    bool local_ = false;
    Vec3 gradp_ = Vec3::Zero(), grav_ = Vec3::Zero(), gravity_ = Vec3::Zero(),
         imposed_ = Vec3::Zero();
    bool mixture_ = false;
    std::array<double, 3> body0_{};
    double mass0_ = 1;
    std::vector<Vec3> xl_, vl_, other_, flat_, vprev_, fprev_;
    bool have_prev_ = false;
    std::vector<double> dl_, ml_, gap_;
    std::vector<std::uint8_t> fixed_;
    std::array<long long, 2> clamped_total_{0, 0};
};

}  // namespace

void check_unresolved_case(const CouplerInput& in) {
    (void)unresolved::read_options(in.c, in.conv.dx(), in.d_max);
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

std::unique_ptr<Coupler> make_unresolved_coupler(const CouplerInput& in) {
    return std::make_unique<UnresolvedCoupler>(in);
}

BRIDGELB_COUPLER("unresolved", make_unresolved_coupler, check_unresolved_case);

}  // namespace bridgelb::coupling
