#include "bridgelb/io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>
#include <type_traits>

#include "bridgelb/core/error.hpp"

namespace bridgelb::io {
namespace fs = std::filesystem;

namespace {

void fsync_path(const std::string& path, bool directory) {
    const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0) {
        if (directory) return;  // some file systems refuse to open folders; the rename still holds
        throw RunError(fmt::format("checkpoint: cannot reopen '{}' to sync it: {}", path,
                                   std::strerror(errno)));
    }
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0 && !directory)
        throw RunError(fmt::format("checkpoint: fsync of '{}' failed: {} (disk full?)", path,
                                   std::strerror(err)));
}

std::string parent_folder(const std::string& path) {
    const fs::path p = fs::path(path).parent_path();
    return p.empty() ? std::string(".") : p.string();
}

std::int64_t one_int(const h5::Location& g, const std::string& name) {
    auto v = g.read<std::int64_t>(name);
    if (v.size() != 1)
        throw InputError(
            fmt::format("{}: {}/{} should hold one value", g.file_name(), g.path(), name));
    return v[0];
}

double one_real(const h5::Location& g, const std::string& name) {
    auto v = g.read<double>(name);
    if (v.size() != 1)
        throw InputError(
            fmt::format("{}: {}/{} should hold one value", g.file_name(), g.path(), name));
    return v[0];
}

template <class T>
void put_one(h5::Location& g, const std::string& name, T v) {
    g.write(name, std::span<const T>(&v, 1));
}

}  // namespace

// ---- driver ---------------------------------------------------------------------------------

void save_driver(h5::Location& g, const DriverState& d) {
    g.set_attribute("mode", d.mode);
    put_one<std::int64_t>(g, "step", d.step);
    put_one<double>(g, "time", d.time_s);
    auto rng = g.create_group("rng");
    for (auto& [name, state] : d.rng) rng.write_text(name, state);
    g.write_text("monitors", d.monitors_json);
    g.write_text("case_text", d.case_text);
    g.write_text("case_file", d.case_file);
    g.write_text("overrides", d.overrides);
    g.write_text("case_values", d.case_values);
    g.set_attribute("case_hash", d.case_hash);
    g.set_attribute("version", d.version);
}

DriverState load_driver(const h5::Location& g) {
    DriverState d;
    d.mode = g.attribute("mode");
    d.step = one_int(g, "step");
    d.time_s = one_real(g, "time");
    auto rng = g.group("rng");
    for (auto& name : rng.children()) d.rng[name] = rng.read_text(name);
    d.monitors_json = g.read_text("monitors");
    d.case_text = g.read_text("case_text");
    d.case_file = g.read_text("case_file");
    d.overrides = g.read_text("overrides");
    d.case_values = g.read_text("case_values");
    d.case_hash = g.attribute("case_hash");
    d.version = g.attribute("version");
    return d;
}

// ---- fluid ----------------------------------------------------------------------------------

namespace {
std::string show_shape(const std::vector<std::int64_t>& s) {
    return s.size() == 5
               ? fmt::format("{}×{}×{} cells of {}-byte populations", s[0], s[1], s[2], s[4])
               : std::string("an unknown shape");
}
}  // namespace

template <class Real>
FluidCells<Real> fluid_cells(const lbm::Fluid<Real>& fl) {
    constexpr int Q = lbm::d3q19::Q;
    FluidCells<Real> c;
    c.n = {fl.nx(), fl.ny(), fl.nz()};
    c.steps = fl.steps_taken();
    const std::size_t cells = std::size_t(c.n[0]) * c.n[1] * c.n[2];
    c.populations.resize(cells * Q);
    std::size_t k = 0;
    for (int z = 0; z < c.n[2]; ++z)
        for (int y = 0; y < c.n[1]; ++y)
            for (int x = 0; x < c.n[0]; ++x)
                for (int q = 0; q < Q; ++q)
                    // A solid cell's slots hold what streaming left there, which no step reads
                    // and which depends on the rank blocks (a cut's neighbour writes its halo
                    // instead): stored as 0, so every rank grid writes the same file.
                    c.populations[k++] =
                        fl.is_fluid(x, y, z) ? fl.stored_population(q, x, y, z) : Real(0);
    c.viscosity = fl.local_viscosity();
    c.force.assign(fl.force_field().begin(), fl.force_field().end());
    if (fl.porous()) {
        c.void_fraction.assign(fl.void_fraction().begin(), fl.void_fraction().end());
        c.drag_coefficient.assign(fl.drag_coefficient().begin(), fl.drag_coefficient().end());
        c.porous_velocity.assign(fl.porous_velocity().begin(), fl.porous_velocity().end());
    }
    return c;
}

template <class Real>
void restore_fluid_cells(const FluidCells<Real>& c, const std::array<int, 3>& offset,
                         lbm::Fluid<Real>& fl, const std::string& file) {
    constexpr int Q = lbm::d3q19::Q;
    const std::array<int, 3> n{fl.nx(), fl.ny(), fl.nz()};
    for (int a = 0; a < 3; ++a)
        if (offset[std::size_t(a)] < 0 ||
            offset[std::size_t(a)] + n[std::size_t(a)] > c.n[std::size_t(a)])
            throw InputError(fmt::format(
                "{}: this rank's block does not lie in the checkpoint's lattice", file));
    if (c.porous() != fl.porous())
        throw InputError(fmt::format(
            "{}: the checkpoint's fluid is {} but this case's is {}: it was written by a run of "
            "another simulation.mode; restart with the case that wrote it, or start afresh without "
            "--restart",
            file, c.porous() ? "volume-averaged (unresolved)" : "plain",
            fl.porous() ? "volume-averaged (unresolved)" : "plain"));
    const std::size_t gcells = std::size_t(c.n[0]) * c.n[1] * c.n[2];
    const auto global = [&](int x, int y, int z) {
        return std::size_t(x + offset[0]) +
               std::size_t(c.n[0]) *
                   (std::size_t(y + offset[1]) + std::size_t(c.n[1]) * std::size_t(z + offset[2]));
    };
    // The parity first: it says which slot each f*_q goes to.
    fl.set_steps_taken(c.steps);
    for (int z = 0; z < n[2]; ++z)
        for (int y = 0; y < n[1]; ++y)
            for (int x = 0; x < n[0]; ++x) {
                const Real* f = &c.populations[global(x, y, z) * Q];
                for (int q = 0; q < Q; ++q) fl.set_stored_population(q, x, y, z, f[q]);
            }
    const std::size_t cells = std::size_t(n[0]) * n[1] * n[2];
    auto block = [&](const std::vector<double>& all, int per_cell) {
        std::vector<double> out(cells * std::size_t(per_cell));
        std::size_t k = 0;
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x)
                    for (int j = 0; j < per_cell; ++j)
                        out[k++] = all[global(x, y, z) * std::size_t(per_cell) + std::size_t(j)];
        return out;
    };
    if (!c.viscosity.empty()) {
        if (c.viscosity.size() != gcells)
            throw InputError(fmt::format(
                "{}: /fluid/local_viscosity holds {} values for {} cells: the file is damaged",
                file, c.viscosity.size(), gcells));
        fl.restore_local_viscosity(block(c.viscosity, 1));
    }
    if (c.force.empty()) {
        fl.disable_force_field();
    } else {
        if (c.force.size() != 3 * gcells)
            throw InputError(fmt::format(
                "{}: /fluid/force_field holds {} values for {} cells: the file is damaged", file,
                c.force.size(), gcells));
        fl.enable_force_field();
        const auto mine = block(c.force, 3);
        std::copy(mine.begin(), mine.end(), fl.force_field().begin());
    }
    if (c.porous()) {
        if (c.void_fraction.size() != gcells || c.drag_coefficient.size() != gcells ||
            c.porous_velocity.size() != 3 * gcells)
            throw InputError(fmt::format(
                "{}: /fluid holds {} void fractions, {} drag coefficients and {} velocity "
                "components for {} cells: the file is damaged",
                file, c.void_fraction.size(), c.drag_coefficient.size(), c.porous_velocity.size(),
                gcells));
        fl.restore_porous(block(c.void_fraction, 1), block(c.drag_coefficient, 1),
                          block(c.porous_velocity, 3));
    }
}

namespace {
h5::CellBox box_of(const std::array<int, 3>& lattice, const std::array<int, 3>& lo,
                   const std::array<int, 3>& n, int per_cell) {
    h5::CellBox b;
    for (std::size_t a = 0; a < 3; ++a) b.lattice[a] = lattice[a], b.lo[a] = lo[a], b.n[a] = n[a];
    b.per_cell = per_cell;
    return b;
}
}  // namespace

template <class Real>
void save_fluid(h5::Location& g, const lbm::Fluid<Real>& fl, std::array<int, 3> global,
                std::array<int, 3> offset) {
    const std::array<int, 3> n{fl.nx(), fl.ny(), fl.nz()};
    if (global == std::array<int, 3>{0, 0, 0}) global = n;
    const FluidCells<Real> c = fluid_cells(fl);
    // The first block (rank 0's) describes the lattice; the others add their slabs.
    const bool first = !g.has("shape");
    if (first) {
        const std::vector<std::int64_t> shape{global[0], global[1], global[2], lbm::d3q19::Q,
                                              std::int64_t(sizeof(Real))};
        g.write("shape", std::span<const std::int64_t>(shape));
        put_one<std::int64_t>(g, "steps_taken", c.steps);
    }
    auto put = [&](const char* name, const auto& v, int per_cell) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        if (!v.empty())
            g.write_box(name, box_of(global, offset, n, per_cell), std::span<const T>(v));
        else if (first)
            g.write(name, std::span<const T>(v));  // the field is off: an empty dataset
    };
    // Per interior cell, f*_q as stored ([cell][q], x fastest): no ghost, padding or parity.
    put("cell_populations", c.populations, lbm::d3q19::Q);
    // The local ν each cell relaxes with at the next step (a local viscosity policy).
    put("local_viscosity", c.viscosity, 1);
    // The per-cell force of a coupling enters the half-force-corrected velocity that the next
    // step's forcing interpolates, so it is state too (empty when disabled).
    put("force_field", c.force, 3);
    if (c.porous()) {
        put("void_fraction", c.void_fraction, 1);
        put("drag_coefficient", c.drag_coefficient, 1);
        put("porous_velocity", c.porous_velocity, 3);
    }
}

template <class Real>
void load_fluid(const h5::Location& g, lbm::Fluid<Real>& fl, std::array<int, 3> global,
                std::array<int, 3> offset) {
    const std::array<int, 3> n{fl.nx(), fl.ny(), fl.nz()};
    if (global == std::array<int, 3>{0, 0, 0}) global = n;
    if (!g.has("cell_populations"))
        throw InputError(fmt::format(
            "{}: /fluid has no cell_populations: the checkpoint was written by an older bridgelb "
            "(its populations in the storage layout); restart with the build that wrote it, or "
            "start afresh without --restart",
            g.file_name()));
    const auto shape = g.read<std::int64_t>("shape");
    if (shape.size() != 5 || shape[3] != lbm::d3q19::Q)
        throw InputError(fmt::format("{}: /fluid/shape is {}: the file is damaged", g.file_name(),
                                     show_shape(shape)));
    if (shape[4] != std::int64_t(sizeof(Real)))
        throw InputError(fmt::format(
            "{}: the checkpoint's populations are {}-byte values but this run stores {}-byte ones: "
            "restart with the lattice precision that wrote it",
            g.file_name(), shape[4], sizeof(Real)));
    const std::array<int, 3> stored{int(shape[0]), int(shape[1]), int(shape[2])};
    if (stored != global)
        throw InputError(fmt::format(
            "{}: the checkpoint's lattice is {}×{}×{} cells but this case gives {}×{}×{}: the "
            "lattice keys (lattice.dx, lattice.cells_across, geometry) differ; restart with the "
            "case that wrote it, or start afresh without --restart",
            g.file_name(), stored[0], stored[1], stored[2], global[0], global[1], global[2]));
    // Only this block's slabs are read: no rank holds the whole lattice.
    FluidCells<Real> c;
    c.n = n;
    c.steps = one_int(g, "steps_taken");
    auto get = [&](const char* name, auto& v, int per_cell) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        if (g.size_of(name) == 0) return v.clear();
        v = g.template read_box<T>(name, box_of(global, offset, n, per_cell));
    };
    get("cell_populations", c.populations, lbm::d3q19::Q);
    get("local_viscosity", c.viscosity, 1);
    if (g.has("force_field")) get("force_field", c.force, 3);
    if (g.has("void_fraction")) {
        get("void_fraction", c.void_fraction, 1);
        get("drag_coefficient", c.drag_coefficient, 1);
        get("porous_velocity", c.porous_velocity, 3);
    }
    restore_fluid_cells(c, {0, 0, 0}, fl, g.file_name());
}

template FluidCells<double> fluid_cells<double>(const lbm::Fluid<double>&);
template FluidCells<float> fluid_cells<float>(const lbm::Fluid<float>&);
template void restore_fluid_cells<double>(const FluidCells<double>&, const std::array<int, 3>&,
                                          lbm::Fluid<double>&, const std::string&);
template void restore_fluid_cells<float>(const FluidCells<float>&, const std::array<int, 3>&,
                                         lbm::Fluid<float>&, const std::string&);
template void save_fluid<double>(h5::Location&, const lbm::Fluid<double>&, std::array<int, 3>,
                                 std::array<int, 3>);
template void save_fluid<float>(h5::Location&, const lbm::Fluid<float>&, std::array<int, 3>,
                                std::array<int, 3>);
template void load_fluid<double>(const h5::Location&, lbm::Fluid<double>&, std::array<int, 3>,
                                 std::array<int, 3>);
template void load_fluid<float>(const h5::Location&, lbm::Fluid<float>&, std::array<int, 3>,
                                std::array<int, 3>);

// ---- dem ------------------------------------------------------------------------------------

namespace {
// Every member of dem::SystemState, by its name: one place to keep in step with state.hpp.
template <class State, class F>
void for_each_dem_field(State& s, F&& f) {
    f("version", s.version), f("time", s.time), f("steps", s.steps), f("next_id", s.next_id);
    f("skin", s.skin), f("growth", s.growth), f("lists_valid", s.lists_valid);
    f("forces_valid", s.forces_valid);
    f("x", s.x), f("v", s.v), f("w", s.w), f("contact_force", s.contact_force);
    f("contact_torque", s.contact_torque), f("external_force", s.external_force);
    f("external_torque", s.external_torque), f("radius", s.radius), f("mass", s.mass);
    f("radius_programmed", s.radius_programmed), f("temperature", s.temperature);
    f("t_active", s.t_active), f("x_build", s.x_build), f("r_build", s.r_build);
    f("species", s.species), f("id", s.id), f("coordination", s.coordination);
    f("active", s.active), f("fixed", s.fixed);
    f("pair_i", s.pair_i), f("pair_j", s.pair_j), f("pair_shear", s.pair_shear);
    f("pair_roll", s.pair_roll), f("pair_fn", s.pair_fn), f("pair_touch", s.pair_touch);
    f("wall_particle", s.wall_particle), f("wall_index", s.wall_index), f("wall_slot", s.wall_slot);
    f("wall_shear", s.wall_shear), f("wall_roll", s.wall_roll), f("wall_point", s.wall_point);
    f("wall_fn", s.wall_fn), f("wall_touch", s.wall_touch), f("wall_enabled", s.wall_enabled);
}

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
}  // namespace

void save_dem(h5::Location& g, const dem::SystemState& st) {
    for_each_dem_field(st, [&](const char* name, const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (IsVector<V>::value)
            g.write(name, std::span<const typename V::value_type>(v));
        else
            put_one<V>(g, name, v);
    });
}

dem::SystemState load_dem(const h5::Location& g) {
    dem::SystemState st;
    for_each_dem_field(st, [&](const char* name, auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (IsVector<V>::value) {
            v = g.read<typename V::value_type>(name);
        } else {
            auto one = g.read<V>(name);
            if (one.size() != 1)
                throw InputError(
                    fmt::format("{}: {}/{} should hold one value", g.file_name(), g.path(), name));
            v = one[0];
            // Checked as soon as read: an older layout may lack the fields that follow.
            if (std::string_view(name) == "version" &&
                st.version != dem::SystemState::current_version)
                throw InputError(
                    fmt::format("{}: the DEM state has layout version {}, this bridgelb reads "
                                "version {}: restart "
                                "with the bridgelb version that wrote it ({})",
                                g.file_name(), st.version, dem::SystemState::current_version,
                                "see `bridgelb checkpoint info`"));
        }
    });
    return st;
}

// ---- files ----------------------------------------------------------------------------------

CheckpointWriter::CheckpointWriter(std::string path, const std::string& mode)
    : path_(std::move(path)), tmp_(path_ + ".tmp") {
    file_ = std::make_unique<h5::File>(h5::File::create(tmp_));
    file_->set_attribute("format", kCheckpointFormat);
    file_->set_attribute("mode", mode);
}

CheckpointWriter::~CheckpointWriter() {
    if (committed_) return;
    file_.reset();
    std::error_code ec;
    fs::remove(tmp_, ec);
}

void CheckpointWriter::suspend() {
    file_->close();
    file_.reset();
}

void CheckpointWriter::resume() {
    file_ = std::make_unique<h5::File>(h5::File::open_for_update(tmp_));
}

void CheckpointWriter::commit() {
    file_->set_attribute("complete", "yes");
    file_->close();
    file_.reset();
    fsync_path(tmp_, false);
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec)
        throw RunError(
            fmt::format("checkpoint: cannot rename '{}' to '{}': {}", tmp_, path_, ec.message()));
    fsync_path(parent_folder(path_), true);
    committed_ = true;
}

CheckpointReader::CheckpointReader(const std::string& path)
    : path_(path), file_(h5::File::open(path)) {
    if (!file_.has_attribute("format") || file_.attribute("format") != kCheckpointFormat)
        throw InputError(fmt::format(
            "'{}' is an HDF5 file but not a bridgelb checkpoint (format '{}', expected '{}')", path,
            file_.has_attribute("format") ? file_.attribute("format") : "none", kCheckpointFormat));
    if (!file_.has_attribute("complete"))
        throw InputError(fmt::format(
            "'{}' is an incomplete checkpoint (the run stopped while writing it): use an "
            "earlier checkpoint",
            path));
}

h5::Location CheckpointReader::part(const std::string& name) const {
    if (!file_.has(name))
        throw InputError(fmt::format(
            "'{}' holds no '{}' part (it was written by a '{}' run): restart it with a case "
            "of that mode",
            path_, name, mode()));
    return file_.group(name);
}

// ---- comparison -----------------------------------------------------------------------------

namespace {

// With a tolerance (floating-point datasets): the values may differ by tol × the dataset's
// largest magnitude in either file; the largest such relative difference is kept in `worst`.
struct Tolerance {
    double rel = 0;
    double worst = 0;
    std::string worst_at;
};

template <class T>
bool same_bits(const h5::Location& a, const h5::Location& b, const std::string& name,
               std::string& detail, Tolerance& tol, const std::string& full) {
    const auto x = a.read<T>(name), y = b.read<T>(name);
    if (x.size() != y.size()) {
        detail = fmt::format("{} vs {} values", x.size(), y.size());
        return false;
    }
    if constexpr (std::is_floating_point_v<T>) {
        if (tol.rel > 0) {
            double scale = 0, worst = 0;
            std::size_t count = 0, first = x.size();
            for (std::size_t i = 0; i < x.size(); ++i)
                scale = std::max({scale, std::abs(double(x[i])), std::abs(double(y[i]))});
            for (std::size_t i = 0; i < x.size(); ++i) {
                const double d = std::abs(double(x[i]) - double(y[i]));
                // NaN in one file only, or a difference beyond the tolerance
                const bool nan = std::isnan(double(x[i])) != std::isnan(double(y[i]));
                if (nan || d > tol.rel * scale) count += 1, first = std::min(first, i);
                if (scale > 0 && d / scale > worst) worst = d / scale;
            }
            if (worst > tol.worst) tol.worst = worst, tol.worst_at = full;
            if (count == 0) return true;
            detail = fmt::format(
                "{} of {} values differ by more than {:g} of the largest |value| {:.6g}, first "
                "at [{}]: {:.17g} vs {:.17g}",
                count, x.size(), tol.rel, scale, first, double(x[first]), double(y[first]));
            return false;
        }
    }
    for (std::size_t i = 0; i < x.size(); ++i)
        if (std::memcmp(&x[i], &y[i], sizeof(T)) != 0) {
            std::size_t count = 0;
            for (std::size_t j = i; j < x.size(); ++j)
                count += std::memcmp(&x[j], &y[j], sizeof(T)) != 0;
            if constexpr (std::is_floating_point_v<T>)
                detail = fmt::format("{} of {} values differ, first at [{}]: {:.17g} vs {:.17g}",
                                     count, x.size(), i, double(x[i]), double(y[i]));
            else
                detail = fmt::format("{} of {} values differ, first at [{}]: {} vs {}", count,
                                     x.size(), i, (long long)x[i], (long long)y[i]);
            return false;
        }
    return true;
}

// Two JSON values alike but for their numbers, each within tol of the larger magnitude of the
// pair; `worst` gets the largest relative difference.
bool close_json(const nlohmann::json& x, const nlohmann::json& y, double rel, double& worst) {
    if (x.is_number() && y.is_number()) {
        const double u = x.get<double>(), v = y.get<double>();
        const double scale = std::max(std::abs(u), std::abs(v)), d = std::abs(u - v);
        if (scale > 0) worst = std::max(worst, d / scale);
        return d <= rel * scale;
    }
    if (x.type() != y.type()) return false;
    if (x.is_object()) {
        if (x.size() != y.size()) return false;
        for (auto it = x.begin(); it != x.end(); ++it)
            if (!y.contains(it.key()) || !close_json(it.value(), y.at(it.key()), rel, worst))
                return false;
        return true;
    }
    if (x.is_array()) {
        if (x.size() != y.size()) return false;
        for (std::size_t i = 0; i < x.size(); ++i)
            if (!close_json(x[i], y[i], rel, worst)) return false;
        return true;
    }
    return x == y;
}

// A text dataset that holds JSON in both files: compared as JSON (returns false, leaving the
// bitwise comparison to the caller, when either is not JSON).
bool same_json(const h5::Location& a, const h5::Location& b, const std::string& name,
               std::string& detail, Tolerance& tol, const std::string& full, bool& same) {
    const auto x = nlohmann::json::parse(a.read_text(name), nullptr, false);
    const auto y = nlohmann::json::parse(b.read_text(name), nullptr, false);
    if (x.is_discarded() || y.is_discarded()) return false;
    double worst = 0;
    same = close_json(x, y, tol.rel, worst);
    if (worst > tol.worst) tol.worst = worst, tol.worst_at = full;
    if (!same)
        detail = fmt::format("JSON that differs beyond {:g} (keys, strings, or a number)", tol.rel);
    return true;
}

void compare_groups(const h5::Location& a, const h5::Location& b, std::vector<std::string>& out,
                    Tolerance& tol) {
    static const std::vector<std::string> skip = {"/driver/case_text", "/driver/case_file",
                                                  "/driver/overrides"};
    const auto na = a.children(), nb = b.children();
    for (auto& n : na)
        if (std::find(nb.begin(), nb.end(), n) == nb.end())
            out.push_back(fmt::format("{}/{}: only in the first", a.path(), n));
    for (auto& n : nb)
        if (std::find(na.begin(), na.end(), n) == na.end())
            out.push_back(fmt::format("{}/{}: only in the second", b.path(), n));
    for (auto& n : na) {
        if (std::find(nb.begin(), nb.end(), n) == nb.end()) continue;
        const std::string full = (a.path() == "/" ? "" : a.path()) + "/" + n;
        if (std::find(skip.begin(), skip.end(), full) != skip.end()) continue;
        if (a.is_group(n) != b.is_group(n)) {
            out.push_back(full + ": a group in one file, a dataset in the other");
            continue;
        }
        if (a.is_group(n)) {
            compare_groups(a.group(n), b.group(n), out, tol);
            continue;
        }
        const std::string ta = a.element_type(n), tb = b.element_type(n);
        if (ta != tb) {
            out.push_back(fmt::format("{}: {} vs {}", full, ta, tb));
            continue;
        }
        std::string detail;
        bool same = true;
        if (ta == "float64")
            same = same_bits<double>(a, b, n, detail, tol, full);
        else if (ta == "float32")
            same = same_bits<float>(a, b, n, detail, tol, full);
        else if (ta == "int64")
            same = same_bits<std::int64_t>(a, b, n, detail, tol, full);
        else if (ta == "uint8" && tol.rel > 0 && same_json(a, b, n, detail, tol, full, same))
            ;  // JSON text (the loop's monitors): its numbers within the tolerance
        else if (ta == "uint8")
            same = same_bits<std::uint8_t>(a, b, n, detail, tol, full);
        else
            detail = "unsupported element type", same = false;
        if (!same) out.push_back(full + ": " + detail);
    }
    for (auto& attr : a.attribute_names()) {
        if (attr == "version") continue;
        if (!b.has_attribute(attr))
            out.push_back(fmt::format("{} attribute {}: only in the first", a.path(), attr));
        else if (a.attribute(attr) != b.attribute(attr))
            out.push_back(fmt::format("{} attribute {}: '{}' vs '{}'", a.path(), attr,
                                      a.attribute(attr), b.attribute(attr)));
    }
}

}  // namespace

std::vector<std::string> compare_checkpoints(const std::string& a, const std::string& b,
                                             double tolerance, CompareReport* report,
                                             const std::vector<std::string>& parts) {
    if (!(tolerance >= 0) || tolerance >= 1)
        throw InputError(fmt::format(
            "checkpoint compare --tolerance {:g}: give a relative tolerance in [0, 1), e.g. 1e-9 "
            "(0: bitwise)",
            tolerance));
    CheckpointReader ra(a), rb(b);
    std::vector<std::string> out;
    Tolerance tol{tolerance, 0.0, {}};
    if (parts.empty()) {
        compare_groups(ra.file(), rb.file(), out, tol);
    } else {
        for (const auto& p : parts) {
            for (const auto* r : {&ra, &rb})
                if (!r->has(p) || !r->file().is_group(p))
                    throw InputError(fmt::format(
                        "checkpoint compare --part {}: '{}' has no such part (it has: {})", p,
                        r->path(), fmt::join(r->file().children(), ", ")));
            compare_groups(ra.part(p), rb.part(p), out, tol);
        }
    }
    if (report) report->largest = tol.worst, report->largest_at = tol.worst_at;
    return out;
}

// ---- rotation -------------------------------------------------------------------------------

std::string checkpoint_path(const std::string& folder, const std::string& name, long long step) {
    return fmt::format("{}/{}_step{:010d}.h5", folder, name, step);
}

std::vector<std::string> list_checkpoints(const std::string& folder, const std::string& name) {
    std::vector<std::string> out;
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return out;
    const std::string prefix = name + "_step";
    for (auto& e : fs::directory_iterator(folder, ec)) {
        const std::string f = e.path().filename().string();
        if (f.size() == prefix.size() + 13 && f.starts_with(prefix) && f.ends_with(".h5") &&
            std::all_of(f.begin() + prefix.size(), f.end() - 3,
                        [](char c) { return c >= '0' && c <= '9'; }))
            out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());  // zero-padded step numbers: name order is step order
    return out;
}

void prune_checkpoints(const std::string& folder, const std::string& name, int keep) {
    auto all = list_checkpoints(folder, name);
    std::error_code ec;
    for (std::size_t i = 0; i + std::size_t(std::max(keep, 1)) < all.size(); ++i)
        fs::remove(all[i], ec);
    // Temporary files of a run that was killed while writing.
    const std::string prefix = name + "_step";
    for (auto& e : fs::directory_iterator(folder, ec)) {
        const std::string f = e.path().filename().string();
        if (f.starts_with(prefix) && f.ends_with(".h5.tmp")) fs::remove(e.path(), ec);
    }
}

}  // namespace bridgelb::io
