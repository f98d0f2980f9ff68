// Case-file keys of the simulation core: what to run, the geometry, the lattice, the fluid,
// the boundary faces and the output. Other modules add their own sections.
#include "bridgelb/config/schema.hpp"

namespace bridgelb::config {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void add_face(Schema& s, const std::string& face) {
    const std::string p = "boundary." + face;
    s.add(string_key(p + ".type", "condition on the " + face + " face of the domain box",
                     "wall", {"wall", "periodic", "velocity", "pressure"}));
    s.add(real_key(p + ".pressure", "Pa", "gauge pressure held on a pressure face", 0.0));
    s.add(vec3_key(p + ".velocity", "m/s", "velocity imposed on a velocity face (mean velocity for a developed profile)",
                   std::vector<double>{0, 0, 0}));
    s.add(string_key(p + ".profile", "velocity face profile: uniform, or developed (parabolic over the face's fluid cells)",
                     "uniform", {"uniform", "developed"}));
    s.add(real_key(p + ".temperature", "K",
                   "thermal.enabled: this face's temperature: a wall face's (default thermal.wall_temperature), or that "
                   "of the mud entering through a pressure or velocity face (default thermal.inflow_temperature)",
                   std::nullopt, 0, kInf));
}

void add_core_keys(Schema& s) {
    s.add(string_key("simulation.name", "run name, used for output file names", "run"));
    s.add(string_key("simulation.mode", "what to simulate", "fluid",
                     {"fluid", "dem", "resolved", "unresolved"}));
    s.add(real_key("simulation.end_time", "s", "simulated time to reach (0: use simulation.steps)", 0.0, 0.0, kInf));
    s.add(int_key("simulation.steps", "fluid steps to run when end_time is 0", 1000, 0, 1e12));
    s.add(real_key("simulation.steady_tolerance", "1",
                   "stop early when the relative change of the mean velocity per output interval falls below this (0: never)",
                   0.0, 0.0, 1.0));
    s.add(int_key("simulation.progress_interval", "steps between progress-line updates", 100, 1, 1e9));

    s.add(string_key("geometry.shape", "flow domain: the reference wellbore (pipe + axial fracture), a slot, a pipe, a box, "
                     "or the inside of a closed surface from geometry.surface_file",
                     "wellbore", {"wellbore", "slot", "pipe", "box", "surface"}));
    s.add(real_key("geometry.pipe_diameter", "m", "wellbore / pipe diameter (Lee et al. 2022: 25.4 mm)", 25.4e-3, 0, kInf));
    s.add(real_key("geometry.pipe_length", "m", "wellbore / pipe length along x (Lee et al. 2022: 368.3 mm)", 368.3e-3, 0, kInf));
    s.add(real_key("geometry.fracture_length", "m", "fracture length along the pipe axis (Lee et al. 2022: 342.9 mm)", 342.9e-3, 0, kInf));
    s.add(real_key("geometry.fracture_height", "m", "fracture extent beyond the pipe wall, along +y (Lee et al. 2022: 25.4 mm)", 25.4e-3, 0, kInf));
    s.add(real_key("geometry.aperture", "m", "fracture or slot aperture, along z (Lee et al. 2022: 3 mm)", 3e-3, 0, kInf));
    s.add(real_key("geometry.aperture_tip", "m",
                   "tapered fracture (wellbore, slot): aperture at the tip, fracture_height (slot_height) beyond the mouth, "
                   "in (0, aperture] (default: geometry.aperture, parallel plates)",
                   std::nullopt, 0, kInf));
    s.add(string_key("geometry.taper", "profile of a tapered fracture's aperture from the mouth to the tip (needs geometry.aperture_tip)",
                     "linear", {"linear", "elliptic"}));
    s.add(string_key("geometry.roughness",
                     "fracture faces (wellbore, slot): smooth, each displaced by a self-affine height field (spectral synthesis), "
                     "or by height maps from CSV files",
                     "none", {"none", "self_affine", "file"}));
    s.add(string_key("geometry.roughness_file_upper", "roughness = \"file\": CSV height map of the upper face (m; rows along the depth, "
                     "columns along x, spacing geometry.roughness_cell; relative to the case file)", ""));
    s.add(string_key("geometry.roughness_file_lower", "roughness = \"file\": CSV height map of the lower face (as the upper)", ""));
    s.add(real_key("geometry.roughness_rms", "m", "RMS height of each rough face", 0.0, 0, kInf));
    s.add(real_key("geometry.hurst", "1", "Hurst exponent H of the rough faces' self-affine spectrum", 0.8, 0, 1));
    s.add(real_key("geometry.roughness_length", "m", "roll-off (correlation) wavelength of the rough faces", 0.0, 0, kInf));
    s.add(real_key("geometry.roughness_min_wavelength", "m", "shortest wavelength of the rough faces (0: two grid cells)",
                   0.0, 0, kInf));
    s.add(real_key("geometry.roughness_cell", "m", "grid spacing of the rough faces' height fields (0: roughness_length/16)",
                   0.0, 0, kInf));
    s.add(int_key("geometry.roughness_seed", "seed of the rough faces (upper: seed, lower: seed + 1)", 1, 0, 1e18));
    s.add(real_key("geometry.slot_length", "m", "slot shape: length along x", 10e-3, 0, kInf));
    s.add(real_key("geometry.slot_height", "m", "slot shape: extent along y", 10e-3, 0, kInf));
    s.add(string_key("geometry.surface_file",
                     "closed triangulated surface (STL, binary or ASCII; VTK XML PolyData .vtp; relative to the case file): "
                     "the fluid for shape = \"surface\", else combined with the shape by geometry.surface_operation", ""));
    s.add(string_key("geometry.surface_operation",
                     "how the surface's inside combines with a primitive shape's fluid: added to it (union) or taken out of "
                     "it as solid (difference); needs geometry.surface_file and a shape other than \"surface\"",
                     "union", {"union", "difference"}));
    s.add(real_key("geometry.surface_scale", "m/unit", "metres per unit of the surface file's coordinates (1e-3: a file in mm)",
                   1.0, 0, kInf));
    s.add(vec3_key("geometry.surface_offset", "m", "moves the surface (after scaling) in the geometry frame",
                   std::vector<double>{0, 0, 0}));
    s.add(vec3_key("geometry.domain_min", "m", "lower corner of the simulated box (default: the shape's bounds)", std::nullopt));
    s.add(vec3_key("geometry.domain_max", "m", "upper corner of the simulated box (default: the shape's bounds)", std::nullopt));
    s.add(vec3_key("geometry.gravity", "m/s²",
                   "gravity in the geometry frame (pipe axis x, fracture along +y, aperture along z); sets the well's orientation",
                   std::vector<double>{0, 0, 0}));

    s.add(real_key("lattice.dx", "m", "lattice spacing (0: from lattice.cells_across)", 0.0, 0.0, kInf));
    s.add(int_key("lattice.cells_across", "cells across lattice.across_length (used when lattice.dx is 0)", 12, 1, 1e5));
    s.add(string_key("lattice.across", "which length lattice.cells_across resolves", "aperture",
                     {"aperture", "pipe_diameter"}));
    s.add(real_key("lattice.tau", "1", "target relaxation time; dt follows from it (0: use lattice.u_lattice)", 0.0, 0.0, kInf));
    s.add(real_key("lattice.u_lattice", "1", "target lattice velocity of fluid.velocity_scale; dt follows (0: use lattice.tau)",
                   0.0, 0.0, 1.0));
    s.add(real_key("lattice.max_mach", "1", "largest Mach number accepted", 0.1, 0.0, 0.5));
    s.add(real_key("lattice.tau_min", "1", "smallest relaxation time accepted", 0.505, 0.5, 10));
    s.add(real_key("lattice.tau_max", "1", "largest relaxation time accepted", 10.0, 0.5, 1000));
    s.add(string_key("lattice.collision", "collision operator", "trt", {"bgk", "trt"}));
    s.add(real_key("lattice.trt_magic", "1", "TRT magic parameter Λ (3/16 makes halfway bounce-back exact for Poiseuille)",
                   3.0 / 16.0, 0.0, 10.0));
    s.add(string_key("lattice.walls", "wall scheme for curved walls", "bouzidi", {"halfway", "bouzidi"}));
    s.add(string_key(
        "lattice.precision",
        "storage of the populations: double (FP64) or single (FP32, kept as deviations from the "
        "rest equilibrium; simulation.mode = \"fluid\" without [thermal], on any rank count)",
        "double", {"double", "single"}));

    Key rho = positive_key("fluid.density", "kg/m³", "fluid density (Lee et al. 2022: 2000)", std::nullopt);
    rho.required = true;
    s.add(rho);
    s.add(positive_key("fluid.viscosity", "Pa·s", "dynamic viscosity (Newtonian; reference value for τ otherwise)", 1e-3));
    s.add(positive_key("fluid.velocity_scale", "m/s", "characteristic velocity U for dt, Ma and Re", 0.01));
    s.add(vec3_key("fluid.body_force", "N/m³", "uniform body-force density driving the flow (besides gravity)",
                   std::vector<double>{0, 0, 0}));
    s.add(real_key("fluid.max_lattice_velocity", "1", "a run whose lattice speed exceeds this stops as diverging", 0.3, 0.0, 1.0));

    for (auto f : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) add_face(s, f);

    s.add(real_key("output.interval", "s", "simulated time between output frames (0: use output.every)", 0.0, 0.0, kInf));
    s.add(int_key("output.every", "steps between output frames when output.interval is 0 (0: only the last)", 0, 0, 1e12));
    s.add(string_key("output.folder", "output folder (overridden by --out; default: out/<simulation.name>)", ""));
    s.add(bool_key(
        "output.vtk",
        "write the fluid frames (VTK image data, NAME_fluid_STEP.vti), every output.interval",
        true));
    // The grains' own outputs (coupled modes), each with its switch and interval.
    s.add(bool_key("output.particles",
                   "resolved / unresolved: write the grain frames (NAME_grains_STEP.vtp), every "
                   "output.particle_interval",
                   true));
    s.add(
        real_key("output.particle_interval", "s",
                 "simulated time between grain frames (0: coupling.particle_interval if set, else "
                 "the fluid frames' output.interval / output.every)",
                 0.0, 0.0, kInf));
    s.add(bool_key("output.contacts",
                   "resolved / unresolved: write the contact network with each grain frame "
                   "(NAME_contacts_STEP.vtp: lines between grain centres with their normal and "
                   "tangential force, cohesive flag and bridge)",
                   true));
    s.add(bool_key("output.grains_csv",
                   "resolved / unresolved: write the per-grain rows of NAME_grains.csv (id, time, "
                   "hydrodynamic force, position, diameter; with [thermal] the temperature T_K), "
                   "every output.grains_csv_interval",
                   true));
    s.add(real_key("output.grains_csv_interval", "s",
                   "simulated time between the rows of NAME_grains.csv (0: with the grain frames)",
                   0.0, 0.0, kInf));
}

}  // namespace

BRIDGELB_SCHEMA(add_core_keys);

}  // namespace bridgelb::config
