#include "bridgelb/app/run_fluid.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <type_traits>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/progress.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/coupling/heat.hpp"
#include "bridgelb/io/pvd.hpp"
#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/digest.hpp"
#include "bridgelb/parallel/halo.hpp"
#include "bridgelb/version.hpp"

namespace bridgelb::app {
namespace {

// The frame of this rank's block (the whole lattice on one rank).
template <class Real>
io::ImageData frame(const config::Case& c, const coupling::LatticeSetup& s,
                    const units::Converter& conv, const lbm::Fluid<Real>& fl,
                    const parallel::Block& blk, double t, bool local_viscosity,
                    const coupling::Heat* heat) {
    io::ImageData img;
    img.nx = blk.n[0], img.ny = blk.n[1], img.nz = blk.n[2];
    for (int a = 0; a < 3; ++a) img.first[a] = blk.lo[std::size_t(a)];
    for (int i = 0; i < 3; ++i) img.origin[i] = s.origin[i];
    img.spacing = conv.dx();
    coupling::append_flow_fields(fl, conv, img.fields);
    if (local_viscosity) coupling::append_rheology_fields(fl, conv, img.fields);
    if (heat) heat->append_fields(img.fields);
    const std::size_t n = std::size_t(img.nx) * img.ny * img.nz;
    img.flags.resize(n);
    fl.fill_flags(img.flags);
    img.metadata["case"] = c.text();
    img.metadata["case_file"] = c.file();
    img.metadata["overrides"] = fmt::format("{}", fmt::join(c.overrides(), " "));
    img.metadata["bridgelb_version"] = std::string(kVersion) + " (" + kGitVersion + ")";
    img.metadata["units"] = "SI: m, s, kg/m^3, Pa (gauge), m/s";
    img.metadata["time [s]"] = fmt::format("{:.9g}", t);
    img.metadata["dx [m]"] = fmt::format("{:.9g}", conv.dx());
    img.metadata["dt [s]"] = fmt::format("{:.9g}", conv.dt());
    return img;
}

// The fluid mode's run at one storage precision (lattice.precision: Real = double or float).
template <class Real>
int run_fluid(const config::Case& c, const coupling::LatticeSetup& s, const units::Converter& conv,
              const RunOptions& opt) {
    constexpr bool kDouble = std::is_same_v<Real, double>;
    Checkpointing ck(c, opt, "fluid");  // validates a --restart file before anything is written
    // MPI: this rank's block of the lattice, its halo filled from the other blocks each step.
    const int nranks = parallel::size(), me = parallel::rank();
    const bool root = me == 0;
    // FP32 storage has no thermal coupling yet (refused with the key's name before this:
    // refuse_unsupported_precision, run.cpp).
    if (!kDouble && c.flag("thermal.enabled"))
        throw InputError("lattice.precision = \"single\" runs without [thermal]");
    auto fs = coupling::make_fluid<Real>(c, s, conv, {nranks, me, opt.ranks_grid});
    auto& fl = *fs.fluid;
    const auto& blk = fs.block;
    const auto& dec = fs.decomposition;
    std::unique_ptr<parallel::HaloExchange<lbm::Fluid<Real>>> halo;
    // Overlapped: the cells that do not read the halo are updated while it travels (bitwise the
    // same; lbm::Fluid::set_halo_overlap).
    if (dec.ranks() > 1)
        halo = std::make_unique<parallel::HaloExchange<lbm::Fluid<Real>>>(dec, me, fl, true);
    const long long fluid_cells = parallel::sum(std::int64_t(fl.fluid_cells()));
    auto total_mass = [&] { return parallel::sum(fl.total_mass()); };
    // A non-Newtonian mud steps with its lattice viscosity policy (one kernel per law).
    auto mud = coupling::mud_on_lattice(s, conv);
    const bool local = mud && !std::holds_alternative<rheology::Newtonian>(s.mud->law);
    if (local) fl.reset_local_viscosity(conv.lattice_viscosity());
    long long clamped_low = 0, clamped_high = 0;
    // The mud's temperature ([thermal]), advected by the velocity the fluid step writes.
    // On several ranks its lattice is the fluid's block, its halo exchanged as the fluid's.
    std::unique_ptr<coupling::Heat> heat;
    if constexpr (kDouble) heat = coupling::Heat::from_case(c, s, conv, fl, fs.face_type, &dec);
    if (heat) fl.enable_velocity_field();
    auto advance = [&] {
        const auto clamp = coupling::step_mud(fl, mud, local);
        clamped_low += clamp[0], clamped_high += clamp[1];
        if constexpr (kDouble)
            if (heat) heat->step(fl);
    };
    const std::string name = c.str("simulation.name");
    const double end_time = c.real("simulation.end_time");
    const long long steps = end_time > 0 ? (long long)std::ceil(end_time / conv.dt()) : c.integer("simulation.steps");
    long long every = c.integer("output.every");
    if (c.real("output.interval") > 0) every = std::max(1LL, (long long)std::llround(c.real("output.interval") / conv.dt()));
    const bool vtk = c.flag("output.vtk");
    const double u_limit = c.real("fluid.max_lattice_velocity");
    const long long check_every = c.integer("simulation.progress_interval");
    const double steady_tol = c.real("simulation.steady_tolerance");

    // Restart: the fluid state and the driver's running monitors come back from the checkpoint.
    long long start_step = 0;
    double mass0 = 0, last_mean = -1;
    nlohmann::json frames = nlohmann::json::array();  // the .pvd entries so far: [t, file]
    if (ck.restarting()) {
        // A checkpoint holds the whole lattice per cell, whatever rank count wrote it: each
        // rank reads its block.
        io::load_fluid(ck.restart().part("fluid"), fl, {s.nx, s.ny, s.nz}, blk.lo);
        if (heat) heat->load(ck.restart().part("thermal"));
        const auto& d = ck.restart_driver();
        const auto m = nlohmann::json::parse(d.monitors_json);
        start_step = d.step, mass0 = m.at("mass0"), last_mean = m.at("last_mean");
        if (start_step > steps)
            throw InputError(fmt::format("--restart: '{}' is at step {}, past the end of this run ({} steps, "
                                         "t = {:.6g} s): raise simulation.end_time or simulation.steps",
                                         opt.restart, start_step, steps, steps * conv.dt()));
        // The clamp counters are the lattice's totals: rank 0 carries them on.
        clamped_low = root ? m.at("clamped_low").get<long long>() : 0;
        clamped_high = root ? m.at("clamped_high").get<long long>() : 0;
        frames = m.at("frames");
        // Only rank 0 owns the series file: the others would race it over the rename.
        if (root) keep_csv_rows_upto(opt.out_dir + "/" + name + "_flux.csv", double(start_step));
    } else {
        mass0 = total_mass();
    }
    // Rank 0 writes the series, the monitors and the summary.
    std::optional<io::PvdSeries> pvd;
    if (root) pvd.emplace(opt.out_dir + "/" + name + ".pvd");
    if (root)
        for (auto& e : frames) pvd->add(e[0].get<double>(), e[1].get<std::string>());
    std::ofstream csv;
    if (root) {
        csv.open(opt.out_dir + "/" + name + "_flux.csv",
                 ck.restarting() ? std::ios::app : std::ios::trunc);
        if (!csv) throw RunError("cannot write " + opt.out_dir + "/" + name + "_flux.csv");
    }
    std::vector<int> open_faces;
    if (!ck.restarting()) csv << "step,time_s";
    for (int f = 0; f < 6; ++f)
        if (fs.face_type[f] == "pressure" || fs.face_type[f] == "velocity") {
            open_faces.push_back(f);
            if (!ck.restarting()) csv << ",Q_out_" << coupling::kFaceNames[f] << "_m3_s";
        }
    if (!ck.restarting()) csv << ",mass_rel\n";
    // Outward volume flux through a face (positive = leaving the domain): the blocks on the
    // face's plane sum their part, the ranks' parts are added in rank order.
    auto outflow = [&](int f) {
        const int axis = f / 2, n[3] = {s.nx, s.ny, s.nz};
        const int plane = (f % 2) ? n[axis] - 1 : 0,
                  local_plane = plane - blk.lo[std::size_t(axis)];
        const double part = local_plane >= 0 && local_plane < blk.n[std::size_t(axis)]
                                ? fl.volume_flux(axis, local_plane)
                                : 0.0;
        const double q = parallel::sum(part);
        return conv.to_si_volume_flux((f % 2) ? q : -q);
    };
    // One rank: NAME_STEP.vti. Several: each rank its piece NAME_STEP_pRANK.vti, rank 0 the
    // NAME_STEP.pvti that joins them; the .pvd lists the .pvti.
    auto write_frame = [&](long long step) {
        if (!vtk) return;
        const auto img = frame(c, s, conv, fl, blk, step * conv.dt(), local, heat.get());
        std::string file = fmt::format("{}_{:08d}.vti", name, step);
        if (dec.ranks() > 1) {
            io::write_vti(opt.out_dir + "/" + fmt::format("{}_{:08d}_p{}.vti", name, step, me),
                          img);
            parallel::barrier();  // the pieces exist before the index names them
            file = fmt::format("{}_{:08d}.pvti", name, step);
            if (root) {
                std::vector<io::ImagePiece> pieces;
                for (int r = 0; r < dec.ranks(); ++r) {
                    const auto b = dec.block(r);
                    io::ImagePiece p;
                    p.file = fmt::format("{}_{:08d}_p{}.vti", name, step, r);
                    for (int a = 0; a < 3; ++a)
                        p.first[a] = b.lo[std::size_t(a)], p.n[a] = b.n[std::size_t(a)];
                    pieces.push_back(p);
                }
                io::write_pvti(opt.out_dir + "/" + file, img, s.nx, s.ny, s.nz, pieces);
            }
        } else {
            io::write_vti(opt.out_dir + "/" + file, img);
        }
        if (root) pvd->add(step * conv.dt(), file);
        frames.push_back({step * conv.dt(), file});
    };
    // Collective on several ranks: rank 0 writes the driver part, then each rank in turn its
    // block of the lattice (and of the temperature) into the one file, which is the file a
    // single rank writes (the other ranks return an empty path).
    auto checkpoint = [&](long long step) {
        auto d = ck.driver_state(step, step * conv.dt());
        d.monitors_json = nlohmann::json{{"mass0", mass0},
                                         {"last_mean", last_mean},
                                         {"clamped_low", parallel::sum(std::int64_t(clamped_low))},
                                         {"clamped_high", parallel::sum(std::int64_t(clamped_high))},
                                         {"frames", frames}}
                              .dump();
        return ck.write(
            d,
            [&](io::CheckpointWriter& w) {
                w.part("fluid");
                if (heat) w.part("thermal");
            },
            [&](io::h5::Location& file) {
                auto g = file.group("fluid");
                io::save_fluid(g, fl, {s.nx, s.ny, s.nz}, blk.lo);
                if (heat) {
                    auto t = file.group("thermal");
                    heat->save(t);
                }
            });
    };
    auto monitor = [&](long long step) {
        std::string row = fmt::format("{},{:.9g}", step, step * conv.dt());
        for (int f : open_faces) row += fmt::format(",{:.9g}", outflow(f));
        row += fmt::format(",{:.12g}\n", total_mass() / mass0 - 1.0);
        if (root) csv << row, csv.flush();
    };
    // The first bad cell of the whole lattice in x-fastest order (as on one rank): each rank's
    // first, by global index, non-finite before fast.
    auto check_health = [&] {
        auto h = fl.check_health(u_limit);
        if (dec.ranks() == 1) return h;
        const double kind = h.ok ? 0.0 : h.what.rfind("non-finite", 0) == 0 ? 1.0 : 2.0;
        double lin = -1;
        if (!h.ok) {
            for (int a = 0; a < 3; ++a) h.cell[std::size_t(a)] += blk.lo[std::size_t(a)];
            lin = double(h.cell[0] +
                         std::int64_t(s.nx) * (h.cell[1] + std::int64_t(s.ny) * h.cell[2]));
        }
        const double density = h.what == "non-finite density" ? 1.0 : 0.0;
        const auto all = parallel::all_gather(std::vector<double>{kind, lin, h.value, density});
        int best = -1;
        for (int r = 0; r < nranks; ++r) {
            const double* e = &all[4 * std::size_t(r)];
            if (e[0] == 0) continue;
            const double* b = best < 0 ? nullptr : &all[4 * std::size_t(best)];
            if (!b || e[0] < b[0] || (e[0] == b[0] && e[1] < b[1])) best = r;
        }
        if (best < 0) return lbm::Health{};
        const double* e = &all[4 * std::size_t(best)];
        lbm::Health g;
        g.ok = false;
        const std::int64_t l = std::int64_t(e[1]);
        g.cell = {int(l % s.nx), int((l / s.nx) % s.ny), int(l / (std::int64_t(s.nx) * s.ny))};
        g.value = e[2];
        g.what = e[0] == 2 ? "|u| above limit " + std::to_string(u_limit)
                           : (e[3] == 1 ? "non-finite density" : "non-finite velocity");
        return g;
    };

    if (root)
        std::cerr << fmt::format(
            "bridgelb {}: {} cells ({} fluid), {} steps of {:.4g} s, {} threads{} → {}\n", name,
            (long long)s.nx * s.ny * s.nz, fluid_cells, steps, conv.dt(), omp_get_max_threads(),
            dec.ranks() > 1 ? fmt::format(" × {} ranks ({})", dec.ranks(), dec.describe()) : "",
            opt.out_dir);
    Progress progress(opt.progress && root, steps, double(fluid_cells));
    if (!ck.restarting()) {
        write_frame(0);
        monitor(0);
    }
    long long step = 0, last_checkpoint = -1;
    bool steady = false;
    for (step = start_step + 1; step <= steps; ++step) {
        advance();
        const bool due_check = step % check_every == 0 || step == steps;
        if (due_check) {
            auto h = check_health();
            if (heat && h.ok) {
                if (const std::string bad = heat->health(); !bad.empty())
                    throw RunError(fmt::format("diverged at step {} (t = {:.6g} s): {}. Frames written so far "
                                               "remain in {}",
                                               step, step * conv.dt(), bad, opt.out_dir));
            }
            if (!h.ok) {
                const Vec3 at = s.origin + (Vec3(h.cell[0], h.cell[1], h.cell[2]).array() + 0.5).matrix() * conv.dx();
                throw RunError(fmt::format(
                    "diverged at step {} (t = {:.6g} s): {} = {:.4g} at cell ({}, {}, {}), x = ({:.4g}, {:.4g}, {:.4g}) m. "
                    "Likely cause: the flow is too fast for the lattice (Mach) or τ is too close to ½ — lower the driving "
                    "pressure/velocity, raise lattice.tau or lower lattice.u_lattice, or refine lattice.dx. "
                    "Frames written so far remain in {}",
                    step, step * conv.dt(), h.what, h.value, h.cell[0], h.cell[1], h.cell[2], at.x(), at.y(), at.z(),
                    opt.out_dir));
            }
            monitor(step);
            std::string extra;
            for (int f : open_faces) extra += fmt::format(" Q[{}] = {:.4g} m³/s", coupling::kFaceNames[f], outflow(f));
            progress.update(step, step * conv.dt(), extra);
        }
        if (nranks > 1) {
            // A signal reaches the ranks at different steps: they agree at each check, and
            // stop together with one checkpoint.
            if (due_check) {
                int sig = 0;
                for (double v : parallel::all_gather(double(ck.stop_signal())))
                    sig = std::max(sig, int(v));
                if (sig > 0) {
                    const std::string path = checkpoint(step);
                    return root ? ck.stopped(sig, step, step * conv.dt(), path) : 128 + sig;
                }
            }
        } else if (const int sig = ck.stop_signal()) {
            return ck.stopped(sig, step, step * conv.dt(), checkpoint(step));
        }
        if (ck.due(step)) checkpoint(step), last_checkpoint = step;
        if (every > 0 && step % every == 0) {
            write_frame(step);
            if (steady_tol > 0) {
                auto m = fl.total_momentum();
                for (int a = 0; a < 3; ++a) m[std::size_t(a)] = parallel::sum(m[std::size_t(a)]);
                double mean = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
                if (last_mean > 0 && std::abs(mean - last_mean) <= steady_tol * last_mean) {
                    steady = true;
                    break;
                }
                last_mean = mean;
            }
        }
    }
    if (step > steps) step = steps;
    if (every == 0 || step % every != 0) write_frame(step);
    if (ck.periodic() && last_checkpoint != step) checkpoint(step);
    progress.finish(step, step * conv.dt());
    // Collective figures first: every rank takes part, rank 0 writes.
    std::map<int, double> final_outflow;
    for (int f : open_faces) final_outflow[f] = outflow(f);
    const double mass_drift = total_mass() / mass0 - 1.0;
    clamped_low = parallel::sum(std::int64_t(clamped_low)),
    clamped_high = parallel::sum(std::int64_t(clamped_high));
    const std::uint64_t digest =
        parallel::sum_wrapping(parallel::populations_digest(fl, blk, {s.nx, s.ny, s.nz}));
    const double halo_bytes = halo ? parallel::sum(double(halo->bytes_sent_per_step())) : 0.0;
    const double halo_s = halo ? parallel::sum(halo->seconds()) / nranks : 0.0;
    nlohmann::json thermal_summary;
    if (heat) thermal_summary = heat->summary();
    if (!root) return 0;

    nlohmann::json summary;
    summary["case"] = c.file();
    summary["mode"] = "fluid";
    summary["steps"] = step;
    summary["time_s"] = step * conv.dt();
    summary["steady"] = steady;
    summary["dx_m"] = conv.dx(), summary["dt_s"] = conv.dt(), summary["tau"] = conv.tau();
    summary["mach"] = conv.mach(), summary["reynolds"] = conv.reynolds();
    summary["cells"] = (long long)s.nx * s.ny * s.nz, summary["fluid_cells"] = fluid_cells;
    const double mlups = double(fluid_cells) * double(step - start_step) /
                         std::max(progress.elapsed_s(), 1e-9) / 1e6;
    // The state's digest (parallel/digest.hpp): equal across rank counts when the populations are.
    summary["populations_digest"] = fmt::format("{:016x}", digest);
    summary["ranks"] = dec.ranks();
    summary["precision"] = kDouble ? "double" : "single";
    if (dec.ranks() > 1) {
        summary["ranks_grid"] = {dec.grid()[0], dec.grid()[1], dec.grid()[2]};
        const double exchanges = double(std::max<long long>(halo->exchanges(), 1));
        summary["halo"] = {{"bytes_per_step", halo_bytes},
                           {"seconds_per_step", halo_s / exchanges}};
    }
    summary["wall_time_s"] = progress.elapsed_s(), summary["mlups"] = mlups;
    if (ck.restarting()) summary["restarted_from"] = {{"file", opt.restart}, {"step", start_step}};
    summary["mass_drift_rel"] = mass_drift;
    for (int f : open_faces) summary["outflow_m3_s"][coupling::kFaceNames[f]] = final_outflow[f];
    if (heat) summary["thermal"] = thermal_summary;
    if (mud) {
        summary["rheology"] = rheology::to_json(*s.mud);
        summary["rheology_lattice"] = rheology::to_json(*mud);
    }
    if (local) {
        // How often the viscosity clamp acted: cell-steps below ν_min / above ν_max.
        const double cell_steps = double(fluid_cells) * double(step);
        summary["clamp"] = {{"nu_min_m2_s", conv.to_si_kinematic_viscosity(mud->nu_min)},
                            {"nu_max_m2_s", conv.to_si_kinematic_viscosity(mud->nu_max)},
                            {"cell_steps_clamped_low", clamped_low},
                            {"cell_steps_clamped_high", clamped_high},
                            {"fraction_clamped", cell_steps > 0 ? double(clamped_low + clamped_high) / cell_steps : 0.0}};
        std::cout << fmt::format("viscosity clamp [{:.3g}, {:.3g}] m²/s active in {:.3g}% of cell-steps ({} low, {} high)\n",
                                 conv.to_si_kinematic_viscosity(mud->nu_min), conv.to_si_kinematic_viscosity(mud->nu_max),
                                 100.0 * (cell_steps > 0 ? double(clamped_low + clamped_high) / cell_steps : 0.0),
                                 clamped_low, clamped_high);
    }
    io::write_file_atomically(opt.out_dir + "/" + name + "_summary.json", summary.dump(2) + "\n");
    std::cout << fmt::format("{}: {} steps, t = {:.4g} s, {:.1f} MLUPS", name, step, step * conv.dt(), mlups);
    for (int f : open_faces)
        std::cout << fmt::format(", Q[{}] = {:.4g} m³/s", coupling::kFaceNames[f],
                                 final_outflow[f]);
    std::cout << "\n";
    return 0;
}

}  // namespace

int run_fluid_case(const config::Case& c, const coupling::LatticeSetup& s,
                   const units::Converter& conv, const RunOptions& opt) {
    return c.str("lattice.precision") == "single" ? run_fluid<float>(c, s, conv, opt)
                                                  : run_fluid<double>(c, s, conv, opt);
}

}  // namespace bridgelb::app
