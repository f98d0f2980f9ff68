// Checkpoint and restart of the coupled driver (run_coupled.cpp): its loop state
// (CoupledState) as JSON, the grains, and the coupler's own state.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/heat.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/study/monitors.hpp"

namespace bridgelb::app {
namespace {

// JSON has no NaN (nlohmann writes null): the loss samples keep theirs through null.
nlohmann::json num(double v) {
    return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}
double num(const nlohmann::json& j) {
    return j.is_null() ? study::kNaN : j.get<double>();
}

// The loss monitor is a pure function of its samples: a restart replays them.
nlohmann::json loss_samples(const study::LossMonitor& m) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& r : m.rows()) {
        const auto& s = r.s;
        a.push_back({num(s.t), num(s.q_out), num(s.dp), num(s.passed_volume), s.n_wellbore,
                     s.n_fracture, s.n_lost, s.n_bridges, num(s.plug_front),
                     num(s.bridge_wall_force)});
    }
    return a;
}

void replay_loss_samples(study::LossMonitor& m, const nlohmann::json& a) {
    for (const auto& e : a) {
        study::LossSample s;
        s.t = num(e[0]), s.q_out = num(e[1]), s.dp = num(e[2]), s.passed_volume = num(e[3]);
        s.n_wellbore = e[4], s.n_fracture = e[5], s.n_lost = e[6], s.n_bridges = e[7];
        s.plug_front = num(e[8]), s.bridge_wall_force = num(e[9]);
        m.add(s);
    }
}

// nlohmann::json writes doubles with 17 significant digits, which read back exactly.
nlohmann::json to_json(const coupling::VirtualMassMemory& dv_prev) {
    nlohmann::json dv = nlohmann::json::array();
    for (auto& [id, d] : dv_prev)
        dv.push_back(
            {id, d.first.x(), d.first.y(), d.first.z(), d.second.x(), d.second.y(), d.second.z()});
    return dv;
}

nlohmann::json to_json(const CoupledState& st) {
    const nlohmann::json dv = to_json(st.dv_prev);
    return {{"step", st.step},
            {"time", st.time},
            {"left", st.left},
            {"injected", st.injected},
            {"q0", st.q0},
            {"q0_fixed", st.q0_fixed},
            {"q_loss", st.q_loss},
            {"cumulative_loss", st.cumulative_loss},
            {"clamped_low", st.clamped_low},
            {"clamped_high", st.clamped_high},
            {"dv_prev", dv},
            {"bridge",
             {{"formed", st.bridge.formed},
              {"time", st.bridge.time},
              {"distance", st.bridge.distance},
              {"grains", st.bridge.grains},
              {"q_over_q0", st.bridge.q_over_q0}}}};
}

void from_json(const nlohmann::json& j, CoupledState& st) {
    st.step = j.at("step"), st.time = j.at("time");
    st.left = j.at("left").get<std::array<long long, 6>>();
    st.injected = j.at("injected"), st.q0 = j.at("q0"), st.q0_fixed = j.at("q0_fixed");
    st.q_loss = j.at("q_loss"), st.cumulative_loss = j.at("cumulative_loss");
    st.clamped_low = j.at("clamped_low"), st.clamped_high = j.at("clamped_high");
    st.dv_prev.clear();
    for (auto& e : j.at("dv_prev"))
        st.dv_prev[e[0].get<std::int64_t>()] = {Vec3(e[1], e[2], e[3]), Vec3(e[4], e[5], e[6])};
    const auto& b = j.at("bridge");
    st.bridge.formed = b.at("formed"), st.bridge.time = b.at("time"),
    st.bridge.distance = b.at("distance");
    st.bridge.grains = b.at("grains"), st.bridge.q_over_q0 = b.at("q_over_q0");
}

}  // namespace

std::string write_coupled_checkpoint(Checkpointing& ck, const CoupledState& st,
                                     const dem::System& dem, const coupling::Coupler& coupler,
                                     const ResumablePvd& pvd, const coupling::Heat* heat,
                                     bool divided_grains) {
    // On MPI ranks every rank holds the same loop state and monitors, and the same grains
    // unless they are divided (then gathered here); the coupler's memory is gathered likewise
    // (collective). Rank 0 writes these, then every rank in turn its block of the lattice and
    // of the temperature, so the file is the one a single rank writes.
    dem::SystemState grains;
    coupling::VirtualMassMemory dv_prev;  // divided: the owners', on rank 0
    if (divided_grains) {
        grains = parallel::gather_state(dem);
        // The virtual mass's memory (resolved mode), per owned grain: whether it has one, then
        // its two vectors; on rank 0 in the gathered grains' order.
        const auto& P = dem.particles();
        std::vector<double> mine(7 * P.size(), 0.0);
        for (std::size_t i = 0; i < P.size(); ++i)
            if (const auto it = st.dv_prev.find(P.id[i]); it != st.dv_prev.end()) {
                mine[7 * i] = 1;
                for (int a = 0; a < 3; ++a)
                    mine[7 * i + 1 + std::size_t(a)] = it->second.first[a],
                                     mine[7 * i + 4 + std::size_t(a)] = it->second.second[a];
            }
        const auto all = parallel::gather_by_id(dem, mine, 7);
        for (std::size_t k = 0; 7 * k + 7 <= all.size() && k < grains.id.size(); ++k)
            if (const double* v = &all[7 * k]; v[0] != 0)
                dv_prev[grains.id[k]] = {Vec3(v[1], v[2], v[3]), Vec3(v[4], v[5], v[6])};
    }
    auto coupler_state = coupler.state_for_checkpoint();
    // The clamp counts are each rank's cells': the file holds their sum.
    const long long clamped_low = (long long)parallel::sum(std::int64_t(st.clamped_low)),
                    clamped_high = (long long)parallel::sum(std::int64_t(st.clamped_high));
    auto d = ck.driver_state(st.step, st.time);
    if (parallel::rank() == 0) {  // the driver part is rank 0's (it keeps the .pvd series)
        auto loop = to_json(st);
        if (divided_grains) loop["dv_prev"] = to_json(dv_prev);
        loop["clamped_low"] = clamped_low, loop["clamped_high"] = clamped_high;
        nlohmann::json m{{"loop", loop}, {"frames", nlohmann::json::parse(pvd.entries_json())}};
        if (st.loss) m["loss_samples"] = loss_samples(*st.loss);
        d.monitors_json = m.dump();
        save_injectors(st.injectors, d, d.monitors_json);
    }
    return ck.write(
        d,
        [&](io::CheckpointWriter& w) {
            auto g = w.part("dem");
            io::save_dem(g, divided_grains ? grains : dem.export_state());
            auto cg = w.part("coupling");
            coupler_state(cg);
            if (heat) w.part("thermal");
        },
        [&](io::h5::Location& file) {
            auto cg = file.group("coupling");
            coupler.save_block(cg);
            if (heat) {
                auto tg = file.group("thermal");
                heat->save(tg);
            }
        });
}

void restore_coupled_run(const Checkpointing& ck, dem::System& dem, coupling::Coupler& coupler,
                         CoupledState& st, coupling::Heat* heat) {
    const auto& d = ck.restart_driver();
    dem.import_state(io::load_dem(ck.restart().part("dem")));
    coupler.grains_changed(dem);
    coupler.load_state(ck.restart().part("coupling"));
    if (heat) heat->load(ck.restart().part("thermal"));
    const auto m = nlohmann::json::parse(d.monitors_json);
    from_json(m.at("loop"), st);
    if (parallel::rank() != 0) st.clamped_low = st.clamped_high = 0;  // rank 0 carries the totals
    if (st.loss && m.contains("loss_samples")) replay_loss_samples(*st.loss, m.at("loss_samples"));
    restore_injectors(st.injectors, d, ck.restart().path());
}

std::string restored_pvd_entries(const Checkpointing& ck) {
    if (!ck.restarting()) return "[]";
    const auto m = nlohmann::json::parse(ck.restart_driver().monitors_json);
    return m.contains("frames") ? m.at("frames").dump() : "[]";
}

}  // namespace bridgelb::app
