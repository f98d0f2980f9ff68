// modes-same-clean-flow: the three modes with a fluid run one fluid solver. The mouth-comparison
// case (cases/mouth-comparison/resolved.toml: the wellbore wall around the 3 mm fracture mouth,
// the study's power-law mud, a 90 Pa drive) with its grains left out (no [dem.insert], no
// injection) is run through `bridgelb run` three times, with simulation.mode = "fluid",
// "resolved" and "unresolved", and the clean-mud loss rate Q through the fracture outlet
// (y_max) at the end is compared. With no grains the resolved coupler's forcing is empty and the
// unresolved coupler's porous formulation has ε = 1, K = 0, so all three are the same lattice
// Boltzmann equation: they must agree to round-off (here 1e-10 relative), which the separate
// porous fluid of the unresolved mode did not (it passed 52 % of the resolved Q0 on this
// geometry, at 4 cells across the mouth, and ignored the walls in the mud's shear rate).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridgelb/app/run.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

validation::Result modes_same_clean_flow() {
    const std::string source =
        std::string(BRIDGELB_SOURCE_DIR) + "/cases/mouth-comparison/resolved.toml";
    auto tbl = toml::parse_file(source);
    if (auto* dem = tbl["dem"].as_table()) dem->erase("insert");
    std::string dir = validation::output_dir();
    if (dir.empty())
        dir = (std::filesystem::temp_directory_path() / "bridgelb-modes-same-clean-flow").string();
    std::filesystem::create_directories(dir);
    const std::string file = dir + "/mouth-clean.toml";
    {
        std::ofstream os(file);
        os << "# cases/mouth-comparison/resolved.toml without its grains (written by "
              "modes-same-clean-flow)\n"
           << tbl << "\n";
    }
    const double end_time = 0.01;  // 240 steps: the mud is well on its way through the mouth
    nlohmann::json rows = nlohmann::json::object();
    double q[3] = {0, 0, 0};
    const char* modes[3] = {"fluid", "resolved", "unresolved"};
    for (int k = 0; k < 3; ++k) {
        app::RunOptions opt;
        opt.out_dir = dir + "/" + modes[k];
        opt.progress = false;
        std::filesystem::create_directories(opt.out_dir);
        const int rc = app::run_case_file(file,
                                          {std::string("simulation.mode=") + modes[k],
                                           fmt::format("simulation.end_time={}", end_time),
                                           "output.vtk=false", "dem.inject.enabled=false"},
                                          opt);
        if (rc != 0)
            throw RunError(
                fmt::format("modes-same-clean-flow: the {} run exited {}", modes[k], rc));
        std::ifstream in(opt.out_dir + "/mouth-resolved_summary.json");
        const auto j = nlohmann::json::parse(in);
        q[k] = j.at("outflow_m3_s").at("y_max").get<double>();
        rows[modes[k]] = {{"q_fracture_outlet_m3_s", q[k]}, {"steps", j.value("steps", 0LL)}};
    }
    double worst = 0;
    for (int k = 1; k < 3; ++k) worst = std::max(worst, std::abs(q[k] - q[0]) / std::abs(q[0]));
    auto r = validation::compare(
        "modes-same-clean-flow",
        "largest relative difference of the clean-mud loss rate through the fracture outlet "
        "(mouth-comparison geometry, no grains, t = 0.01 s) of the resolved and unresolved "
        "modes from the fluid mode",
        worst, 0.0, 1e-10,
        "the three modes step one lattice Boltzmann equation (lbm::Fluid): equal to round-off");
    r.rel_error = worst;
    r.pass = std::isfinite(worst) && worst <= 1e-10 && q[0] > 0;
    r.extra["by_mode"] = rows;
    fmt::print(stderr,
               "modes-same-clean-flow: Q = {:.12e} (fluid), {:.12e} (resolved), {:.12e} "
               "(unresolved) m³/s\n",
               q[0], q[1], q[2]);
    return r;
}

BRIDGELB_VALIDATION(
    "modes-same-clean-flow",
    "fluid, resolved and unresolved modes give the same clean-mud loss rate on the mouth geometry",
    modes_same_clean_flow);
}  // namespace
