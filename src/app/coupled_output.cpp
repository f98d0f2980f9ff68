#include "bridgelb/app/coupled_output.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <unordered_map>

#include "bridgelb/app/grain_pieces.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/coupling/fluid_setup.hpp"
#include "bridgelb/coupling/heat.hpp"
#include "bridgelb/dem/output.hpp"
#include "bridgelb/io/pvd.hpp"
#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/parallel/dem_exchange.hpp"
#include "bridgelb/parallel/digest.hpp"
#include "bridgelb/study/fields.hpp"
#include "bridgelb/study/monitors.hpp"
#include "bridgelb/version.hpp"

namespace bridgelb::app {

using coupling::kFaceNames;

CoupledOutput::CoupledOutput(const config::Case& c, const coupling::LatticeSetup& s,
                             const units::Converter& conv, const CoupledSetup& p,
                             const RunOptions& opt, const Checkpointing& ck, CoupledState& st,
                             const dem::System& dem, const coupling::Coupler& coupler,
                             std::vector<Vec3>& fh, std::vector<Vec3>& th)
    : c_(c),
      s_(s),
      conv_(conv),
      p_(p),
      opt_(opt),
      st_(st),
      dem_(dem),
      coupler_(coupler),
      fh_(fh),
      th_(th),
      name_(c.str("simulation.name")),
      mode_(c.str("simulation.mode")),
      root_(parallel::rank() == 0) {
    // On MPI ranks every rank holds the grains and the monitors; rank 0 alone writes.
    if (root_) pvd_.emplace(opt.out_dir + "/" + name_ + ".pvd", restored_pvd_entries(ck));
    // Intervals in steps: the fluid frames' output.interval (or output.every), the grain
    // frames' output.particle_interval (or the older coupling.particle_interval; else the
    // fluid's), the grains CSV's output.grains_csv_interval (else the grain frames').
    const double dt = conv.dt();
    auto steps_of = [&](const char* key, long long otherwise) {
        const double t = c.real(key);
        return t > 0 ? std::max(1LL, (long long)std::llround(t / dt)) : otherwise;
    };
    fluid_out_.on = c.flag("output.vtk");
    fluid_out_.every = steps_of("output.interval", c.integer("output.every"));
    const double old_pi = c.real("coupling.particle_interval"),
                 new_pi = c.real("output.particle_interval");
    if (old_pi > 0 && new_pi > 0 && old_pi != new_pi)
        c.fail("coupling.particle_interval",
               fmt::format(
                   "{} s differs from output.particle_interval = {} s: it is the older name of "
                   "that key; give only output.particle_interval",
                   old_pi, new_pi));
    grains_out_.on = c.flag("output.particles");
    grains_out_.every = steps_of(
        new_pi > 0 ? "output.particle_interval" : "coupling.particle_interval", fluid_out_.every);
    contacts_ = c.flag("output.contacts");
    csv_out_.on = c.flag("output.grains_csv");
    csv_out_.every = steps_of("output.grains_csv_interval", grains_out_.every);

    meta_["case"] = c.text();
    meta_["case_file"] = c.file();
    meta_["overrides"] = fmt::format("{}", fmt::join(c.overrides(), " "));
    meta_["bridgelb_version"] = std::string(kVersion) + " (" + kGitVersion + ")";
    meta_["units"] = "SI: m, s, kg/m^3, Pa (gauge), m/s, N";

    const std::string csv_path = opt.out_dir + "/" + name_ + "_loss.csv";
    if (root_) {
        if (ck.restarting()) keep_csv_rows_upto(csv_path, double(ck.restart_driver().step));
        csv_.open(csv_path, ck.restarting() ? std::ios::app : std::ios::trunc);
        if (!csv_) throw RunError("cannot write " + csv_path);
    }
    // The loss rate, Q/Q0, regions and bridges: the study's loss monitor (study/monitors.hpp,
    // Q0 by its pre-arrival rule) on a snapshot of the grains (study/snapshot.hpp).
    study::LossOptions lo;
    lo.fracture_volume = p.frame.volume();
    lo.plug_threshold = c.real("coupling.plug_threshold");
    lo.q0 = c.real("coupling.q0");
    if (p.has_fracture) lo.report_passed_ratios = c.reals("study.q_ratio_at");
    st.loss.emplace(lo);
    bo_.touch_tolerance = c.real("coupling.bridge_tolerance");
    pair_gap_ = c.real("coupling.bridge_tolerance");
    // After the monitor's columns, the flow out through every other open face (m³/s, > 0 leaving;
    // an inflow is negative): where the mud that reaches the fracture comes from.
    for (int f = 0; f < 6; ++f)
        if (f != p.loss_face && open_face(p.face_type[f])) other_open_.push_back(f);
    if (!ck.restarting()) {
        std::string h = study::LossMonitor::csv_header();
        h.pop_back();  // its newline
        for (int f : other_open_) h += fmt::format(",q_{}_m3_s", kFaceNames[f]);
        csv_ << "step," << h << "\n";
    }
    if (csv_out_.on && root_) {
        const std::string grains_path = opt.out_dir + "/" + name_ + "_grains.csv";
        if (ck.restarting()) keep_csv_rows_upto(grains_path, ck.restart_driver().time_s, 1e-8, 1);
        grains_csv_.open(grains_path, ck.restarting() ? std::ios::app : std::ios::trunc);
        if (!grains_csv_) throw RunError("cannot write " + grains_path);
        grains_header_due_ = !ck.restarting();
    }
}

std::string CoupledOutput::domain_region() const {
    return c_.str("geometry.shape");
}

std::string CoupledOutput::faces_left() const {
    std::string out;
    for (int f = 0; f < 6; ++f)
        if (open_face(p_.face_type[f]))
            out += fmt::format("{}{} left through {}", out.empty() ? "" : ", ", st_.left[f],
                               kFaceNames[f]);
    return out.empty() ? "no open face" : out;
}

void CoupledOutput::region_counts(long long& wellbore, long long& fracture) const {
    if (divided_) {  // rank 0's snapshot, given to every rank by monitor()
        wellbore = regions_[0], fracture = regions_[1];
        return;
    }
    wellbore = (long long)snap_.regions.wellbore,
    fracture = (long long)(snap_.regions.fracture + snap_.regions.lost);
}

long long CoupledOutput::other_out() const {
    long long n = 0;
    for (int f = 0; f < 6; ++f) n += f == p_.loss_face ? 0 : st_.left[f];
    return n;
}

CoupledOutput::Grains CoupledOutput::gather(bool contacts, bool loads) const {
    Grains g;
    if (!divided_) return g;
    g.gathered = parallel::gather_grains(dem_);
    if (contacts) g.contacts = parallel::gather_contacts(dem_);
    if (!loads) return g;
    // The hydrodynamic loads of the step (the loop's, laid out as the rank's grains), the
    // owners', in id order as the gathered grains.
    const std::size_t n = dem_.particles().size();
    std::vector<double> mine(6 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            mine[6 * i + std::size_t(a)] = i < fh_.size() ? fh_[i][a] : 0.0;
            mine[6 * i + 3 + std::size_t(a)] = i < th_.size() ? th_[i][a] : 0.0;
        }
    const auto all = parallel::gather_by_id(dem_, mine, 6);
    for (std::size_t k = 0; k + 6 <= all.size(); k += 6)
        g.fh.emplace_back(all[k], all[k + 1], all[k + 2]),
            g.th.emplace_back(all[k + 3], all[k + 4], all[k + 5]);
    return g;
}

double CoupledOutput::pressure_drop() {
    // Each rank takes the plane cells of its block; on ranks rank 0 gathers them (a plane, not
    // the lattice) and sums them in the lattice's order, so every rank grid gives one rank's
    // bits, and broadcasts the drop.
    coupler_.fill_pressure(pressure_buf_, flags_buf_);
    study::CellField field{s_.origin, conv_.dx(), s_.nx, s_.ny, s_.nz, pressure_buf_, flags_buf_};
    if (const parallel::Decomposition* dec = coupler_.decomposition()) {
        const auto b = dec->block(parallel::rank());
        field.nx = b.n[0], field.ny = b.n[1], field.nz = b.n[2];
        for (int a = 0; a < 3; ++a) {
            field.first[std::size_t(a)] = b.lo[std::size_t(a)];
            field.origin[a] += conv_.dx() * b.lo[std::size_t(a)];
        }
        field.lattice = dec->global();
    }
    const double h = conv_.dx() / 2;
    auto mouth = study::slot_plane_cells(p_.frame, h, field),
         outlet = study::slot_plane_cells(p_.frame, p_.frame.length - h, field);
    if (parallel::size() == 1)
        return study::mean_in_lattice_order(std::move(mouth)) -
               study::mean_in_lattice_order(std::move(outlet));
    auto gathered = [](const std::vector<study::PlaneCell>& mine) {
        std::vector<study::PlaneCell> all;
        for (const auto& part : parallel::gather_to_root(std::as_bytes(std::span(mine)))) {
            const std::size_t at = all.size();
            all.resize(at + part.size() / sizeof(study::PlaneCell));
            std::memcpy(all.data() + at, part.data(), part.size());
        }
        return all;
    };
    auto all_mouth = gathered(mouth), all_outlet = gathered(outlet);
    double dp[1] = {study::mean_in_lattice_order(std::move(all_mouth)) -
                    study::mean_in_lattice_order(std::move(all_outlet))};
    parallel::broadcast(dp);
    return dp[0];
}

void CoupledOutput::monitor() {
    if (divided_) {
        present_ = parallel::sum(std::int64_t(dem_.owned_count()));
        const Grains g = gather(true, false);
        if (root_) snap_ = study::take_snapshot(p_.frame, g.gathered, g.contacts, bo_, pair_gap_);
    } else {
        present_ = (long long)dem_.particles().size();
        snap_ = study::take_snapshot(p_.frame, dem_.particles(), dem_.contacts(), bo_, pair_gap_);
    }
    study::LossSample ls;
    ls.t = st_.time, ls.q_out = st_.q_loss, ls.passed_volume = st_.cumulative_loss;
    ls.dp = pressure_drop();
    study::fill_grain_fields(ls, snap_, std::size_t(lost()));
    if (divided_) {  // rank 0's snapshot for every rank's monitor (the run's end criteria read it)
        double v[9] = {
            double(ls.n_wellbore),
            double(ls.n_fracture),
            double(ls.n_lost),
            double(ls.n_bridges),
            ls.plug_front,
            ls.bridge_wall_force,
            double(snap_.regions.wellbore),
            double(snap_.regions.fracture + snap_.regions.lost),
            snap_.bridges.bridges.empty() ? 0.0 : double(snap_.bridges.bridges.front().grains)};
        parallel::broadcast(v);
        ls.n_wellbore = std::size_t(v[0]), ls.n_fracture = std::size_t(v[1]);
        ls.n_lost = std::size_t(v[2]), ls.n_bridges = std::size_t(v[3]);
        ls.plug_front = v[4], ls.bridge_wall_force = v[5];
        regions_[0] = (long long)v[6], regions_[1] = (long long)v[7];
        first_bridge_grains_ = (long long)v[8];
    }
    const study::LossRow& row = st_.loss->add(ls);
    if (std::isfinite(row.q_ratio)) last_ratio_ = row.q_ratio;
    st_.q0 = st_.loss->q0(), st_.q0_fixed = st_.loss->q0_frozen();
    if (!st_.bridge.formed && std::isfinite(st_.loss->first_bridge_time())) {
        st_.bridge.formed = true;
        st_.bridge.time = st_.loss->first_bridge_time();
        st_.bridge.distance = st_.loss->first_bridge_distance();
        st_.bridge.grains = divided_                        ? std::size_t(first_bridge_grains_)
                            : snap_.bridges.bridges.empty() ? 0
                                                            : snap_.bridges.bridges.front().grains;
        st_.bridge.q_over_q0 = last_ratio_;
    }
    std::string line = study::LossMonitor::csv_row(row);
    line.pop_back();
    for (int f : other_open_) line += fmt::format(",{:.9g}", coupler_.outflow(f));
    if (root_) csv_ << st_.step << "," << line << "\n", csv_.flush();
}

void CoupledOutput::write_due() {
    const long long step = st_.step;
    if (fluid_out_.due(step)) write_fluid();
    if (grains_out_.due(step)) write_grains();
    if (csv_out_.due(step)) write_grains_csv();
}

void CoupledOutput::write_all() {
    const long long step = st_.step;
    if (fluid_out_.on && fluid_out_.last != step) write_fluid();
    if (grains_out_.on && grains_out_.last != step) write_grains();
    if (csv_out_.on && csv_out_.last != step) write_grains_csv();
}

void CoupledOutput::write_fluid() {
    fluid_out_.last = st_.step;
    meta_["time [s]"] = fmt::format("{:.9g}", st_.time);
    // On MPI ranks each rank writes its block as a piece (NAME_fluid_STEP_pRANK.vti, global
    // extents) and rank 0 the .pvti that joins them, which the series lists (as the fluid mode).
    const parallel::Decomposition* dec = coupler_.decomposition();
    const int me = parallel::rank();
    io::ImageData img;
    img.nx = s_.nx, img.ny = s_.ny, img.nz = s_.nz;
    if (dec) {
        const auto b = dec->block(me);
        img.nx = b.n[0], img.ny = b.n[1], img.nz = b.n[2];
        for (int a = 0; a < 3; ++a) img.first[a] = b.lo[std::size_t(a)];
    }
    for (int i = 0; i < 3; ++i) img.origin[i] = s_.origin[i];
    img.spacing = conv_.dx();
    coupler_.fill_frame(dem_, img);
    if (heat_) heat_->append_fields(img.fields);
    img.metadata = meta_;
    img.metadata["dx [m]"] = fmt::format("{:.9g}", conv_.dx());
    img.metadata["dt [s]"] = fmt::format("{:.9g}", conv_.dt());
    std::string file = fmt::format("{}_fluid_{:08d}.vti", name_, st_.step);
    if (dec) {
        auto piece = [&](int r) {
            return fmt::format("{}_fluid_{:08d}_p{}.vti", name_, st_.step, r);
        };
        io::write_vti(opt_.out_dir + "/" + piece(me), img);
        parallel::barrier();  // the pieces exist before the index names them
        file = fmt::format("{}_fluid_{:08d}.pvti", name_, st_.step);
        if (root_) {
            std::vector<io::ImagePiece> pieces;
            for (int r = 0; r < dec->ranks(); ++r) {
                const auto b = dec->block(r);
                io::ImagePiece p;
                p.file = piece(r);
                for (int a = 0; a < 3; ++a)
                    p.first[a] = b.lo[std::size_t(a)], p.n[a] = b.n[std::size_t(a)];
                pieces.push_back(p);
            }
            io::write_pvti(opt_.out_dir + "/" + file, img, s_.nx, s_.ny, s_.nz, pieces);
        }
    } else {
        io::write_vti(opt_.out_dir + "/" + file, img);
    }
    if (root_) pvd_->add(st_.time, file, 0);
}

void CoupledOutput::write_grain_frame_pieces(const Grains& g) {
    // The clusters and bridges come from rank 0's snapshot of the gathered grains (the contact
    // graph spans the ranks); every rank gets them by id and writes its own grains, with the
    // loop's loads, and its contacts as a piece.
    std::vector<double> labels;  // id, cluster, bridge per grain
    if (root_) {
        const study::Snapshot now =
            study::take_snapshot(p_.frame, g.gathered, g.contacts, bo_, pair_gap_);
        for (std::size_t i = 0; i < g.gathered.size(); ++i) {
            const int k = now.bridges.cluster_of[i];
            const bool in = k >= 0 && now.bridges.in_bridge[i];
            labels.insert(labels.end(),
                          {double(g.gathered.id[i]), double(k),
                           in ? double(now.bridges.clusters[std::size_t(k)].label) : -1.0});
        }
    }
    double count[1] = {double(labels.size())};
    parallel::broadcast(count);
    labels.resize(std::size_t(count[0]));
    parallel::broadcast(labels);
    std::unordered_map<std::int64_t, std::pair<double, long long>> by_id;
    for (std::size_t k = 0; k + 3 <= labels.size(); k += 3)
        by_id[std::int64_t(labels[k])] = {labels[k + 1], (long long)labels[k + 2]};
    const auto& P = dem_.particles();
    const std::size_t n = P.size();
    fh_.resize(n, Vec3::Zero()), th_.resize(n, Vec3::Zero());
    std::vector<long long> bridge(n, -1);  // every grain held here, copies too (the contacts)
    const dem::Particles mine = parallel::owned_grains(dem_);
    std::vector<Vec3> fh, th;
    std::vector<double> cluster, own_bridge;
    for (std::size_t i = 0; i < n; ++i) {
        const auto it = by_id.find(P.id[i]);
        if (it != by_id.end()) bridge[i] = it->second.second;
        if (P.ghost[i]) continue;
        fh.push_back(fh_[i]), th.push_back(th_[i]);
        cluster.push_back(it != by_id.end() ? it->second.first : -1.0);
        own_bridge.push_back(double(bridge[i]));
    }
    dem::ExtraPointData extra;
    extra.vectors = {{"hydrodynamic_force [N]", fh}, {"hydrodynamic_torque [N m]", th}};
    extra.scalars = {{"cluster", cluster}, {"bridge", own_bridge}};
    // The pieces carry the temperatures together or not at all.
    extra.temperature = parallel::min(std::all_of(mine.temperature.begin(), mine.temperature.end(),
                                                  [](double t) { return std::isfinite(t); })
                                          ? 1.0
                                          : 0.0) > 0 &&
                        present_ > 0;
    const std::string file =
        app::write_grain_pieces(opt_.out_dir, fmt::format("{}_grains_{:08d}", name_, st_.step),
                                [&](const std::string& path) {
                                    return dem::write_particles_vtp(path, mine, meta_, extra);
                                });
    if (root_) pvd_->add(st_.time, file, 1);
    if (contacts_) {
        const std::string cfile = app::write_grain_pieces(
            opt_.out_dir, fmt::format("{}_contacts_{:08d}", name_, st_.step),
            [&](const std::string& path) {
                return dem::write_contacts_vtp(path, dem_, meta_, {{"bridge", bridge}});
            });
        if (root_) pvd_->add(st_.time, cfile, 2);
    }
}

void CoupledOutput::write_grains() {
    grains_out_.last = st_.step;
    const Grains g = gather(true, false);  // divided grains: on rank 0 (collective)
    if (divided_) {
        meta_["time [s]"] = fmt::format("{:.9g}", st_.time);
        return write_grain_frame_pieces(g);
    }
    if (!root_) return;  // replicated grains: every rank holds them all, rank 0 writes them
    meta_["time [s]"] = fmt::format("{:.9g}", st_.time);
    const auto& P = dem_.particles();
    const std::size_t n = P.size();
    fh_.resize(n, Vec3::Zero()), th_.resize(n, Vec3::Zero());
    // Clusters and bridges of the grains as they are now (the last monitor sample may be of
    // other grains: some injected or gone since), by the study's detector (study/bridges.hpp).
    const study::Snapshot now = study::take_snapshot(p_.frame, P, dem_.contacts(), bo_, pair_gap_);
    std::vector<double> cluster(n, -1);
    std::vector<long long> bridge(n, -1);  // the bridge's label (its smallest grain id), −1 none
    for (std::size_t i = 0; i < n; ++i) {
        const int k = now.bridges.cluster_of[i];
        cluster[i] = k;
        if (k >= 0 && now.bridges.in_bridge[i])
            bridge[i] = now.bridges.clusters[std::size_t(k)].label;
    }
    dem::ExtraPointData extra;
    extra.vectors = {{"hydrodynamic_force [N]", fh_}, {"hydrodynamic_torque [N m]", th_}};
    extra.scalars = {{"cluster", cluster},
                     {"bridge", std::vector<double>(bridge.begin(), bridge.end())}};
    const std::string file = fmt::format("{}_grains_{:08d}.vtp", name_, st_.step);
    dem::write_particles_vtp(opt_.out_dir + "/" + file, dem_, meta_, extra);
    pvd_->add(st_.time, file, 1);
    if (contacts_) {
        const std::string cfile = fmt::format("{}_contacts_{:08d}.vtp", name_, st_.step);
        dem::write_contacts_vtp(opt_.out_dir + "/" + cfile, dem_, meta_, {{"bridge", bridge}});
        pvd_->add(st_.time, cfile, 2);
    }
}

void CoupledOutput::write_grains_csv() {
    csv_out_.last = st_.step;
    const Grains g = gather(false, true);  // divided grains: on rank 0 (collective)
    if (!root_) return;
    const auto& P = particles_of(g);
    const std::size_t n = P.size();
    fh_.resize(n, Vec3::Zero());
    const std::vector<Vec3>& fh = divided_ ? g.fh : fh_;
    // Per-grain hydrodynamic forces by stable id, for tools/compare_modes.py; with the mud's
    // temperature ([thermal]) each grain's too.
    if (grains_header_due_)
        grains_csv_ << "id,t_s,fx_N,fy_N,fz_N,x_m,y_m,z_m,d_m" << (heat_ ? ",T_K" : "") << "\n";
    grains_header_due_ = false;
    for (std::size_t i = 0; i < n; ++i) {
        grains_csv_ << fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}",
                                   P.id[i], st_.time, fh[i].x(), fh[i].y(), fh[i].z(), P.x[i].x(),
                                   P.x[i].y(), P.x[i].z(), 2 * P.r[i]);
        grains_csv_ << (heat_ ? fmt::format(",{:.12g}\n", P.temperature[i]) : "\n");
    }
    grains_csv_.flush();
}

nlohmann::json CoupledOutput::summary(const std::string& status, const RunEnd& end,
                                      const Progress& progress) {
    const auto& c = c_;
    const auto& s = s_;
    const auto& conv = conv_;
    const auto& p = p_;
    const auto& st = st_;
    const auto& dem = dem_;
    long long wb, fr;
    region_counts(wb, fr);
    // The grains present, their momentum and mean velocity: every rank's own (divided grains,
    // summed over the ranks) or the one set every rank holds.
    const auto& G = dem.particles();
    long long present = 0;
    Vec3 pg = Vec3::Zero(), vsum = Vec3::Zero();
    for (std::size_t i = 0; i < G.size(); ++i) {
        if (G.ghost[i]) continue;
        ++present, pg += G.m[i] * G.v[i], vsum += G.v[i];
    }
    std::uint64_t digest = parallel::grains_digest(dem);
    if (divided_) {
        present = parallel::sum(std::int64_t(present));
        for (int a = 0; a < 3; ++a) pg[a] = parallel::sum(pg[a]), vsum[a] = parallel::sum(vsum[a]);
        digest = parallel::sum_wrapping(digest);
    }
    nlohmann::json j;
    j["case"] = c.file();
    j["mode"] = mode_;
    j["status"] = status;
    j["end"] = {{"criterion", end.criterion}, {"reason", end.reason}};
    j["fracture"] = p.has_fracture;
    j["steps"] = st.step;
    j["time_s"] = st.time;
    j["dx_m"] = conv.dx(), j["dt_s"] = conv.dt(), j["tau"] = conv.tau();
    j["mach"] = conv.mach(), j["reynolds"] = conv.reynolds();
    j["dem_substeps"] = p.substeps;
    j["dem_softening"] = p.dem.softening.factor;  // dem.similarity.softening (1: none)
    j["cells"] = (long long)s.nx * s.ny * s.nz, j["fluid_cells"] = coupler_.fluid_cells();
    j["wall_time_s"] = progress.elapsed_s(), j["mlups"] = progress.mlups();
    j["threads"] = omp_get_max_threads();
    j["mass_drift_rel"] = coupler_.mass_drift();
    j["loss_face"] = p.loss_face_name();
    if (p.loss_face >= 0)
        j["loss_rate_m3_s"] = st.q_loss, j["cumulative_loss_m3"] = st.cumulative_loss;
    for (int f = 0; f < 6; ++f)
        if (open_face(p.face_type[f])) j["outflow_m3_s"][kFaceNames[f]] = coupler_.outflow(f);
    if (p.has_fracture) {
        j["loss_rate_reference_m3_s"] = st.q0, j["loss_rate_ratio"] = q_ratio();
        j["grains"] = {{"injected", st.injected},
                       {"in_wellbore", wb},
                       {"in_fracture", fr},
                       {"lost", lost()},
                       {"out_other_faces", other_out()},
                       {"present", present}};
        j["bridge"] = {{"formed", st.bridge.formed}};
        if (st.bridge.formed)
            j["bridge"].update({{"time_s", st.bridge.time},
                                {"distance_from_mouth_m", st.bridge.distance},
                                {"grains", st.bridge.grains},
                                {"loss_rate_ratio_at_bridge", st.bridge.q_over_q0}});
    } else {
        // No fracture: the domain is the one region, and no bridge, plug or Q/Q0 to report.
        j["grains"] = {
            {"injected", st.injected}, {"in_" + domain_region(), present}, {"present", present}};
        for (int f = 0; f < 6; ++f)
            if (open_face(p.face_type[f])) j["grains"]["left_through"][kFaceNames[f]] = st.left[f];
    }
    const Vec3 pf = coupler_.fluid_momentum();
    j["momentum_kg_m_s"] = {{"fluid", {pf.x(), pf.y(), pf.z()}},
                            {"grains", {pg.x(), pg.y(), pg.z()}}};
    Vec3 vm = Vec3::Zero();
    if (present > 0) vm = vsum / double(present);
    j["grains"]["mean_velocity_m_s"] = {vm.x(), vm.y(), vm.z()};
    // Each rank counts its block's cells (collective on ranks, as the summary is).
    j["viscosity_clamp_cell_steps"] = {{"low", parallel::sum(std::int64_t(st.clamped_low))},
                                       {"high", parallel::sum(std::int64_t(st.clamped_high))}};
    if (p.has_fracture) {
        j["study"] = st.loss->summary();
        j["study"]["bridge_tolerance_m"] = c.real("coupling.bridge_tolerance");
        j["study"]["fracture_volume_m3"] = p.frame.volume();
    }
    // parallel/digest.hpp: x, v, ω of every grain, equal across rank counts when they are
    j["grains_digest"] = fmt::format("{:016x}", digest);
    if (divided_) {
        // Each rank's own grains and the copies it holds: the balance the blocks give (they
        // are balanced by fluid cells, not by grains).
        j["grains_on_ranks"] = "divided";
        const auto own = parallel::all_gather(std::int64_t(dem.owned_count()));
        const auto held = parallel::all_gather(std::int64_t(dem.particles().size()));
        std::vector<std::int64_t> copies(own.size());
        for (std::size_t r = 0; r < own.size(); ++r) copies[r] = held[r] - own[r];
        j["grains_per_rank"] = {{"own", own}, {"copies", copies}};
    }
    coupler_.summarise(j);
    if (heat_) {
        j["thermal"] = heat_->summary();
        // Where the grains activated, as depths beyond the mouth plane (m; < 0: in the wellbore).
        if (p_.has_fracture && !heat_->activations().empty()) {
            nlohmann::json acts = nlohmann::json::array();
            std::vector<double> depth;
            for (const auto& a : heat_->activations()) {
                depth.push_back(p_.frame.depth(a.x));
                acts.push_back({{"id", a.id}, {"time_s", a.time}, {"depth_m", depth.back()}});
            }
            std::sort(depth.begin(), depth.end());
            j["thermal"]["activations"] = acts;
            j["thermal"]["activation_depth_median_m"] = depth[depth.size() / 2];
        }
    }
    if (root_)
        io::write_file_atomically(opt_.out_dir + "/" + name_ + "_summary.json", j.dump(2) + "\n");
    return j;
}

std::string CoupledOutput::progress_monitors() const {
    const study::LossRow& row = st_.loss->rows().back();
    if (!p_.has_fracture)
        return fmt::format(" grains {} in the {}, {}{}", present_, domain_region(), faces_left(),
                           p_.loss_face >= 0 ? fmt::format(", Q({}) = {:.3g} cm³/s",
                                                           p_.loss_face_name(), row.s.q_out * 1e6)
                                             : "");
    long long wb, fr;
    region_counts(wb, fr);
    return fmt::format(
        " Q = {:.3g} cm³/s, Q/Q0 = {:.3f}, V/V_f = {:.2f} ({:.3g} cm³ lost), Δp = {:.3g} Pa, "
        "grains {} wellbore / {} fracture / {} lost{}",
        row.s.q_out * 1e6, q_ratio(), row.passed_ratio, row.passed_volume * 1e6, row.s.dp, wb, fr,
        lost(), st_.bridge.formed ? ", bridged" : "");
}

void CoupledOutput::verdict(const RunEnd& end, const Progress& progress) const {
    const auto& st = st_;
    if (!p_.has_fracture) {
        std::cout << fmt::format(
            "{} ({}): {} steps, t = {:.4g} s, {:.2f} MLUPS; grains: {} injected, {} in the {}, "
            "{}\n",
            name_, mode_, st.step, st.time, progress.mlups(), st.injected, present_,
            domain_region(), faces_left());
        std::cout << fmt::format("ended: {} ({})\n", end.reason, end.criterion);
        return;
    }
    long long wb_end, fr_end;
    region_counts(wb_end, fr_end);
    std::cout << fmt::format(
        "{} ({}): {} steps, t = {:.4g} s, {:.2f} MLUPS; grains: {} injected, {} in the wellbore, "
        "{} in the fracture, {} lost through {}\n",
        name_, mode_, st.step, st.time, progress.mlups(), st.injected, wb_end, fr_end, lost(),
        p_.loss_face_name());
    const double down = 100.0 * (1.0 - q_ratio());
    if (st.bridge.formed)
        // Depth s < 0 is the pipe side of the mouth plane, s > 0 inside the fracture
        // (study::SlotFrame).
        std::cout << fmt::format(
            "bridge at t = {:.4g} s, {} mm from the mouth, {} ({} grains); loss rate down by "
            "{:.0f}% "
            "(Q/Q0 = {:.3f})\n",
            st.bridge.time, mm(std::abs(st.bridge.distance)),
            st.bridge.distance < 0 ? "on the pipe side" : "inside the fracture", st.bridge.grains,
            down, q_ratio());
    else
        std::cout << fmt::format("no bridge; loss rate Q/Q0 = {:.3f} at t = {:.4g} s\n", q_ratio(),
                                 st.time);
    const auto& m = *st.loss;
    if (std::isfinite(m.plug_time()))
        std::cout << fmt::format(
            "plugged at t = {:.4g} s after V/V_f = {:.3g} lost (spurt loss){}\n", m.plug_time(),
            m.spurt_loss_ratio(),
            std::isfinite(m.plugged_since()) ? "" : "; open again at the end");
    std::cout << fmt::format("ended: {} ({})\n", end.reason, end.criterion);
}

}  // namespace bridgelb::app
