// The coupled loop (run_coupled.hpp). The set-up is coupled_setup.cpp, the grains that leave
// and enter grain_exchange.cpp, the files and the summary coupled_output.cpp; what differs
// between the modes is the coupler's (coupling/coupler.hpp).
#include "bridgelb/app/run_coupled.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/coupled_output.hpp"
#include "bridgelb/app/coupled_setup.hpp"
#include "bridgelb/app/grain_exchange.hpp"
#include "bridgelb/app/progress.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/coupling/heat.hpp"
#include "bridgelb/dem/follow_ids.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"

namespace bridgelb::app {

using coupling::kFaceNames;

void refuse_study_keys(const config::Case& c, const std::string& why) {
    for (const char* key :
         {"study.stop_at_loss_volumes", "study.stop_when_plugged_for", "study.q_ratio_at"})
        if (c.has(key)) c.fail(key, why + ": remove the key");
}

namespace {

// What ends a coupled run besides its length: the study's end criteria ([study], keys.cpp in
// study/) and coupling.stop_after_bridge. Each is judged where its quantity is known: the
// passed volume every step, the plug at the loss-monitor samples.
struct EndCriteria {
    double loss_volumes = 0;   ///< V/V_f that ends the run; 0: none
    double plugged_for = -1;   ///< s the plug rule must hold; < 0: none
    double after_bridge = -1;  ///< s after the first bridge; < 0: none
};

EndCriteria end_criteria(const config::Case& c, const CoupledSetup& p) {
    if (!p.has_fracture)
        refuse_study_keys(c, fmt::format("geometry.shape = \"{}\" has no fracture, so no loss "
                                         "volume, plug or loss curve",
                                         c.str("geometry.shape")));
    EndCriteria e;
    e.loss_volumes = c.real("study.stop_at_loss_volumes");
    e.plugged_for = c.real("study.stop_when_plugged_for");
    e.after_bridge = c.real("coupling.stop_after_bridge");
    if (e.loss_volumes > 0 && p.loss_face < 0)
        c.fail("study.stop_at_loss_volumes",
               "counts the mud lost through the loss face, and coupling.loss_face = \"none\": "
               "open the fracture outlet or remove the key");
    for (double v : c.reals("study.q_ratio_at"))
        if (!(v > 0))
            c.fail("study.q_ratio_at",
                   fmt::format("holds {:g}; each V/V_f must be > 0 (e.g. [0.5, 1, 2])", v));
    return e;
}

// Per-grain loads laid out as the grains `from`, laid out anew as the grains `to` (a grain new
// here gets zero).
void follow_ids(std::span<const std::int64_t> from, std::span<const std::int64_t> to,
                std::vector<Vec3>& values) {
    dem::follow_ids(from, to, values, Vec3::Zero().eval());
}

// --grains divided: each rank keeps the grains whose centre lies in its block of the lattice,
// and holds copies of the others' within the contact range and the coupling's reach
// (parallel::DemExchange over the lattice's blocks); the DEM steps on the ranks as the dry
// DEM's does, the coupler completes its per-grain sums between the ranks holding a grain.
// A restart divides the checkpoint's grains (every rank reads them all) the same way. What
// this version does not divide yet is refused.
std::unique_ptr<parallel::DemExchange> divide_grains(const coupling::LatticeSetup& s,
                                                     const units::Converter& conv,
                                                     coupling::Coupler& coupler, dem::System& dem,
                                                     coupling::Heat* heat) {
    const std::string mode = coupler.mode();
    const parallel::Decomposition* dec = coupler.decomposition();
    auto refuse = [](const std::string& what) {
        throw InputError(
            fmt::format("--grains divided: {}; leave --grains out (every rank then "
                        "holds every grain)",
                        what));
    };
    if (!(coupler.grain_reach() > 0) || !dec)
        refuse(
            fmt::format("simulation.mode = \"{}\" holds every grain on every rank (only the "
                        "unresolved mode divides its grains so far)",
                        mode));
    const auto blocks = parallel::DemBlocks::lattice(*dec, s.origin, conv.dx());
    // The mud's temperature heats a grain from the 8 cells around its centre: every rank holding
    // one of them holds the grain (they lie within √3 dx of it).
    const double reach =
        heat ? std::max(coupler.grain_reach(), 2 * conv.dx()) : coupler.grain_reach();
    auto ex = std::make_unique<parallel::DemExchange>(blocks, reach);
    const int me = parallel::rank();
    const auto& P = dem.particles();
    dem.keep_share([&](std::size_t i) { return blocks.owner(P.x[i]) == me; });
    dem.set_exchange(ex.get());
    coupler.divide_grains(*ex);  // (which may widen the copies' reach before the first layout)
    if (heat) heat->divide_grains(*ex);
    ex->migrate(dem);
    return ex;
}

}  // namespace

int check_coupled_case(const config::Case& c, const coupling::LatticeSetup& s,
                       const units::Converter& conv) {
    const std::string mode = c.str("simulation.mode");
    CoupledSetup p = prepare_coupled(c, s, conv);
    const EndCriteria ends = end_criteria(c, p);
    if (ends.loss_volumes > 0)
        std::cout << fmt::format("  ends when the loss reaches V/V_f = {:g} ({:.3g} cm³)\n",
                                 ends.loss_volumes, ends.loss_volumes * p.frame.volume() * 1e6);
    if (ends.plugged_for >= 0)
        std::cout << fmt::format(
            "  ends when plugged for {:g} s (judged every {} steps, {:.3g} s)\n", ends.plugged_for,
            c.integer("simulation.progress_interval"),
            c.integer("simulation.progress_interval") * conv.dt());
    coupling::check_coupler(mode, p.coupler_input(c, s, conv));
    std::cout << fmt::format(
        "  grains: d = {} … {} mm ({:.2f} … {:.2f} cells), {} inserted, injection {}\n",
        mm(p.d_min), mm(p.d_max), p.d_min / conv.dx(), p.d_max / conv.dx(),
        p.dem.system->particles().size(),
        p.dem.injectors.empty() ? "off"
                                : fmt::format("on ({} inlet{})", p.dem.injectors.size(),
                                              p.dem.injectors.size() > 1 ? "s" : ""));
    std::cout << fmt::format(
        "  DEM: {} substeps of {:.4g} s per fluid step (Rayleigh time {:.4g} s)\n", p.substeps,
        conv.dt() / p.substeps, p.dem.step.rayleigh);
    std::cout << dem::describe(p.dem.softening);
    if (p.loss_face >= 0)
        std::cout << fmt::format("  loss rate through {}\n", kFaceNames[p.loss_face]);
    else
        std::cout << "  no loss face (coupling.loss_face = \"none\")\n";
    for (int f = 0; f < 6; ++f)
        if (p.face_type[f] == "velocity")
            std::cout << fmt::format(
                "  note: boundary.{}.type = \"velocity\" imposes the flow, so a plug cannot lower "
                "the "
                "loss rate (Q/Q0 shows transients only) and the flow speeds up in what stays open; "
                "a pressure difference lets it fall\n",
                kFaceNames[f]);
    return 0;
}

int run_coupled_case(const config::Case& c, const coupling::LatticeSetup& s,
                     const units::Converter& conv, const RunOptions& opt,
                     const CoupledHooks& hooks) {
    const std::string mode = c.str("simulation.mode");
    Checkpointing ck(c, opt, mode);  // validates a --restart file before anything is written
    CoupledSetup p = prepare_coupled(c, s, conv);
    const EndCriteria ends = end_criteria(c, p);
    dem::System& dem = *p.dem.system;
    auto input = p.coupler_input(c, s, conv);
    input.ranks_grid = opt.ranks_grid;
    // On MPI ranks (the unresolved mode): the coupler's fluid is the rank's block; every rank
    // holds every grain and steps the same DEM on the same loads (the coupler's are one rank's,
    // bitwise), so the loop, the grain exchange and the study run as on one rank; rank 0 alone
    // writes.
    const int nranks = parallel::size();
    const bool root = parallel::rank() == 0;
    auto coupler = coupling::make_coupler(mode, input);
    if ((ck.periodic() || ck.restarting()) && !coupler->can_checkpoint())
        throw InputError(fmt::format(
            "simulation.mode = \"{}\" cannot checkpoint yet: set checkpoint.every_steps = 0 "
            "and run without --restart",
            mode));

    // The mud's temperature ([thermal]): advected by the fluid's velocity field, heats the grains.
    auto heat = coupling::Heat::from_case(c, s, conv, coupler->fluid(), p.face_type,
                                          coupler->decomposition());
    if (heat) coupler->mutable_fluid().enable_velocity_field();

    CoupledState st;
    st.injectors = std::move(p.dem.injectors);
    const bool divided = opt.divide_grains;
    std::unique_ptr<parallel::DemExchange> grain_ranks;
    // (A restart divides the grains once it has read them.)
    if (divided && !ck.restarting())
        grain_ranks = divide_grains(s, conv, *coupler, dem, heat.get());
    const std::string name = c.str("simulation.name");
    const double dt = conv.dt();
    const double end_time = c.real("simulation.end_time");
    const long long steps =
        end_time > 0 ? (long long)std::ceil(end_time / dt) : c.integer("simulation.steps");
    const double u_limit = c.real("fluid.max_lattice_velocity");
    const long long check_every = c.integer("simulation.progress_interval");
    GrainExchange exchange(c, p, conv.dx(), st);
    dem.set_time(0);

    std::vector<Vec3> fh, th;  // hydrodynamic loads of the last step, per grain
    CoupledOutput out(c, s, conv, p, opt, ck, st, dem, *coupler, fh, th);
    out.set_heat(heat.get());
    out.set_divided(divided);
    // What ended the run: the key or event, and in words (the summary's "end").
    RunEnd end{end_time > 0 ? "simulation.end_time" : "simulation.steps",
               fmt::format("reached {}", end_time > 0 ? fmt::format("t = {:g} s", end_time)
                                                      : fmt::format("{} steps", steps))};
    auto summary = [&](const std::string& status, const Progress& progress) {
        auto j = out.summary(status, end, progress);
        if (hooks.summary) *hooks.summary = std::move(j);
    };

    const auto fluid_cells = coupler->fluid_cells();
    if (opt.verbose && root)
        std::cerr << fmt::format(
            "bridgelb {} ({}): {} cells ({} fluid), {} steps of {:.4g} s, {} DEM substeps, {} "
            "threads{} → {}\n",
            name, mode, (long long)s.nx * s.ny * s.nz, fluid_cells, steps, dt, p.substeps,
            omp_get_max_threads(), nranks > 1 ? fmt::format(", {} ranks", nranks) : "",
            opt.out_dir);
    Progress progress(opt.progress && root, steps, double(fluid_cells));
    if (ck.restarting()) {
        restore_coupled_run(ck, dem, *coupler, st, heat.get());
        if (divided) grain_ranks = divide_grains(s, conv, *coupler, dem, heat.get());
    } else {
        if (hooks.place_grains) hooks.place_grains(dem);
        coupler->grains_changed(dem);
        if (heat) heat->adopt_new_grains(dem);
        st.q_loss = p.loss_rate(*coupler);
        out.write_all();
        out.monitor();
        if (hooks.started) hooks.started(CoupledStep{st.step, st.time, dem, *coupler, fh, th, st});
    }
    auto checkpoint = [&] {
        return write_coupled_checkpoint(ck, st, dem, *coupler, out.pvd(), heat.get(), divided);
    };
    long long last_checkpoint = -1;

    // The forcing's stability bound at the last step, named by the grain nearest its body.
    auto gain_note = [&] {
        const auto [gv, at] = coupler->forcing_gain();
        if (!(gv > 0)) return std::string();
        const auto& P = dem.particles();
        std::size_t best = P.size();
        for (std::size_t i = 0; i < P.size(); ++i)
            if (best == P.size() || (P.x[i] - at).norm() < (P.x[best] - at).norm()) best = i;
        const std::string who = best < P.size() ? fmt::format("grain {}", P.id[best]) : "a grain";
        return fmt::format(
            " Immersed-boundary forcing gain {:.3g} at {} (the sweeps amplify the slip above 2).",
            gv, who);
    };
    // A velocity face imposes the flow: the loss rate cannot fall when the fracture plugs.
    std::string velocity_face;
    for (int f = 0; f < 6; ++f)
        if (p.face_type[f] == "velocity" && velocity_face.empty()) velocity_face = kFaceNames[f];

    std::string status = "completed";
    std::vector<std::int64_t> ids_before, load_ids;
    // The breakdown of a step, when the caller asks (null: no clock is read).
    coupling::StepTimings* const tm = hooks.timings;
    coupler->set_timings(tm);
    auto part = [tm](double coupling::StepTimings::*m) { return tm ? &(tm->*m) : nullptr; };
    for (st.step = st.step + 1; st.step <= steps; ++st.step) {
        if (hooks.before_step) hooks.before_step(st.step, coupler->mutable_fluid());
        std::optional<coupling::ScopedTimer> whole;
        if (tm) whole.emplace(&tm->total), ++tm->steps;
        // 1–3: coupling, fluid step, loads.
        coupler->before_fluid(dem);
        {
            coupling::ScopedTimer t(part(&coupling::StepTimings::fluid));
            const auto clamp = coupler->fluid_step();
            st.clamped_low += clamp[0], st.clamped_high += clamp[1];
        }
        if (heat) {
            // The mud's temperature after this step's flow, then the grains' from it; the DEM
            // step below activates those that reached their activation temperature.
            heat->step(coupler->fluid());
            heat->heat_grains(dem, coupler->fluid(), dt, coupler->resolves_grains(),
                              [&](std::span<const Vec3> x) {
                                  // divided grains: this rank's share, completed on the grains'
                                  // owners
                                  return divided ? coupler->fluid_velocities_here(x)
                                                 : coupler->fluid_velocities(x);
                              });
        }
        auto& P = dem.particles();
        const std::size_t n = P.size();
        fh.assign(n, Vec3::Zero()), th.assign(n, Vec3::Zero());
        coupler->after_fluid(dem, fh, th);
        // 4: DEM substeps with the loads the coupler completes (buoyancy, virtual mass) held
        // fixed, and the loads it recomputes per substep (lubrication) added anew from each
        // substep's state. With no such load this is bitwise the single advance(substeps, dt)
        // call (the DEM re-forms its totals from the same load).
        if (divided && coupler->resolves_grains()) {
            // The virtual mass's memory of each grain (a recursive filter of its loads): the
            // copies take their owner's, so the rank a grain moves to carries it on exactly.
            std::vector<double> flat(6 * P.size(), 0.0);
            for (std::size_t i = 0; i < P.size(); ++i)
                if (const auto it = st.dv_prev.find(P.id[i]); it != st.dv_prev.end())
                    for (int a = 0; a < 3; ++a)
                        flat[6 * i + std::size_t(a)] = it->second.first[a],
                                          flat[6 * i + 3 + std::size_t(a)] = it->second.second[a];
            grain_ranks->copy_to_ghosts(dem, flat, 6);
            for (std::size_t i = 0; i < P.size(); ++i)
                if (P.ghost[i])
                    st.dv_prev[P.id[i]] = {Vec3(flat[6 * i], flat[6 * i + 1], flat[6 * i + 2]),
                                           Vec3(flat[6 * i + 3], flat[6 * i + 4], flat[6 * i + 5])};
        }
        {
            coupling::ScopedTimer t(part(&coupling::StepTimings::grain_loads));
            coupler->grain_loads(dem, fh, th, st.dv_prev, P.fext, P.text);
        }
        // Divided grains: the grains of this step's loads (a list build may move grains between
        // the ranks and lay the copies out anew; each rank computed the loads of its copies too,
        // as their owners did, so a grain's follow it by its id).
        if (divided) load_ids.assign(P.id.begin(), P.id.end());
        if (coupler->has_substep_loads()) {
            std::vector<Vec3> fluid_load(P.fext);  // (the torques stay in text, with the grains)
            coupler->begin_substeps();
            for (int k = 0; k < p.substeps; ++k) {
                if (divided && P.id != load_ids) {
                    // moved by the last substep's list build: the loads and the gap candidates
                    follow_ids(load_ids, P.id, fluid_load);
                    follow_ids(load_ids, P.id, fh), follow_ids(load_ids, P.id, th);
                    load_ids.assign(P.id.begin(), P.id.end());
                    coupler->begin_substeps();
                }
                std::copy(fluid_load.begin(), fluid_load.end(), P.fext.begin());
                coupler->add_substep_loads(dem, P.fext);
                coupling::ScopedTimer t(part(&coupling::StepTimings::dem));
                dem.advance(1, dt / p.substeps);
            }
            if (divided && P.id != load_ids) follow_ids(load_ids, P.id, fluid_load);
            std::copy(fluid_load.begin(), fluid_load.end(), P.fext.begin());
        } else {
            coupling::ScopedTimer t(part(&coupling::StepTimings::dem));
            dem.advance(p.substeps, dt / p.substeps);
        }
        st.time = st.step * dt;
        if (divided) {
            if (P.id != load_ids) follow_ids(load_ids, P.id, fh), follow_ids(load_ids, P.id, th);
            // The copies' x, v, ω as their owners' after the step's last kick (the DEM refreshes
            // them after each drift, half a kick before): the coupling reads the copies' motion.
            grain_ranks->refresh(dem);
        }
        std::size_t bad = P.size();  // the first of this rank's grains that diverged
        for (std::size_t i = 0; i < P.size() && bad == P.size(); ++i)
            // A grain crossing more than half a cell per fluid step outruns the immersed boundary.
            if (!P.ghost[i] && (!P.v[i].allFinite() || !P.x[i].allFinite() ||
                                P.v[i].norm() * dt > 0.5 * conv.dx()))
                bad = i;
        // Divided grains: every rank stops with the one that found it (the smallest id).
        double bad_at =
            bad < P.size() ? double(P.id[bad]) : std::numeric_limits<double>::infinity();
        if (divided) bad_at = parallel::min(bad_at);
        if (std::isfinite(bad_at)) {
            const auto bad_id = std::int64_t(bad_at);
            {
                status = "diverged";
                end = {"diverged", fmt::format("grain {} diverged at step {}", bad_id, st.step)};
                out.monitor();
                summary(status, Progress(false, steps, 1));
                if (bad == P.size() || P.id[bad] != bad_id)  // another rank tells it
                    throw RunError(fmt::format(
                        "grain {} diverged at step {} (t = {:.6g} s) on another rank (its message "
                        "above). Files written so far remain in {}",
                        bad_id, st.step, st.time, opt.out_dir));
                const std::size_t i = bad;
                throw RunError(fmt::format(
                    "grain {} (d = {} mm) diverged at step {} (t = {:.6g} s): it moves at {:.3g} "
                    "m/s, more than half a cell "
                    "per fluid step, at x = ({}, {}, {}) mm with {} contacts. Likely cause: a "
                    "contact too stiff for {} DEM "
                    "substeps (raise coupling.substeps, lower the Young's modulus or the "
                    "cohesion), or an unstable light "
                    "grain (raise coupling.virtual_mass).{} Files written so far remain in {}",
                    P.id[i], mm(2 * P.r[i]), st.step, st.time, P.v[i].norm(), mm(P.x[i].x()),
                    mm(P.x[i].y()), mm(P.x[i].z()), P.coordination[i], p.substeps, gain_note(),
                    opt.out_dir));
            }
        }
        // 5: grains leaving through an open face; new grains at the inlet. The step's loads stay
        // with their grains (the frames and the grains CSV show them by index): removal keeps
        // the order of the rest, so one pass over the ids before it finds each survivor's row.
        std::optional<coupling::ScopedTimer> exchanging(part(&coupling::StepTimings::exchange));
        ids_before.assign(P.id.begin(), P.id.end());
        const auto left_before = st.left;
        bool changed = exchange.remove_leaving(dem);
        if (divided) {
            // Each rank counted its own grains that left; the counts are the run's, on every
            // rank. A grain gone (and its copies) changes the layout: the exchange lays it out
            // anew.
            std::vector<double> left(6);
            for (int f = 0; f < 6; ++f) left[std::size_t(f)] = double(st.left[f] - left_before[f]);
            const auto all = parallel::all_gather(left);
            for (int f = 0; f < 6; ++f) {
                long long sum = 0;
                for (std::size_t r = 0; r < all.size() / 6; ++r)
                    sum += (long long)all[6 * r + std::size_t(f)];
                st.left[f] = left_before[f] + sum;
            }
            // New grains: every rank draws them alike and the rank holding a grain's centre
            // adds it (dem/insertion.cpp), so whether anything changed is the same on every rank
            // after the or-reduction.
            changed = exchange.inject(dem, *coupler) || changed;
            changed = grain_ranks->any(changed);
            if (changed) grain_ranks->migrate(dem);
            follow_ids(ids_before, P.id, fh), follow_ids(ids_before, P.id, th);
        } else if (P.size() < ids_before.size()) {
            std::size_t k = 0;
            for (std::size_t j = 0; j < P.size(); ++j) {
                while (k < ids_before.size() && ids_before[k] != P.id[j]) ++k;
                const bool found = k < ids_before.size();
                fh[j] = found ? fh[k] : Vec3::Zero(), th[j] = found ? th[k] : Vec3::Zero();
            }
            fh.resize(P.size()), th.resize(P.size());
        }
        if (!divided) changed |= exchange.inject(dem, *coupler);
        if (changed) coupler->grains_changed(dem);
        if (changed && heat) heat->adopt_new_grains(dem);
        exchanging.reset();
        std::optional<coupling::ScopedTimer> monitoring(part(&coupling::StepTimings::monitors));
        // Loss rate: Q0 follows the clean mud until the first grain reaches the fracture.
        st.q_loss = p.loss_rate(*coupler);
        st.cumulative_loss += st.q_loss * dt;

        const bool due_check = st.step % check_every == 0 || st.step == steps;
        if (due_check) {
            auto h = coupler->check_health(u_limit);
            if (heat && h.ok) {
                if (const std::string bad = heat->health(); !bad.empty()) {
                    status = "diverged";
                    end = {"diverged", bad};
                    out.monitor();
                    summary(status, Progress(false, steps, 1));
                    throw RunError(fmt::format("diverged at step {} (t = {:.6g} s): {}. Files written so far "
                                               "remain in {}",
                                               st.step, st.time, bad, opt.out_dir));
                }
            }
            if (!h.ok) {
                const Vec3 at =
                    s.origin +
                    (Vec3(h.cell[0], h.cell[1], h.cell[2]).array() + 0.5).matrix() * conv.dx();
                std::string near = "no grain nearby";
                double best = 1e300;
                for (std::size_t i = 0; i < P.size(); ++i) {
                    if (P.ghost[i]) continue;
                    const double d = (P.x[i] - at).norm() - P.r[i];
                    if (d < best)
                        best = d,
                        near = fmt::format(
                            "nearest grain {} (d = {} mm) {} mm away, moving at {:.3g} m/s",
                            P.id[i], mm(2 * P.r[i]), mm(std::max(0.0, d)), P.v[i].norm());
                }
                if (divided) {  // the nearest of every rank's grains
                    const double nearest = parallel::min(best);
                    if (best > nearest) near = "the nearest grain on another rank";
                    best = nearest;
                }
                const bool at_grain = best < 2 * conv.dx();
                status = "diverged";
                end = {"diverged", fmt::format("{} at step {}", h.what, st.step)};
                out.monitor();
                summary(status, progress);
                throw RunError(
                    fmt::format("diverged at step {} (t = {:.6g} s): {} = {:.4g} at cell ({}, {}, "
                                "{}), x = ({}, {}, {}) mm; {}. {}.{} "
                                "Files written so far remain in {}",
                                st.step, st.time, h.what, h.value, h.cell[0], h.cell[1], h.cell[2],
                                mm(at.x()), mm(at.y()), mm(at.z()), near,
                                at_grain ? "It started at a grain: the immersed boundary drove the "
                                           "fluid there too fast — lower "
                                           "lattice.u_lattice (a smaller dt), raise "
                                           "coupling.virtual_mass, or check that the grain "
                                           "density is not far below the mud's"
                                : !velocity_face.empty()
                                    ? fmt::format("Likely cause: boundary.{}.type = \"velocity\" "
                                                  "imposes the flow, so every grain that "
                                                  "blocks the fracture pushes the same flow "
                                                  "through what stays open, ever faster "
                                                  "(a physical limit of that boundary, not of the "
                                                  "grains): drive the flow by a "
                                                  "pressure difference (type = \"pressure\"), so "
                                                  "that the loss rate falls instead, "
                                                  "or lower the inflow",
                                                  velocity_face)
                                    : "Likely cause: the flow is too fast for the lattice (Mach) "
                                      "or τ too close to ½ — lower the "
                                      "driving pressure, raise lattice.tau or lower "
                                      "lattice.u_lattice, or refine lattice.dx",
                                gain_note(), opt.out_dir));
            }
            out.monitor();
            progress.update(st.step, st.time, out.progress_monitors());
        }
        // The study's end criteria: the loss every step (a last sample where it is reached),
        // the plug at the samples.
        bool decided = false;
        if (ends.loss_volumes > 0 && st.cumulative_loss >= ends.loss_volumes * p.frame.volume()) {
            if (!due_check) out.monitor();
            end = {"study.stop_at_loss_volumes",
                   fmt::format("lost V/V_f = {:.4g} ≥ {:g}", st.cumulative_loss / p.frame.volume(),
                               ends.loss_volumes)};
            decided = true;
        } else if (due_check && ends.plugged_for >= 0) {
            const double since = st.loss->plugged_since();
            if (std::isfinite(since) && st.time - since >= ends.plugged_for - 1e-6 * dt) {
                end = {"study.stop_when_plugged_for",
                       fmt::format("plugged since t = {:.4g} s, held {:.4g} s ≥ {:g} s", since,
                                   st.time - since, ends.plugged_for)};
                decided = true;
            }
        }
        monitoring.reset();
        {
            coupling::ScopedTimer t(part(&coupling::StepTimings::output));
            out.write_due();
        }
        whole.reset();
        int sig = ck.stop_signal();
        if (nranks > 1)  // a signal reaches the ranks at different steps: they agree here
            for (double v : parallel::all_gather(double(sig))) sig = std::max(sig, int(v));
        if (sig) {
            // A stopped run keeps its results: the current frame and the summary, as at the end.
            const std::string file = coupler->can_checkpoint() ? checkpoint() : "";
            out.write_all();
            end = {sig == SIGINT ? "SIGINT" : "SIGTERM", fmt::format("signal at step {}", st.step)};
            summary(sig == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM", progress);
            return root ? ck.stopped(sig, st.step, st.time, file) : 128 + sig;
        }
        if (ck.due(st.step)) checkpoint(), last_checkpoint = st.step;
        if (decided) break;
        if (st.bridge.formed && ends.after_bridge >= 0 &&
            st.time >= st.bridge.time + ends.after_bridge) {
            status = "bridged";
            end = {"coupling.stop_after_bridge",
                   fmt::format("{:g} s after the first bridge at t = {:.4g} s", ends.after_bridge,
                               st.bridge.time)};
            break;
        }
        if (hooks.after_step &&
            !hooks.after_step(CoupledStep{st.step, st.time, dem, *coupler, fh, th, st})) {
            status = "stopped by the caller";
            end = {"caller", fmt::format("the caller's hook at step {}", st.step)};
            break;
        }
    }
    if (st.step > steps) st.step = steps;
    out.write_all();
    if (ck.periodic() && last_checkpoint != st.step) checkpoint();
    progress.finish(st.step, st.time);
    summary(status, progress);
    if (opt.verbose && root) out.verdict(end, progress);
    return 0;
}

}  // namespace bridgelb::app
