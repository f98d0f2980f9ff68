// `bridgelb compare-drag --case …` (validation/drag_closure.hpp, run_mouth): one grain
// configuration of a run (a NAME_grains.csv snapshot: grains in the pipe, at the rims, a bridge)
// frozen in the fracture mouth of two cases, a resolved and an unresolved one, each run through
// the coupled loop that `bridgelb run` uses until the grain loads and the loss rate are steady.
// Writes per-grain forces of both modes (by grain id), their ratio and cosine beside the grain's
// gap to the nearest wall and d/h, and the mouth's conductance with the grains held, Q/Q0.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridgelb/app/run.hpp"
#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/geometry/scene.hpp"
#include "bridgelb/validation/drag_closure.hpp"

namespace bridgelb::validation::closure {
namespace {

struct SnapshotGrain {
    long long id = 0;
    Vec3 x;
    double d = 0;
};

// The rows of NAME_grains.csv (id, t_s, fx_N, fy_N, fz_N, x_m, y_m, z_m, d_m) at the sample time
// nearest `time` (negative: the last sample).
std::vector<SnapshotGrain> read_snapshot(const std::string& file, double time, double& t_used) {
    std::ifstream in(file);
    if (!in) throw InputError("compare-drag: --grains-csv '" + file + "' cannot be read; give a run's NAME_grains.csv");
    std::string line;
    std::getline(in, line);
    if (line.rfind("id,t_s,", 0) != 0)
        throw InputError("compare-drag: --grains-csv '" + file +
                         "' does not start with the header id,t_s,fx_N,…,d_m of a run's NAME_grains.csv");
    std::map<double, std::vector<SnapshotGrain>> by_time;
    long long row = 1;
    while (std::getline(in, line)) {
        ++row;
        if (line.empty()) continue;
        std::stringstream ss(line);
        std::string cell;
        std::vector<double> v;
        while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
        if (v.size() < 9)  // (a run with [thermal] adds T_K)
            throw InputError(fmt::format("compare-drag: {} line {}: {} columns, expected 9 or more",
                                         file, row, v.size()));
        by_time[v[1]].push_back({(long long)v[0], Vec3(v[5], v[6], v[7]), v[8]});
    }
    if (by_time.empty()) throw InputError("compare-drag: --grains-csv '" + file + "' holds no grain rows");
    auto it = std::prev(by_time.end());
    if (time >= 0) {
        double best = 1e300;
        for (auto j = by_time.begin(); j != by_time.end(); ++j)
            if (std::abs(j->first - time) < best) best = std::abs(j->first - time), it = j;
    }
    t_used = it->first;
    return it->second;
}

struct MouthRun {
    std::map<long long, Vec3> force;  // by snapshot id, N
    double q = 0, q0 = 0, time = 0;
    long long steps = 0;
    bool steady = false;
};

MouthRun run_frozen(const std::string& case_file, std::vector<std::string> sets, const std::vector<SnapshotGrain>& grains,
                    const MouthOptions& o, const std::string& out_dir, geometry::Scene* scene) {
    for (const char* s : {"dem.inject.enabled=false", "output.vtk=false", "output.particles=false",
                          "output.grains_csv=false", "coupling.stop_after_bridge=-1"})
        sets.emplace_back(s);
    sets.push_back(fmt::format("simulation.end_time={}", o.hold_time));
    const auto c = config::Case::load(case_file, sets);
    if (!c.has("coupling.q0") || !(c.real("coupling.q0") > 0))
        throw InputError("compare-drag: " + case_file +
                         " gives no coupling.q0; the frozen grains' Q/Q0 needs the clean mud's loss rate of that "
                         "lattice: set coupling.q0 (m³/s) in the case or with --set");
    if (scene) *scene = geometry::build_scene(c);
    MouthRun r;
    std::map<long long, long long> snapshot_id;  // DEM id → snapshot id
    std::map<long long, Vec3> prev;
    double q_prev = 0, t_next = o.window;
    app::CoupledHooks h;
    h.place_grains = [&](dem::System& dem) {
        dem.remove_particles([](std::size_t) { return true; });
        for (const auto& g : grains) {
            const std::size_t i = dem.add_particle(g.x, 0.5 * g.d, 0);
            dem.particles().fixed[i] = 1;
            snapshot_id[dem.particles().id[i]] = g.id;
        }
    };
    h.after_step = [&](const app::CoupledStep& st) {
        if (st.time < t_next) return true;
        t_next = st.time + o.window;
        const auto& p = st.dem.particles();
        for (std::size_t i = 0; i < p.size(); ++i) r.force[snapshot_id.at(p.id[i])] = st.force[i];
        r.q = st.state.q_loss, r.q0 = st.state.q0, r.time = st.time, r.steps = st.step;
        if (!prev.empty()) {
            double mean = 0, change = 0;
            for (auto& [id, F] : r.force) mean += F.norm() / double(r.force.size()), change = std::max(change, (F - prev[id]).norm());
            if (change <= o.tolerance * mean && std::abs(r.q - q_prev) <= o.tolerance * std::abs(r.q)) {
                r.steady = true;
                return false;
            }
        }
        prev = r.force, q_prev = r.q;
        return true;
    };
    app::RunOptions opt;
    opt.out_dir = out_dir, opt.progress = false, opt.verbose = false;
    std::filesystem::create_directories(out_dir);
    app::run_case(c, opt, h);
    return r;
}

// The resolved side of an earlier comparison (its mouth.csv loads by id, its mouth.json Q), so
// the unresolved side can be rerun under other settings without the resolved cost.
MouthRun read_resolved(const std::string& dir, const std::vector<SnapshotGrain>& grains) {
    std::ifstream js(dir + "/mouth.json"), in(dir + "/mouth.csv");
    if (!js || !in)
        throw InputError("compare-drag: --resolved-from '" + dir +
                         "' holds no mouth.json and mouth.csv; give the --out folder of an earlier "
                         "comparison of the same grains");
    const auto j = nlohmann::json::parse(js)["resolved"];
    MouthRun r;
    r.q = j.at("q_m3_s").get<double>(), r.q0 = j.at("q0_m3_s").get<double>();
    r.time = j.at("time_s").get<double>(), r.steps = j.at("steps").get<long long>();
    r.steady = j.at("steady").get<bool>();
    std::string line;
    std::getline(in, line);  // id,d_m,d_over_h,wall_gap_over_d,x_m,y_m,z_m,Fr_x,Fr_y,Fr_z,…
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string cell;
        std::vector<double> v;
        while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
        if (v.size() >= 10) r.force[(long long)v[0]] = Vec3(v[7], v[8], v[9]);
    }
    for (const auto& g : grains)
        if (!r.force.count(g.id))
            throw InputError(
                fmt::format("compare-drag: --resolved-from '{}' has no grain {} of this sample: "
                            "it compared another snapshot (check --grains-csv and --time)",
                            dir, g.id));
    return r;
}

}  // namespace

int run_mouth(const MouthOptions& o) {
    if (o.resolved_case.empty() || o.unresolved_case.empty() || o.grains_csv.empty())
        throw InputError("compare-drag: a mouth comparison needs --case (resolved), --unresolved-case and --grains-csv");
    double t_used = 0;
    const auto grains = read_snapshot(o.grains_csv, o.time, t_used);
    spdlog::info("compare-drag: {} grains of {} at t = {:.4g} s, frozen in {} and {}", grains.size(), o.grains_csv, t_used,
                 o.resolved_case, o.unresolved_case);
    geometry::Scene scene;
    MouthRun r;
    if (o.resolved_from.empty()) {
        r = run_frozen(o.resolved_case, o.resolved_sets, grains, o, o.out + "/resolved", &scene);
    } else {
        r = read_resolved(o.resolved_from, grains);
        scene = geometry::build_scene(config::Case::load(o.resolved_case, o.resolved_sets));
    }
    spdlog::info("compare-drag: resolved: {} steps, t = {:.4g} s, Q/Q0 = {:.4f}{}", r.steps, r.time, r.q / r.q0,
                 r.steady ? "" : " (NOT steady by compare-drag's --hold-time)");
    const MouthRun u = run_frozen(o.unresolved_case, o.unresolved_sets, grains, o, o.out + "/unresolved", nullptr);
    spdlog::info("compare-drag: unresolved: {} steps, t = {:.4g} s, Q/Q0 = {:.4f}{}", u.steps, u.time, u.q / u.q0,
                 u.steady ? "" : " (NOT steady by compare-drag's --hold-time)");
    std::ofstream csv(o.out + "/mouth.csv");
    csv << "id,d_m,d_over_h,wall_gap_over_d,x_m,y_m,z_m,Fr_x,Fr_y,Fr_z,Fr,Fu_x,Fu_y,Fu_z,Fu,ratio,cosine\n";
    double sum_ratio = 0, sum_cos = 0;
    int n = 0;
    for (const auto& g : grains) {
        const Vec3 a = r.force.at(g.id), b = u.force.at(g.id);
        const double gap = -scene.fluid->sdf(g.x) - 0.5 * g.d;
        const double ratio = a.norm() > 0 ? b.norm() / a.norm() : 0.0;
        const double cosine = a.norm() > 0 && b.norm() > 0 ? a.dot(b) / (a.norm() * b.norm()) : 0.0;
        csv << fmt::format("{},{:.6g},{:.4f},{:.4f},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.5f},{:.5f}\n",
                           g.id, g.d, scene.aperture > 0 ? g.d / scene.aperture : 0.0, gap / g.d, g.x[0], g.x[1],
                           g.x[2], a[0], a[1], a[2], a.norm(), b[0], b[1], b[2], b.norm(), ratio, cosine);
        sum_ratio += ratio, sum_cos += cosine, ++n;
    }
    nlohmann::json s = {{"grains_csv", o.grains_csv},
                        {"snapshot_time_s", t_used},
                        {"grains", n},
                        {"resolved", {{"case", o.resolved_case}, {"q_m3_s", r.q}, {"q0_m3_s", r.q0}, {"q_over_q0", r.q / r.q0},
                                      {"steps", r.steps}, {"time_s", r.time}, {"steady", r.steady}}},
                        {"unresolved", {{"case", o.unresolved_case}, {"q_m3_s", u.q}, {"q0_m3_s", u.q0}, {"q_over_q0", u.q / u.q0},
                                        {"steps", u.steps}, {"time_s", u.time}, {"steady", u.steady}}},
                        {"mean_ratio", n ? sum_ratio / n : 0.0},
                        {"mean_cosine", n ? sum_cos / n : 0.0},
                        {"conductance_ratio", (u.q / u.q0) / (r.q / r.q0)}};
    std::ofstream(o.out + "/mouth.json") << s.dump(2) << "\n";
    spdlog::info("compare-drag: mean |F_u|/|F_r| {:.3f}, mean cosine {:.3f}, (Q/Q0)_u / (Q/Q0)_r = {:.3f}; wrote {}/mouth.csv, mouth.json",
                 s["mean_ratio"].get<double>(), s["mean_cosine"].get<double>(), s["conductance_ratio"].get<double>(), o.out);
    return 0;
}

}  // namespace bridgelb::validation::closure
