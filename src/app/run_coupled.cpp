#include "bridgelb/app/run_coupled.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <optional>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/app/progress.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/output.hpp"
#include "bridgelb/dem/setup.hpp"
#include "bridgelb/io/pvd.hpp"
#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/study/fields.hpp"
#include "bridgelb/study/monitors.hpp"
#include "bridgelb/study/slot_frame.hpp"
#include "bridgelb/study/snapshot.hpp"
#include "bridgelb/version.hpp"

namespace bridgelb::app {
namespace {

// Grain/mud density ratios the coupled modes accept. Below 0.3 the explicit IB update of a
// light grain is unstable even with the enclosed-fluid momentum (Breugem 2012, §4; Schwarz et
// al. 2015); above 10 the grains are effectively ballistic and the DEM step, not the coupling,
// should be validated for the case.
constexpr double kDensityRatioMin = 0.3, kDensityRatioMax = 10.0;
// Random close packing of spheres (Scott & Kilgour 1969, J. Phys. D 2:863): a stream or an
// insertion denser than this cannot be built without overlaps.
constexpr double kPackingLimit = 0.64;

// Everything the run derives from the case before the first step.
struct Prepared {
    dem::CaseSetup dem;
    double d_min = 0, d_max = 0;
    std::array<std::string, 6> face_type;
    int loss_face = 3;
    int substeps = 1;
    Vec3 box_lo, box_hi;    ///< lattice box, m
    double y_mouth = 0;     ///< y of the fracture mouth (m)
    double aperture = 0;
    double pipe_radius = 0; ///< wellbore radius (m); 0 for the other shapes
    bool has_fracture = false;  ///< wellbore and slot shapes
    geometry::ShapePtr walls;   ///< the grains' wall surface: the scene opened through the open faces
    study::SlotFrame frame;     ///< the fracture as the study monitors see it
    /// Is a grain centre in the fracture (past the wellbore wall)?
    bool in_fracture(const Vec3& x) const {
        if (!has_fracture) return false;
        if (pipe_radius > 0) return x.y() * x.y() + x.z() * x.z() >= pipe_radius * pipe_radius;
        return true;
    }
};

int face_index(const std::string& name) {
    for (int f = 0; f < 6; ++f)
        if (name == coupling::kFaceNames[f]) return f;
    return -1;
}

bool open_face(const std::string& type) { return type == "pressure" || type == "velocity"; }

// Signed distance to the walls the grains see: the scene's surface and the domain-box planes
// of wall faces (sdf < 0 in the open).
double wall_sdf(const Prepared& p, const Vec3& x) {
    double d = p.walls->sdf(x);
    for (int f = 0; f < 6; ++f) {
        if (p.face_type[f] != "wall") continue;
        const int a = f / 2;
        d = std::max(d, (f % 2) ? x[a] - p.box_hi[a] : p.box_lo[a] - x[a]);
    }
    return d;
}

geometry::WellboreDims wellbore_dims(const config::Case& c) {
    geometry::WellboreDims d;
    d.pipe_diameter = c.real("geometry.pipe_diameter"), d.pipe_length = c.real("geometry.pipe_length");
    d.fracture_length = c.real("geometry.fracture_length"), d.fracture_height = c.real("geometry.fracture_height");
    d.aperture = c.real("geometry.aperture");
    return d;
}

// The fracture in the study's frame. Shapes without one get a frame beyond the box (every
// grain then counts as in the wellbore) of nominal size, so the loss monitor still runs.
study::SlotFrame slot_frame(const config::Case& c, const coupling::LatticeSetup& s, const Vec3& box_hi, double dx) {
    if (s.scene.kind == "wellbore") return study::wellbore_slot_frame(wellbore_dims(c));
    study::SlotFrame f;
    if (s.scene.kind == "slot") {
        const double L = c.real("geometry.slot_length");
        f.mouth = Vec3(L / 2, 0, 0), f.aperture = s.scene.aperture, f.length = c.real("geometry.slot_height"), f.width = L;
        return f;
    }
    f.mouth = Vec3(0, box_hi.y() + 1.0, 0), f.aperture = f.length = f.width = dx;
    return f;
}

// The scene's shape closes the pipe and the fracture at their ends, which for the fluid lie
// on the box faces. Grains must pass through the open (pressure/velocity) faces, so their
// walls are the same shape lengthened by `e` through each open face (the cap then lies
// beyond the box, where grains have already been removed).
geometry::ShapePtr opened_scene(const config::Case& c, const coupling::LatticeSetup& s, const std::array<std::string, 6>& type,
                                double e, const Vec3& dom_lo, const Vec3& dom_hi) {
    auto open = [&](int f) { return open_face(type[f]); };
    const std::string kind = s.scene.kind;
    if (kind == "wellbore") {
        geometry::WellboreDims d = wellbore_dims(c);
        const double ex = (open(0) || open(1)) ? e : 0.0;
        d.pipe_length += 2 * ex;
        if (open(3)) d.fracture_height += e;
        return geometry::make_transform(geometry::make_wellbore(d), Eigen::Matrix3d::Identity(), Vec3(-ex, 0, 0));
    }
    if (kind == "pipe") {
        const double ex = (open(0) || open(1)) ? e : 0.0;
        return geometry::make_cylinder(Vec3(-ex, 0, 0), Vec3(1, 0, 0), c.real("geometry.pipe_diameter") / 2,
                                       c.real("geometry.pipe_length") + 2 * ex);
    }
    // slot and box: axis-aligned boxes, widened through their open faces, and through the
    // faces that lie on a "wall" face of the domain, whose plane the driver adds as a wall of
    // its own (otherwise a grain on such a face would be pushed by both, at twice the stiffness)
    Vec3 lo, hi;
    s.scene.fluid->bounds(lo, hi);
    const double tol = 1e-9 * (dom_hi - dom_lo).norm();
    for (int f = 0; f < 6; ++f) {
        const int a = f / 2;
        const double bound = f % 2 ? hi[a] : lo[a], dom = f % 2 ? dom_hi[a] : dom_lo[a];
        const bool on_wall_face = type[f] == "wall" && std::abs(bound - dom) < tol;
        if (open(f) || on_wall_face) (f % 2 ? hi : lo)[a] += (f % 2 ? e : -e);
    }
    return geometry::make_box(lo, hi);
}

Prepared prepare(const config::Case& c, const coupling::LatticeSetup& s, const units::Converter& conv) {
    Prepared p;
    p.box_lo = s.origin;
    p.box_hi = s.origin + Vec3(s.nx, s.ny, s.nz) * conv.dx();
    for (int f = 0; f < 6; ++f) p.face_type[f] = c.str(std::string("boundary.") + coupling::kFaceNames[f] + ".type");

    // An outlet: grains and mud must be able to leave, or the domain fills and the run means nothing.
    bool any_pressure = false;
    for (auto& t : p.face_type) any_pressure |= t == "pressure";
    if (!any_pressure)
        c.fail("boundary.x_max.type",
               "a coupled run needs an outlet (a face with type = \"pressure\"), and this geometry has none: give the "
               "fracture outlet (boundary.y_max for the wellbore) or the pipe outlet a pressure");
    const std::string lf = c.str("coupling.loss_face");
    if (lf == "auto") {
        if (s.scene.kind != "wellbore" && s.scene.kind != "slot")
            c.fail("coupling.loss_face", fmt::format("\"auto\" means y_max only for the wellbore and slot shapes; name the "
                                                     "loss face of geometry.shape = \"{}\"",
                                                     s.scene.kind));
        p.loss_face = 3;
    } else {
        p.loss_face = face_index(lf);
    }
    if (!open_face(p.face_type[p.loss_face]))
        c.fail("coupling.loss_face", fmt::format("the loss face {} is a \"{}\" face; make it a pressure outlet or choose "
                                                 "another face",
                                                 coupling::kFaceNames[p.loss_face], p.face_type[p.loss_face]));

    p.frame = slot_frame(c, s, p.box_hi, conv.dx());
    p.aperture = s.scene.aperture;
    p.has_fracture = s.scene.kind == "wellbore" || s.scene.kind == "slot";
    if (s.scene.kind == "wellbore") {
        p.pipe_radius = s.scene.pipe_diameter / 2;
        p.y_mouth = std::sqrt(p.pipe_radius * p.pipe_radius - p.aperture * p.aperture / 4);
    } else {
        p.y_mouth = s.scene.lo.y();
    }

    // Densities: the IB coupling's stable range.
    const double rho_f = c.real("fluid.density");
    for (std::size_t k = 0; k < c.count("dem.species"); ++k) {
        const std::string key = fmt::format("dem.species[{}].density", k);
        const double ratio = c.real(key) / rho_f;
        if (ratio < kDensityRatioMin || ratio > kDensityRatioMax)
            c.fail(key, fmt::format("species '{}' has ρ_p/ρ_f = {:.4g}/{:.4g} = {:.3g}, outside the coupled modes' range "
                                    "[{:g}, {:g}]: check the units (kg/m³) of the grain and fluid.density",
                                    c.str(fmt::format("dem.species[{}].name", k)), c.real(key), rho_f, ratio,
                                    kDensityRatioMin, kDensityRatioMax));
    }
    // Concentrations above random close packing.
    if (c.flag("dem.inject.enabled") && c.real("dem.inject.concentration") > kPackingLimit)
        c.fail("dem.inject.concentration",
               fmt::format("{:g} is above the random close packing of spheres ({:g}): a stream that dense cannot be "
                           "injected; real LCM pills are 0.05–0.3 by volume",
                           c.real("dem.inject.concentration"), kPackingLimit));
    if (c.real("dem.insert.volume_fraction") > kPackingLimit)
        c.fail("dem.insert.volume_fraction",
               fmt::format("{:g} is above the random close packing of spheres ({:g}): lower it",
                           c.real("dem.insert.volume_fraction"), kPackingLimit));

    // Grain sizes the run will hold.
    auto psd = dem::read_size_distributions(c);
    std::vector<std::string> used;
    for (const char* sec : {"dem.inject.species", "dem.insert.species"})
        if (c.has(sec))
            for (auto& n : c.strings(sec)) used.push_back(n);
    p.d_min = 1e300, p.d_max = 0;
    std::string smallest;
    for (std::size_t k = 0; k < psd.size(); ++k) {
        const std::string name = c.str(fmt::format("dem.species[{}].name", k));
        if (!used.empty() && std::find(used.begin(), used.end(), name) == used.end()) continue;
        if (psd[k].min_diameter() < p.d_min) p.d_min = psd[k].min_diameter(), smallest = name;
        p.d_max = std::max(p.d_max, psd[k].max_diameter());
    }
    if (p.d_max == 0) p.d_min = 0;
    if (p.aperture > 0 && p.d_min > 0 && p.aperture < p.d_min)
        c.fail("geometry.aperture",
               fmt::format("the aperture {:.4g} mm is smaller than the smallest grain (species '{}', d = {:.4g} mm): no "
                           "grain can enter the fracture, so nothing bridges in it; widen the aperture or add smaller "
                           "grains",
                           p.aperture * 1e3, smallest, p.d_min * 1e3));

    // The DEM: species, laws, the scene's walls, insertion, injector (and its dt check).
    p.dem = dem::setup_from_case(c);
    p.walls = opened_scene(c, s, p.face_type, 4 * std::max(p.d_max, conv.dx()), p.box_lo, p.box_hi);
    if (c.str("dem.walls") == "scene") {
        p.dem.system->set_wall_enabled(0, false);  // the closed scene setup_from_case added
        p.dem.system->add_wall(p.walls);
    }
    for (int f = 0; f < 6; ++f) {
        if (p.face_type[f] != "wall") continue;
        Vec3 n = Vec3::Zero();
        const int a = f / 2;
        n[a] = (f % 2) ? 1 : -1;
        p.dem.system->add_wall(geometry::make_half_space(n, (f % 2) ? p.box_hi[a] : -p.box_lo[a]));
    }
    // Grains placed at an inlet must not overlap a wall: check the corners of the inlet area
    // where the injector puts the centres of the largest grains.
    auto check_inlet = [&](const std::string& sec) {
        Vec3 n = c.vec3(sec + ".direction").normalized();
        Vec3 u = c.vec3(sec + ".axis");
        u = (u - u.dot(n) * n).normalized();
        const Vec3 v = n.cross(u), centre = c.vec3(sec + ".centre");
        const double r = p.d_max / 2, R = c.real(sec + ".radius");
        std::vector<Vec3> pts;
        if (R > 0) {
            for (int k = 0; k < 8; ++k)
                pts.push_back(centre + (R - r) * (std::cos(k * M_PI / 4) * u + std::sin(k * M_PI / 4) * v) + r * n);
        } else {
            const double hu = c.real(sec + ".half_width") - r, hv = c.real(sec + ".half_height") - r;
            for (int a : {-1, 1})
                for (int b : {-1, 1}) pts.push_back(centre + a * hu * u + b * hv * v + r * n);
        }
        for (const Vec3& x : pts) {
            const double d = wall_sdf(p, x);
            if (d > -r)
                c.fail(sec + ".centre",
                       fmt::format("a grain of d = {:.4g} mm injected at the inlet corner ({:.4g}, {:.4g}, {:.4g}) mm would "
                                   "overlap a wall by {:.3g} mm: move {}.centre into the fluid or shrink "
                                   "{}.half_width / half_height (or radius)",
                                   p.d_max * 1e3, x.x() * 1e3, x.y() * 1e3, x.z() * 1e3, (d + r) * 1e3, sec, sec));
        }
    };
    if (c.flag("dem.inject.enabled")) {
        check_inlet("dem.inject");
        for (std::size_t k = 0; k < c.count("dem.inject.inlet"); ++k) check_inlet(fmt::format("dem.inject.inlet[{}]", k));
    }
    const long long sub = c.integer("coupling.substeps");
    p.substeps = sub > 0 ? int(sub) : std::max(1, int(std::ceil(conv.dt() / p.dem.dt * (1 - 1e-12))));
    try {
        if (p.dem.system->particles().size() > 0 || p.d_min > 0) {
            dem::System probe(p.dem.system->params());
            for (auto& sp : p.dem.system->species()) probe.add_particle(Vec3::Zero(), p.d_min / 2, probe.add_species(sp));
            probe.check_time_step(conv.dt() / p.substeps);
        }
    } catch (const InputError& e) {
        c.fail("coupling.substeps", fmt::format("{} DEM substeps of the fluid step {:.4g} s: {}", p.substeps, conv.dt(), e.what()));
    }
    return p;
}

std::string mm(double m) { return fmt::format("{:.3g}", m * 1e3); }

}  // namespace

int check_coupled_case(const config::Case& c, const coupling::LatticeSetup& s, const units::Converter& conv) {
    const std::string mode = c.str("simulation.mode");
    Prepared p = prepare(c, s, conv);
    coupling::CouplerInput in{c, s, conv, *p.dem.system, p.d_min, p.d_max, p.substeps, [&p](const Vec3& x) { return wall_sdf(p, x); }};
    coupling::check_coupler(mode, in);
    std::cout << fmt::format("  grains: d = {} … {} mm ({:.2f} … {:.2f} cells), {} inserted, injection {}\n", mm(p.d_min),
                             mm(p.d_max), p.d_min / conv.dx(), p.d_max / conv.dx(), p.dem.system->particles().size(),
                             p.dem.injectors.empty() ? "off" : fmt::format("on ({} inlet{})", p.dem.injectors.size(),
                                                                          p.dem.injectors.size() > 1 ? "s" : ""));
    std::cout << fmt::format("  DEM: {} substeps of {:.4g} s per fluid step (Rayleigh time {:.4g} s)\n", p.substeps,
                             conv.dt() / p.substeps, p.dem.step.rayleigh);
    std::cout << fmt::format("  loss rate through {}\n", coupling::kFaceNames[p.loss_face]);
    for (int f = 0; f < 6; ++f)
        if (p.face_type[f] == "velocity")
            std::cout << fmt::format("  note: boundary.{}.type = \"velocity\" imposes the flow, so a plug cannot lower the "
                                     "loss rate (Q/Q0 shows transients only) and the flow speeds up in what stays open; "
                                     "a pressure difference lets it fall\n",
                                     coupling::kFaceNames[f]);
    return 0;
}

int run_coupled_case(const config::Case& c, const coupling::LatticeSetup& s, const units::Converter& conv, const RunOptions& opt) {
    const std::string mode = c.str("simulation.mode");
    Checkpointing ck(c, opt, mode);  // validates a --restart file before anything is written
    Prepared p = prepare(c, s, conv);
    dem::System& dem = *p.dem.system;
    coupling::CouplerInput in{c, s, conv, dem, p.d_min, p.d_max, p.substeps, [&p](const Vec3& x) { return wall_sdf(p, x); }};
    auto coupler = coupling::make_coupler(mode, in);
    if ((ck.periodic() || ck.restarting()) && !coupler->can_checkpoint())
        throw InputError(fmt::format("simulation.mode = \"{}\" cannot checkpoint yet: set checkpoint.every_steps = 0 "
                                     "and run without --restart",
                                     mode));

    CoupledState st;
    st.injectors = std::move(p.dem.injectors);
    const std::string name = c.str("simulation.name");
    const double dt = conv.dt();
    const double end_time = c.real("simulation.end_time");
    const long long steps = end_time > 0 ? (long long)std::ceil(end_time / dt) : c.integer("simulation.steps");
    long long every = c.integer("output.every");
    if (c.real("output.interval") > 0) every = std::max(1LL, (long long)std::llround(c.real("output.interval") / dt));
    long long pevery = every;
    if (c.real("coupling.particle_interval") > 0)
        pevery = std::max(1LL, (long long)std::llround(c.real("coupling.particle_interval") / dt));
    const bool vtk = c.flag("output.vtk");
    const double u_limit = c.real("fluid.max_lattice_velocity");
    const long long check_every = c.integer("simulation.progress_interval");
    const double stop_after = c.real("coupling.stop_after_bridge");
    const bool inlet_fluid = c.str("coupling.inlet_velocity") == "fluid";
    const bool rate_follows_fluid = c.str("coupling.inject_rate") == "fluid";
    std::vector<std::vector<Vec3>> inlet_points;  // per injector, for coupling.inject_rate = "fluid"
    for (const auto& inj : st.injectors) inlet_points.push_back(inj.inlet_points());
    dem.set_time(0);
    std::map<std::string, std::string> meta;
    meta["case"] = c.text();
    meta["case_file"] = c.file();
    meta["overrides"] = fmt::format("{}", fmt::join(c.overrides(), " "));
    meta["bridgelb_version"] = std::string(kVersion) + " (" + kGitVersion + ")";
    meta["units"] = "SI: m, s, kg/m^3, Pa (gauge), m/s, N";

    ResumablePvd pvd(opt.out_dir + "/" + name + ".pvd", restored_pvd_entries(ck));
    const std::string csv_path = opt.out_dir + "/" + name + "_loss.csv";
    if (ck.restarting()) keep_csv_rows_upto(csv_path, double(ck.restart_driver().step));
    std::ofstream csv(csv_path, ck.restarting() ? std::ios::app : std::ios::trunc);
    if (!csv) throw RunError("cannot write " + csv_path);
    // The loss rate, Q/Q0, regions and bridges: the study's loss monitor (study/monitors.hpp,
    // Q0 by its pre-arrival rule) on a snapshot of the grains (study/snapshot.hpp).
    study::LossOptions lo;
    lo.fracture_volume = p.frame.volume();
    lo.plug_threshold = c.real("coupling.plug_threshold");
    lo.q0 = c.real("coupling.q0");
    st.loss.emplace(lo);
    study::BridgeOptions bo;
    bo.touch_tolerance = c.real("coupling.bridge_tolerance");
    const double pair_gap = c.real("coupling.bridge_tolerance");
    // After the monitor's columns, the flow out through every other open face (m³/s, > 0 leaving;
    // an inflow is negative): where the mud that reaches the fracture comes from.
    std::vector<int> other_open;
    for (int f = 0; f < 6; ++f)
        if (f != p.loss_face && open_face(p.face_type[f])) other_open.push_back(f);
    if (!ck.restarting()) {
        std::string h = study::LossMonitor::csv_header();
        h.pop_back();  // its newline
        for (int f : other_open) h += fmt::format(",q_{}_m3_s", coupling::kFaceNames[f]);
        csv << "step," << h << "\n";
    }
    if (ck.restarting()) keep_csv_rows_upto(opt.out_dir + "/" + name + "_grains.csv", ck.restart_driver().time_s, 1e-8, 1);
    std::ofstream grains_csv(opt.out_dir + "/" + name + "_grains.csv", ck.restarting() ? std::ios::app : std::ios::trunc);
    if (!ck.restarting()) grains_csv << "id,t_s,fx_N,fy_N,fz_N,x_m,y_m,z_m,d_m\n";

    std::vector<Vec3> fh, th;  // hydrodynamic loads of the last step, per grain
    study::Snapshot snap;
    auto lost = [&] { return st.left[p.loss_face]; };
    auto other_out = [&] {
        long long n = 0;
        for (int f = 0; f < 6; ++f) n += f == p.loss_face ? 0 : st.left[f];
        return n;
    };
    double last_ratio = 1.0;
    auto q_ratio = [&] { return last_ratio; };
    auto region_counts = [&](long long& wellbore, long long& fracture) {
        wellbore = (long long)snap.regions.wellbore, fracture = (long long)(snap.regions.fracture + snap.regions.lost);
    };
    std::vector<double> pressure_buf;  // per monitor sample: the fracture's pressure drop
    std::vector<std::uint8_t> flags_buf;
    auto monitor = [&] {
        snap = study::take_snapshot(p.frame, dem.particles(), dem.contacts(), bo, pair_gap);
        study::LossSample ls;
        ls.t = st.time, ls.q_out = st.q_loss, ls.passed_volume = st.cumulative_loss;
        coupler->fill_pressure(pressure_buf, flags_buf);
        ls.dp = study::fracture_pressure_drop(
            p.frame, study::CellField{s.origin, conv.dx(), s.nx, s.ny, s.nz, pressure_buf, flags_buf});
        study::fill_grain_fields(ls, snap, std::size_t(lost()));
        const study::LossRow& row = st.loss->add(ls);
        if (std::isfinite(row.q_ratio)) last_ratio = row.q_ratio;
        st.q0 = st.loss->q0(), st.q0_fixed = st.loss->q0_frozen();
        if (!st.bridge.formed && std::isfinite(st.loss->first_bridge_time())) {
            st.bridge.formed = true;
            st.bridge.time = st.loss->first_bridge_time();
            st.bridge.distance = st.loss->first_bridge_distance();
            st.bridge.grains = snap.bridges.bridges.empty() ? 0 : snap.bridges.bridges.front().grains;
            st.bridge.q_over_q0 = last_ratio;
        }
        std::string line = study::LossMonitor::csv_row(row);
        line.pop_back();
        for (int f : other_open) line += fmt::format(",{:.9g}", coupler->outflow(f));
        csv << st.step << "," << line << "\n";
        csv.flush();
    };
    auto write_frame = [&](bool fluid, bool particles) {
        if (!vtk) return;
        meta["time [s]"] = fmt::format("{:.9g}", st.time);
        if (fluid) {
            io::ImageData img;
            img.nx = s.nx, img.ny = s.ny, img.nz = s.nz;
            for (int i = 0; i < 3; ++i) img.origin[i] = s.origin[i];
            img.spacing = conv.dx();
            coupler->fill_frame(dem, img);
            img.metadata = meta;
            img.metadata["dx [m]"] = fmt::format("{:.9g}", conv.dx());
            img.metadata["dt [s]"] = fmt::format("{:.9g}", dt);
            const std::string file = fmt::format("{}_fluid_{:08d}.vti", name, st.step);
            io::write_vti(opt.out_dir + "/" + file, img);
            pvd.add(st.time, file, 0);
        }
        if (particles) {
            dem::ExtraPointData extra;
            const std::size_t n = dem.particles().size();
            fh.resize(n, Vec3::Zero()), th.resize(n, Vec3::Zero());
            extra.vectors = {{"hydrodynamic_force [N]", fh}, {"hydrodynamic_torque [N m]", th}};
            std::vector<double> cl(n, -1);
            for (std::size_t i = 0; i < n && i < snap.bridges.cluster_of.size(); ++i) cl[i] = snap.bridges.cluster_of[i];
            extra.scalars = {{"cluster", cl}};
            // Per-grain hydrodynamic forces by stable id, for tools/compare_modes.py.
            for (std::size_t i = 0; i < n; ++i)
                grains_csv << fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                                          dem.particles().id[i], st.time, fh[i].x(), fh[i].y(), fh[i].z(),
                                          dem.particles().x[i].x(), dem.particles().x[i].y(), dem.particles().x[i].z(),
                                          2 * dem.particles().r[i]);
            grains_csv.flush();
            const std::string file = fmt::format("{}_grains_{:08d}.vtp", name, st.step);
            dem::write_particles_vtp(opt.out_dir + "/" + file, dem, meta, extra);
            pvd.add(st.time, file, 1);
        }
    };
    auto summary = [&](const std::string& status, const Progress& progress) {
        long long wb, fr;
        region_counts(wb, fr);
        nlohmann::json j;
        j["case"] = c.file();
        j["mode"] = mode;
        j["status"] = status;
        j["steps"] = st.step;
        j["time_s"] = st.time;
        j["dx_m"] = conv.dx(), j["dt_s"] = dt, j["tau"] = conv.tau();
        j["mach"] = conv.mach(), j["reynolds"] = conv.reynolds();
        j["dem_substeps"] = p.substeps;
        j["cells"] = (long long)s.nx * s.ny * s.nz, j["fluid_cells"] = coupler->fluid_cells();
        j["wall_time_s"] = progress.elapsed_s(), j["mlups"] = progress.mlups();
        j["threads"] = omp_get_max_threads();
        j["mass_drift_rel"] = coupler->mass_drift();
        j["loss_face"] = coupling::kFaceNames[p.loss_face];
        j["loss_rate_m3_s"] = st.q_loss, j["loss_rate_reference_m3_s"] = st.q0, j["loss_rate_ratio"] = q_ratio();
        j["cumulative_loss_m3"] = st.cumulative_loss;
        j["grains"] = {{"injected", st.injected}, {"in_wellbore", wb}, {"in_fracture", fr}, {"lost", lost()},
                       {"out_other_faces", other_out()}, {"present", dem.particles().size()}};
        for (int f = 0; f < 6; ++f)
            if (open_face(p.face_type[f])) j["outflow_m3_s"][coupling::kFaceNames[f]] = coupler->outflow(f);
        j["bridge"] = {{"formed", st.bridge.formed}};
        if (st.bridge.formed)
            j["bridge"].update({{"time_s", st.bridge.time},
                                {"distance_from_mouth_m", st.bridge.distance},
                                {"grains", st.bridge.grains},
                                {"loss_rate_ratio_at_bridge", st.bridge.q_over_q0}});
        const Vec3 pf = coupler->fluid_momentum();
        Vec3 pg = Vec3::Zero();
        for (std::size_t i = 0; i < dem.particles().size(); ++i) pg += dem.particles().m[i] * dem.particles().v[i];
        j["momentum_kg_m_s"] = {{"fluid", {pf.x(), pf.y(), pf.z()}}, {"grains", {pg.x(), pg.y(), pg.z()}}};
        Vec3 vm = Vec3::Zero();
        for (const Vec3& v : dem.particles().v) vm += v;
        if (!dem.particles().v.empty()) vm /= double(dem.particles().v.size());
        j["grains"]["mean_velocity_m_s"] = {vm.x(), vm.y(), vm.z()};
        j["viscosity_clamp_cell_steps"] = {{"low", st.clamped_low}, {"high", st.clamped_high}};
        j["study"] = st.loss->summary();
        j["study"]["bridge_tolerance_m"] = c.real("coupling.bridge_tolerance");
        j["study"]["fracture_volume_m3"] = p.frame.volume();
        coupler->summarise(j);
        io::write_file_atomically(opt.out_dir + "/" + name + "_summary.json", j.dump(2) + "\n");
    };

    std::cerr << fmt::format("bridgelb {} ({}): {} cells ({} fluid), {} steps of {:.4g} s, {} DEM substeps, {} threads → {}\n",
                             name, mode, (long long)s.nx * s.ny * s.nz, coupler->fluid_cells(), steps, dt, p.substeps,
                             omp_get_max_threads(), opt.out_dir);
    Progress progress(opt.progress, steps, double(coupler->fluid_cells()));
    if (ck.restarting()) {
        restore_coupled_run(ck, dem, *coupler, st);
    } else {
        coupler->grains_changed(dem);
        st.q_loss = coupler->outflow(p.loss_face);
        write_frame(true, true);
        monitor();
    }
    auto checkpoint = [&] { return write_coupled_checkpoint(ck, st, dem, *coupler, pvd); };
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
        return fmt::format(" Immersed-boundary forcing gain {:.3g} at {} (the sweeps amplify the slip above 2).",
                           gv, who);
    };
    // A velocity face imposes the flow: the loss rate cannot fall when the fracture plugs.
    std::string velocity_face;
    for (int f = 0; f < 6; ++f)
        if (p.face_type[f] == "velocity" && velocity_face.empty()) velocity_face = coupling::kFaceNames[f];

    std::string status = "completed";
    for (st.step = st.step + 1; st.step <= steps; ++st.step) {
        // 1–3: coupling, fluid step, loads.
        coupler->before_fluid(dem);
        const auto clamp = coupler->fluid_step();
        st.clamped_low += clamp[0], st.clamped_high += clamp[1];
        auto& P = dem.particles();
        const std::size_t n = P.size();
        fh.assign(n, Vec3::Zero()), th.assign(n, Vec3::Zero());
        coupler->after_fluid(dem, fh, th);
        // 4: DEM substeps with the loads the coupler completes (buoyancy, virtual mass) held
        // fixed, and the loads it recomputes per substep (lubrication) added anew from each
        // substep's state. With no such load this is bitwise the single advance(substeps, dt)
        // call (the DEM re-forms its totals from the same load).
        coupler->grain_loads(dem, fh, th, st.dv_prev, P.fext, P.text);
        if (coupler->has_substep_loads()) {
            const std::vector<Vec3> fluid_load(P.fext);
            coupler->begin_substeps();
            for (int k = 0; k < p.substeps; ++k) {
                std::copy(fluid_load.begin(), fluid_load.end(), P.fext.begin());
                coupler->add_substep_loads(dem, P.fext);
                dem.advance(1, dt / p.substeps);
            }
            std::copy(fluid_load.begin(), fluid_load.end(), P.fext.begin());
        } else {
            dem.advance(p.substeps, dt / p.substeps);
        }
        st.time = st.step * dt;
        for (std::size_t i = 0; i < n; ++i) {
            // A grain crossing more than half a cell per fluid step outruns the immersed boundary.
            if (!P.v[i].allFinite() || !P.x[i].allFinite() || P.v[i].norm() * dt > 0.5 * conv.dx())
            {
                status = "diverged";
                monitor();
                summary(status, Progress(false, steps, 1));
                throw RunError(fmt::format(
                    "grain {} (d = {} mm) diverged at step {} (t = {:.6g} s): it moves at {:.3g} m/s, more than half a cell "
                    "per fluid step, at x = ({}, {}, {}) mm with {} contacts. Likely cause: a contact too stiff for {} DEM "
                    "substeps (raise coupling.substeps, lower the Young's modulus or the cohesion), or an unstable light "
                    "grain (raise coupling.virtual_mass).{} Files written so far remain in {}",
                    P.id[i], mm(2 * P.r[i]), st.step, st.time, P.v[i].norm(), mm(P.x[i].x()), mm(P.x[i].y()),
                    mm(P.x[i].z()), P.coordination[i], p.substeps, gain_note(),
                    opt.out_dir));
            }
        }
        // 5: grains leaving through an open face; new grains at the inlet.
        bool changed = false;
        {
            std::vector<std::int64_t> gone;
            const std::size_t removed = dem.remove_particles([&](std::size_t i) {
                // A grain leaves once it touches an open face: the immersed boundary cannot
                // force the fluid beyond the box, so a grain cut by the face is not resolved.
                const Vec3& x = P.x[i];
                const double reach = P.r[i] + conv.dx();
                for (int a = 0; a < 3; ++a) {
                    int f = -1;
                    // (only when moving outwards, so fresh grains at an inlet stay)
                    const double v = P.v[i][a];
                    if (x[a] < p.box_lo[a] || (open_face(p.face_type[2 * a]) && x[a] < p.box_lo[a] + reach && v < 0))
                        f = 2 * a;
                    else if (x[a] > p.box_hi[a] ||
                             (open_face(p.face_type[2 * a + 1]) && x[a] > p.box_hi[a] - reach && v > 0))
                        f = 2 * a + 1;
                    if (f >= 0) {
                        st.left[f] += 1;
                        gone.push_back(P.id[i]);
                        return true;
                    }
                }
                return false;
            });
            for (auto id : gone) st.dv_prev.erase(id);
            changed |= removed > 0;
        }
        for (std::size_t k = 0; k < st.injectors.size(); ++k) {
            auto& inj = st.injectors[k];
            if (rate_follows_fluid) {
                double un = 0;
                for (const Vec3& x : inlet_points[k]) un += coupler->fluid_velocity(x).dot(inj.direction());
                inj.set_speed(un / double(inlet_points[k].size()));
            }
            const std::size_t before = P.size();
            const std::size_t added = inj.step(dem);
            if (added > 0) {
                st.injected += (long long)added;
                if (inlet_fluid)
                    for (std::size_t i = before; i < P.size(); ++i) P.v[i] = coupler->fluid_velocity(P.x[i]);
                changed = true;
            }
        }
        if (changed) coupler->grains_changed(dem);
        // Loss rate: Q0 follows the clean mud until the first grain reaches the fracture.
        st.q_loss = coupler->outflow(p.loss_face);
        st.cumulative_loss += st.q_loss * dt;

        const bool due_check = st.step % check_every == 0 || st.step == steps;
        if (due_check) {
            auto h = coupler->check_health(u_limit);
            if (!h.ok) {
                const Vec3 at = s.origin + (Vec3(h.cell[0], h.cell[1], h.cell[2]).array() + 0.5).matrix() * conv.dx();
                std::string near = "no grain nearby";
                double best = 1e300;
                for (std::size_t i = 0; i < P.size(); ++i) {
                    const double d = (P.x[i] - at).norm() - P.r[i];
                    if (d < best)
                        best = d, near = fmt::format("nearest grain {} (d = {} mm) {} mm away, moving at {:.3g} m/s",
                                                     P.id[i], mm(2 * P.r[i]), mm(std::max(0.0, d)), P.v[i].norm());
                }
                const bool at_grain = best < 2 * conv.dx();
                status = "diverged";
                monitor();
                summary(status, progress);
                throw RunError(fmt::format(
                    "diverged at step {} (t = {:.6g} s): {} = {:.4g} at cell ({}, {}, {}), x = ({}, {}, {}) mm; {}. {}.{} "
                    "Files written so far remain in {}",
                    st.step, st.time, h.what, h.value, h.cell[0], h.cell[1], h.cell[2], mm(at.x()), mm(at.y()), mm(at.z()),
                    near,
                    at_grain ? "It started at a grain: the immersed boundary drove the fluid there too fast — lower "
                               "lattice.u_lattice (a smaller dt), raise coupling.virtual_mass, or check that the grain "
                               "density is not far below the mud's"
                    : !velocity_face.empty()
                        ? fmt::format("Likely cause: boundary.{}.type = \"velocity\" imposes the flow, so every grain that "
                                      "blocks the fracture pushes the same flow through what stays open, ever faster "
                                      "(a physical limit of that boundary, not of the grains): drive the flow by a "
                                      "pressure difference (type = \"pressure\"), so that the loss rate falls instead, "
                                      "or lower the inflow",
                                      velocity_face)
                        : "Likely cause: the flow is too fast for the lattice (Mach) or τ too close to ½ — lower the "
                          "driving pressure, raise lattice.tau or lower lattice.u_lattice, or refine lattice.dx",
                    gain_note(), opt.out_dir));
            }
            monitor();
            long long wb, fr;
            region_counts(wb, fr);
            const study::LossRow& row = st.loss->rows().back();
            progress.update(st.step, st.time,
                            fmt::format(" Q = {:.3g} cm³/s, Q/Q0 = {:.3f}, V/V_f = {:.2f} ({:.3g} cm³ lost), Δp = {:.3g} Pa, "
                                        "grains {} wellbore / {} fracture / {} lost{}",
                                        row.s.q_out * 1e6, q_ratio(), row.passed_ratio, row.passed_volume * 1e6, row.s.dp,
                                        wb, fr, lost(), st.bridge.formed ? ", bridged" : ""));
        }
        const bool fluid_due = every > 0 && st.step % every == 0, grains_due = pevery > 0 && st.step % pevery == 0;
        if (fluid_due || grains_due) write_frame(fluid_due, grains_due);
        if (const int sig = ck.stop_signal()) {
            // A stopped run keeps its results: the current frame and the summary, as at the end.
            const std::string file = coupler->can_checkpoint() ? checkpoint() : "";
            if (!fluid_due || !grains_due) write_frame(!fluid_due, !grains_due);
            summary(sig == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM", progress);
            return ck.stopped(sig, st.step, st.time, file);
        }
        if (ck.due(st.step)) checkpoint(), last_checkpoint = st.step;
        if (st.bridge.formed && stop_after >= 0 && st.time >= st.bridge.time + stop_after) {
            status = "bridged";
            break;
        }
    }
    if (st.step > steps) st.step = steps;
    if (every == 0 || st.step % every != 0) write_frame(true, true);
    if (ck.periodic() && last_checkpoint != st.step) checkpoint();
    progress.finish(st.step, st.time);
    summary(status, progress);

    long long wb_end, fr_end;
    region_counts(wb_end, fr_end);
    std::cout << fmt::format("{} ({}): {} steps, t = {:.4g} s, {:.2f} MLUPS; grains: {} injected, {} in the wellbore, "
                             "{} in the fracture, {} lost through {}\n",
                             name, mode, st.step, st.time, progress.mlups(), st.injected, wb_end, fr_end, lost(),
                             coupling::kFaceNames[p.loss_face]);
    const double down = 100.0 * (1.0 - q_ratio());
    if (st.bridge.formed)
        // Depth s < 0 is the pipe side of the mouth plane, s > 0 inside the fracture (study::SlotFrame).
        std::cout << fmt::format("bridge at t = {:.4g} s, {} mm from the mouth, {} ({} grains); loss rate down by {:.0f}% "
                                 "(Q/Q0 = {:.3f})\n",
                                 st.bridge.time, mm(std::abs(st.bridge.distance)),
                                 st.bridge.distance < 0 ? "on the pipe side" : "inside the fracture",
                                 st.bridge.grains, down, q_ratio());
    else
        std::cout << fmt::format("no bridge; loss rate Q/Q0 = {:.3f} at t = {:.4g} s\n", q_ratio(), st.time);
    return 0;
}

}  // namespace bridgelb::app
