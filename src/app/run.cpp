#include "bridgelb/app/run.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/app/run_dem.hpp"
#include "bridgelb/app/run_fluid.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/heat.hpp"
#include "bridgelb/coupling/setup.hpp"
#include "bridgelb/geometry/voxelise.hpp"
#include "bridgelb/parallel/comm.hpp"

namespace bridgelb::app {
namespace {

// Checks that hold for every mode; returns the converter.
units::Converter checked_converter(const coupling::LatticeSetup& s) {
    units::Converter conv(s.converter_input);
    conv.check_stability(s.limits);
    return conv;
}

std::string prepare_out_dir(const config::Case& c, const std::string& requested) {
    std::string dir = requested;
    if (dir.empty()) dir = c.str("output.folder");
    if (dir.empty()) dir = "out/" + c.str("simulation.name");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::string probe = dir + "/.bridgelb-write-test";
    FILE* f = ec ? nullptr : std::fopen(probe.c_str(), "w");
    if (!f)
        throw InputError(fmt::format(
            "output folder '{}' is not writable{}: choose another with --out or output.folder", dir,
            ec ? " (" + ec.message() + ")" : ""));
    std::fclose(f);
    std::filesystem::remove(probe, ec);
    return dir;
}

// The [study] keys judge a fracture's loss monitor, which only the coupled loop has.
void refuse_study_keys_outside_coupled(const config::Case& c) {
    const std::string mode = c.str("simulation.mode");
    if (!coupling::has_coupler(mode))
        refuse_study_keys(c, fmt::format("simulation.mode = \"{}\" has no loss monitor (only the "
                                         "coupled modes, resolved and unresolved, do)",
                                         mode));
}

// lattice.precision = "single" (FP32 storage) where it is wired and validated: the fluid mode
// on one rank. Elsewhere it is refused, never silently run in double.
void refuse_unsupported_precision(const config::Case& c) {
    if (c.str("lattice.precision") != "single") return;
    const std::string mode = c.str("simulation.mode");
    if (mode != "fluid")
        c.fail(
            "lattice.precision",
            fmt::format("\"single\" (FP32 storage) runs simulation.mode = \"fluid\" only; \"{}\" "
                        "couples the fluid in double (its IB and drag exchanges are not validated "
                        "in FP32): "
                        "set lattice.precision = \"double\"",
                        mode));
    if (c.flag("thermal.enabled"))
        c.fail("lattice.precision",
               "\"single\" (FP32 storage) is not coupled to the mud's temperature "
               "(thermal.enabled = true): set lattice.precision = \"double\"");
}

}  // namespace

// [thermal] keys that would have no effect: the whole section in a dry DEM run (no mud), the
// rest of it while thermal.enabled = false.
void refuse_idle_thermal_keys(const config::Case& c) {
    if (c.str("simulation.mode") == "dem" && c.flag("thermal.enabled"))
        c.fail("thermal.enabled", "a dry DEM run (simulation.mode = \"dem\") has no mud to carry a temperature; use "
                                  "a lattice mode (fluid, resolved, unresolved) or remove it");
    if (!c.flag("thermal.enabled")) coupling::refuse_unused_thermal_keys(c);
}

int check_case_file(const std::string& file, const std::vector<std::string>& overrides) {
    auto c = config::Case::load(file, overrides);
    refuse_study_keys_outside_coupled(c);
    refuse_idle_thermal_keys(c);
    refuse_unsupported_precision(c);
    if (c.str("simulation.mode") == "dem") return check_dem_case(c);  // dry: no lattice
    auto setup = coupling::lattice_setup(c);
    units::Converter conv(setup.converter_input);
    std::cout << fmt::format("case {}: mode {}\n", file, c.str("simulation.mode"))
              << coupling::describe(setup, conv);
    conv.check_stability(setup.limits);
    auto vox = geometry::voxelise(*setup.scene.fluid, setup.origin, conv.dx(), setup.nx, setup.ny,
                                  setup.nz);
    std::cout << fmt::format("  fluid cells: {} of {} ({} wall links)\n", vox.fluid_cells,
                             (long long)setup.nx * setup.ny * setup.nz, vox.links.size());
    if (auto map = coupling::mud_on_lattice(setup, conv)) std::cout << rheology::format(*map);
    if (c.flag("thermal.enabled")) std::cout << coupling::describe_thermal(coupling::thermal_params(c, setup, conv));
    const std::string mode = c.str("simulation.mode");
    if (coupling::has_coupler(mode)) check_coupled_case(c, setup, conv);
    std::cout << "check: ok\n";
    return 0;
}

int run_case_file(const std::string& file, const std::vector<std::string>& overrides,
                  RunOptions opt) {
    return run_case(config::Case::load(file, overrides), std::move(opt));
}

int run_case(const config::Case& c, RunOptions opt, const CoupledHooks& hooks) {
    const std::string mode = c.str("simulation.mode");
    // Every mode runs on MPI ranks: the lattice decomposed, the grains divided (dem) or every
    // rank holding them all (the coupled modes; docs/user-guide.md, "MPI").
    refuse_study_keys_outside_coupled(c);
    refuse_idle_thermal_keys(c);
    refuse_unsupported_precision(c);
    if (opt.divide_grains && parallel::size() < 2)
        throw InputError(
            "--grains divided divides the grains between MPI ranks: run under mpirun -np N with "
            "N ≥ 2, or leave --grains out");
    if (opt.divide_grains && mode == "fluid")
        throw InputError(
            "--grains divided: simulation.mode = \"fluid\" has no grains; leave "
            "--grains out");
    if (mode == "dem") {  // the dry DEM always divides its grains between the ranks
        opt.out_dir = prepare_out_dir(c, opt.out_dir);
        return run_dem_case(c, opt, hooks.dem_finished);
    }
    auto setup = coupling::lattice_setup(c);
    auto conv = checked_converter(setup);
    opt.out_dir = prepare_out_dir(c, opt.out_dir);
    if (mode == "fluid") return run_fluid_case(c, setup, conv, opt);
    if (coupling::has_coupler(mode)) return run_coupled_case(c, setup, conv, opt, hooks);
    throw InputError(fmt::format("simulation.mode = \"{}\" cannot run in this build yet", mode));
}

}  // namespace bridgelb::app
