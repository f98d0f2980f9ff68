#include "bridgelb/app/run_dem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/grain_pieces.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/output.hpp"
#include "bridgelb/dem/setup.hpp"
#include "bridgelb/io/pvd.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/parallel/digest.hpp"
#include "bridgelb/version.hpp"

namespace bridgelb::app {

namespace {
void describe(const dem::CaseSetup& s) {
    std::cout << fmt::format(
                     "DEM: {} species, {} walls, {} particles inserted (volume fraction {:.4f}), "
                     "dt = {:.4g} s\n"
                     "     Rayleigh time {:.4g} s ({}), limit 0.2 t_R = {:.4g} s, Hertz contact "
                     "time {:.4g} s\n",
                     s.system->species().size(), s.system->wall_count(), s.inserted.inserted,
                     s.inserted.volume_fraction, s.dt, s.step.rayleigh, s.step.critical,
                     s.step.limit, s.step.hertz)
              << dem::describe(s.softening);
}
}  // namespace

// Reductions of the ranks' diagnostics (rank order, deterministic).
dem::EnergyRow reduced(const dem::EnergyRow& r) {
    if (parallel::size() == 1) return r;
    auto n = [](std::size_t v) { return std::size_t(parallel::sum(std::int64_t(v))); };
    return {r.time,
            parallel::sum(r.kinetic),
            parallel::sum(r.gravity),
            parallel::sum(r.elastic),
            n(r.particles),
            n(r.pair_contacts),
            n(r.wall_contacts),
            n(r.coordination_sum)};
}

int check_dem_case(const config::Case& c) {
    auto s = dem::setup_from_case(c);
    describe(s);
    return 0;
}

int run_dem_case(const config::Case& c, const RunOptions& opt,
                 const std::function<void(const dem::System&)>& finished) {
    const int nranks = parallel::size();
    const bool root = parallel::rank() == 0;
    Checkpointing ck(c, opt, "dem");  // validates a --restart file before anything is written
    auto setup = dem::setup_from_case(c);
    if (root) describe(setup);
    dem::System& s = *setup.system;
    const std::string name = c.str("simulation.name");
    const std::string dir = opt.out_dir.empty() ? "." : opt.out_dir;
    // Restart: particles, contact history, injector and the output counters from the checkpoint
    // (the whole system's, whatever rank count wrote it: every rank reads all of it).
    int frame = 0;
    double next_out = setup.output_interval;
    nlohmann::json frames = nlohmann::json::array();  // the .pvd entries so far: [t, file, part]
    if (ck.restarting()) {
        s.import_state(io::load_dem(ck.restart().part("dem")));
        const auto& d = ck.restart_driver();
        const auto m = nlohmann::json::parse(d.monitors_json);
        frame = m.at("frame"), next_out = m.at("next_out"), frames = m.at("frames");
        restore_injectors(setup.injectors, d, opt.restart);
        if (root) {
            keep_csv_rows_upto(dir + "/" + name + "-dem.csv", s.time(), 1e-8);
            std::cout << fmt::format("restarted from {} at t = {:.6g} s (step {})\n", opt.restart,
                                     s.time(), s.steps());
        }
    }
    // Several ranks: every rank holds the same whole system (the same insertion and seed, or
    // the checkpoint); each keeps the grains whose centre is in its block with their contact
    // history and forces, and the exchange lays out the ghosts at the first list build.
    std::unique_ptr<parallel::DemExchange> exchange;
    if (nranks > 1) {
        const auto& P = s.particles();
        double rmin = std::numeric_limits<double>::infinity(), rmax = 0;
        for (double r : P.r) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
        const double skin = s.skin() > 0 ? s.skin() : s.skin_for(rmin);
        const double range = 2 * rmax + (P.size() > 0 ? skin : 0.0);
        auto blocks = parallel::DemBlocks::split(setup.lo, setup.hi, nranks, opt.ranks_grid, range);
        exchange = std::make_unique<parallel::DemExchange>(blocks);
        const int me = parallel::rank();
        s.keep_share([&](std::size_t i) { return blocks.owner(P.x[i]) == me; });
        s.set_exchange(exchange.get());
        if (root)
            std::cout << fmt::format("DEM on {} ranks: {} (contact range {:.4g} mm)\n", nranks,
                                     blocks.describe(), 1e3 * range);
    }
    // Rank 0 alone writes the series, the frames and the summary (ranks writing one file race).
    std::optional<io::PvdSeries> pvd;
    std::optional<dem::EnergySeries> energy;
    if (root) {
        pvd.emplace(dir + "/" + name + ".pvd");
        for (auto& e : frames)
            pvd->add(e[0].get<double>(), e[1].get<std::string>(), e[2].get<int>());
        energy.emplace(dir + "/" + name + "-dem.csv", ck.restarting());
    }
    const std::map<std::string, std::string> meta = {{"bridgelb_version", ::bridgelb::kGitVersion},
                                                     {"case", c.file()}, {"dt_s", fmt::format("{}", setup.dt)}};
    auto write = [&] {
        std::string p = fmt::format("{}-particles-{:06d}.vtp", name, frame);
        std::string q = fmt::format("{}-contacts-{:06d}.vtp", name, frame);
        if (nranks == 1) {
            dem::write_particles_vtp(dir + "/" + p, s, meta);
            dem::write_contacts_vtp(dir + "/" + q, s, meta);
        } else {  // each rank its own grains and contacts, joined by a .pvtp
            const auto mine = parallel::owned_grains(s);
            dem::ExtraPointData extra;  // the pieces carry temperatures together or not at all
            extra.temperature =
                parallel::min(std::all_of(mine.temperature.begin(), mine.temperature.end(),
                                          [](double t) { return std::isfinite(t); })
                                  ? 1.0
                                  : 0.0) > 0 &&
                parallel::sum(std::int64_t(mine.size())) > 0;
            p = write_grain_pieces(dir, fmt::format("{}-particles-{:06d}", name, frame),
                                   [&](const std::string& path) {
                                       return dem::write_particles_vtp(path, mine, meta, extra);
                                   });
            q = write_grain_pieces(
                dir, fmt::format("{}-contacts-{:06d}", name, frame),
                [&](const std::string& path) { return dem::write_contacts_vtp(path, s, meta); });
        }
        const auto row = reduced(dem::energy_row(s));
        if (root) {
            pvd->add(s.time(), p, 1);
            pvd->add(s.time(), q, 2);
            energy->add(row);
        }
        frames.push_back({s.time(), p, 1});
        frames.push_back({s.time(), q, 2});
        ++frame;
    };
    auto checkpoint = [&] {
        auto d = ck.driver_state(s.steps(), s.time());
        d.monitors_json = nlohmann::json{{"frame", frame}, {"next_out", next_out}, {"frames", frames}}.dump();
        save_injectors(setup.injectors, d, d.monitors_json);
        if (nranks == 1)
            return ck.write(d, [&](io::CheckpointWriter& w) {
                auto g = w.part("dem");
                io::save_dem(g, s.export_state());
            });
        // Collective: the grains gathered on rank 0, which writes the whole system's state (the
        // other ranks return an empty path).
        const auto all = parallel::gather_state(s);
        std::string path;
        if (root)
            path = ck.write(d, [&](io::CheckpointWriter& w) {
                auto g = w.part("dem");
                io::save_dem(g, all);
            });
        parallel::barrier();
        return path;
    };
    if (!ck.restarting()) {
        s.compute_forces();
        write();
    }
    const double dt = setup.dt;
    // Inject (and drop particles that left the box) every ~0.1 ms of simulated time.
    const int chunk = std::max(1, int(std::lround(1e-4 / dt)));
    const auto t0 = std::chrono::steady_clock::now();
    std::int64_t psteps = 0, last_checkpoint = -1;
    double next_progress = 0;
    while (s.time() < setup.end_time - 0.5 * dt) {
        const int n = int(std::min<double>(chunk, std::ceil((setup.end_time - s.time()) / dt - 1e-9)));
        for (auto& inj : setup.injectors) inj.step(s);
        s.advance(n, dt);
        psteps += std::int64_t(n) * std::int64_t(s.owned_count());
        if (setup.remove_outside) {
            const auto& P = s.particles();
            s.remove_particles([&](std::size_t i) {  // a ghost's owner removes it
                return !P.ghost[i] && ((P.x[i].array() < setup.lo.array()).any() ||
                                       (P.x[i].array() > setup.hi.array()).any());
            });
        }
        if (setup.output_interval > 0 && s.time() >= next_out - 0.5 * dt) {
            write();
            next_out += setup.output_interval;
        }
        if (nranks > 1) {
            // A signal reaches the ranks at different steps: they agree here and stop together
            // with one checkpoint.
            int sig = 0;
            for (double v : parallel::all_gather(double(ck.stop_signal())))
                sig = std::max(sig, int(v));
            if (sig > 0) {
                const std::string path = checkpoint();
                if (opt.progress && root) std::cout << "\n";
                return root ? ck.stopped(sig, s.steps(), s.time(), path) : 128 + sig;
            }
        } else if (const int sig = ck.stop_signal()) {
            if (opt.progress) std::cout << "\n";
            return ck.stopped(sig, s.steps(), s.time(), checkpoint());
        }
        if (ck.due(s.steps() - n, s.steps())) checkpoint(), last_checkpoint = s.steps();
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (opt.progress && root && nranks > 1 && wall >= next_progress) {
            next_progress =
                wall + 0.5;  // rank 0's share only: a reduction here would be collective
            std::cout << fmt::format("\rDEM t = {:.5f} / {:.5f} s  rank 0: {} grains   ", s.time(),
                                     setup.end_time, s.owned_count())
                      << std::flush;
        } else if (opt.progress && nranks == 1 && wall >= next_progress) {
            next_progress = wall + 0.5;  // at most two updates a second
            std::cout << fmt::format("\rDEM t = {:.5f} / {:.5f} s  particles {}  contacts {}  coordination {:.2f}  "
                                     "{:.3g} particle-steps/s   ",
                                     s.time(), setup.end_time, s.particles().size(), s.pair_contacts() + s.wall_contacts(),
                                     s.mean_coordination(), psteps / std::max(wall, 1e-9))
                      << std::flush;
        }
    }
    if (opt.progress && root) std::cout << "\n";
    if (setup.output_interval <= 0 || frame == 1) write();
    if (ck.periodic() && last_checkpoint != s.steps()) checkpoint();
    const auto end = reduced(dem::energy_row(s));
    const auto all_steps = nranks > 1 ? parallel::sum(psteps) : psteps;
    const auto moved = exchange ? parallel::sum(exchange->stats().moved) : 0;
    const auto digest = parallel::sum_wrapping(parallel::grains_digest(s));
    if (!root) {
        if (finished) finished(s);
        return 0;
    }
    std::cout << fmt::format("DEM done: {} steps, {} particles, output in {}/{}.pvd\n", s.steps(),
                             end.particles, dir, name);
    // The run's end state, as the lattice modes write theirs: what the DEM step and the
    // similarity rule were, and the bed the run made.
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"case", c.file()},
                              {"mode", "dem"},
                              {"steps", s.steps()},
                              {"time_s", s.time()},
                              {"dt_s", dt},
                              {"rayleigh_time_s", setup.step.rayleigh},
                              {"dt_limit_s", setup.step.limit},
                              {"softening", setup.softening.factor},
                              {"particles", end.particles},
                              {"pair_contacts", end.pair_contacts},
                              {"wall_contacts", end.wall_contacts},
                              {"mean_coordination", end.mean_coordination()},
                              {"kinetic_energy_J", end.kinetic},
                              {"wall_time_s", wall},
                              {"particle_steps_per_s", all_steps / std::max(wall, 1e-9)},
                              // parallel/digest.hpp: equal across rank counts when x, v, ω are
                              {"grains_digest", fmt::format("{:016x}", digest)}};
    if (exchange) {
        const auto& x = exchange->stats();
        summary["ranks"] = nranks;
        summary["ranks_grid"] = {exchange->blocks().grid()[0], exchange->blocks().grid()[1],
                                 exchange->blocks().grid()[2]};
        summary["grains_moved_between_ranks"] = moved;
        summary["rank0_ghosts"] = x.ghosts;
        summary["rank0_ghost_bytes_per_step"] =
            x.refreshes ? double(x.ghost_bytes) / double(x.refreshes) : 0.0;
    }
    if (setup.softening.active())
        summary["softening_keeps"] =
            setup.softening.keep == dem::Softening::Keep::PullOff ? "pull-off" : "overlap";
    io::write_file_atomically(dir + "/" + name + "_summary.json", summary.dump(2) + "\n");
    if (finished) finished(s);
    return 0;
}

}  // namespace bridgelb::app
