#include "bridgelb/io/hdf5.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <type_traits>

#include "bridgelb/core/error.hpp"

namespace bridgelb::io::h5 {
static_assert(std::is_same_v<hid_t, hid>, "bridgelb expects HDF5 >= 1.10 (64-bit hid_t)");

namespace {

// HDF5 prints its whole error stack to stderr by default; our exceptions say what failed.
void quiet() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

template <class T>
struct TypeOf;
template <>
struct TypeOf<double> {
    static hid_t file() { return H5T_IEEE_F64LE; }
    static hid_t mem() { return H5T_NATIVE_DOUBLE; }
    static constexpr const char* name = "float64";
};
template <>
struct TypeOf<float> {
    static hid_t file() { return H5T_IEEE_F32LE; }
    static hid_t mem() { return H5T_NATIVE_FLOAT; }
    static constexpr const char* name = "float32";
};
template <>
struct TypeOf<std::int64_t> {
    static hid_t file() { return H5T_STD_I64LE; }
    static hid_t mem() { return H5T_NATIVE_INT64; }
    static constexpr const char* name = "int64";
};
template <>
struct TypeOf<std::uint8_t> {
    static hid_t file() { return H5T_STD_U8LE; }
    static hid_t mem() { return H5T_NATIVE_UINT8; }
    static constexpr const char* name = "uint8";
};

std::string type_name(hid_t t) {
    const H5T_class_t c = H5Tget_class(t);
    const std::size_t sz = H5Tget_size(t);
    if (c == H5T_FLOAT && sz == 8) return "float64";
    if (c == H5T_FLOAT && sz == 4) return "float32";
    if (c == H5T_INTEGER && sz == 8 && H5Tget_sign(t) == H5T_SGN_2) return "int64";
    if (c == H5T_INTEGER && sz == 1 && H5Tget_sign(t) == H5T_SGN_NONE) return "uint8";
    return "other";
}

template <class T>
void write_dataset(hid_t loc, const std::string& where, const std::string& name,
                   std::span<const T> v) {
    const hsize_t dims[1] = {hsize_t(v.size())};
    Handle space(H5Screate_simple(1, dims, nullptr), Handle::Kind::dataspace);
    if (!space.valid()) throw RunError("HDF5: cannot make a dataspace for " + where);
    Handle d(H5Dcreate2(loc, name.c_str(), TypeOf<T>::file(), space.id(), H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             Handle::Kind::dataset);
    if (!d.valid())
        throw RunError("HDF5: cannot create dataset " + where +
                       " (disk full or read-only folder?)");
    if (!v.empty() &&
        H5Dwrite(d.id(), TypeOf<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
        throw RunError("HDF5: cannot write dataset " + where + " (disk full?)");
}

// The box's values lie in the dataset as one regular pattern per z layer: n[1] runs of
// n[0]·per_cell values, lattice[0]·per_cell apart. Selects layer z of the box in `space`.
void select_layer(hid_t space, const CellBox& b, std::int64_t z) {
    const std::int64_t P = b.per_cell;
    const hsize_t start[1] = {
        hsize_t(((b.lo[2] + z) * b.lattice[1] + b.lo[1]) * b.lattice[0] * P + b.lo[0] * P)};
    const hsize_t stride[1] = {hsize_t(b.lattice[0] * P)}, count[1] = {hsize_t(b.n[1])},
                  block[1] = {hsize_t(b.n[0] * P)};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, stride, count, block);
}

bool box_inside(const CellBox& b) {
    for (int a = 0; a < 3; ++a)
        if (b.lo[std::size_t(a)] < 0 || b.n[std::size_t(a)] < 0 ||
            b.lo[std::size_t(a)] + b.n[std::size_t(a)] > b.lattice[std::size_t(a)])
            return false;
    return b.per_cell > 0;
}

template <class T>
void write_box_dataset(hid_t loc, const std::string& where, const std::string& name,
                       const CellBox& b, std::span<const T> v) {
    if (!box_inside(b) || std::int64_t(v.size()) != b.box_values())
        throw RunError(fmt::format("HDF5: {} values for a box of {}×{}×{} cells × {} in {}",
                                   v.size(), b.n[0], b.n[1], b.n[2], b.per_cell, where));
    Handle d;
    if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0) {
        d = Handle(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), Handle::Kind::dataset);
    } else {
        const hsize_t dims[1] = {hsize_t(b.lattice_values())};
        Handle space(H5Screate_simple(1, dims, nullptr), Handle::Kind::dataspace);
        // The other boxes fill the rest: no fill values written first.
        Handle plist(H5Pcreate(H5P_DATASET_CREATE), Handle::Kind::plist);
        H5Pset_fill_time(plist.id(), H5D_FILL_TIME_NEVER);
        d = Handle(H5Dcreate2(loc, name.c_str(), TypeOf<T>::file(), space.id(), H5P_DEFAULT,
                              plist.id(), H5P_DEFAULT),
                   Handle::Kind::dataset);
    }
    if (!d.valid())
        throw RunError("HDF5: cannot create or open dataset " + where +
                       " (disk full or read-only folder?)");
    Handle file_space(H5Dget_space(d.id()), Handle::Kind::dataspace);
    hsize_t dims = 0;
    H5Sget_simple_extent_dims(file_space.id(), &dims, nullptr);
    if (std::int64_t(dims) != b.lattice_values())
        throw RunError(fmt::format("HDF5: {} holds {} values, its lattice {}", where, dims,
                                   b.lattice_values()));
    const hsize_t layer[1] = {hsize_t(b.n[0] * b.n[1] * b.per_cell)};
    Handle mem(H5Screate_simple(1, layer, nullptr), Handle::Kind::dataspace);
    for (std::int64_t z = 0; z < b.n[2] && layer[0] > 0; ++z) {
        select_layer(file_space.id(), b, z);
        if (H5Dwrite(d.id(), TypeOf<T>::mem(), mem.id(), file_space.id(), H5P_DEFAULT,
                     v.data() + z * std::int64_t(layer[0])) < 0)
            throw RunError("HDF5: cannot write dataset " + where + " (disk full?)");
    }
}

Handle open_file(const std::string& path, unsigned flags) {
    quiet();
    return Handle(H5Fopen(path.c_str(), flags, H5P_DEFAULT), Handle::Kind::file);
}

herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* out) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
}

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* out) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        close();
        id_ = o.id_, kind_ = o.kind_;
        o.id_ = -1;
    }
    return *this;
}

void Handle::close() noexcept {
    if (id_ < 0) return;
    // The close function of each Kind, in the enum's order.
    using Closer = herr_t (*)(hid_t);
    static constexpr Closer closer[] = {H5Fclose, H5Gclose, H5Dclose, H5Sclose,
                                        H5Aclose, H5Tclose, H5Pclose};
    static_assert(std::size(closer) == std::size_t(Kind::plist) + 1);
    closer[std::size_t(kind_)](id_);
    id_ = -1;
}

std::string Location::where(const std::string& name) const {
    return fmt::format("{}:{}{}{}", file_, path_, path_ == "/" ? "" : "/", name);
}

Location Location::create_group(const std::string& name) {
    Handle g(H5Gcreate2(h_.id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             Handle::Kind::group);
    if (!g.valid()) throw RunError("HDF5: cannot create group " + where(name));
    return Location(std::move(g), file_, path_ == "/" ? "/" + name : path_ + "/" + name);
}

bool Location::has(const std::string& name) const {
    return H5Lexists(h_.id(), name.c_str(), H5P_DEFAULT) > 0;
}

bool Location::is_group(const std::string& name) const {
    if (!has(name)) return false;
    hid_t o = H5Oopen(h_.id(), name.c_str(), H5P_DEFAULT);
    if (o < 0) return false;
    const bool g = H5Iget_type(o) == H5I_GROUP;
    H5Oclose(o);
    return g;
}

Location Location::group(const std::string& name) const {
    if (!is_group(name))
        throw InputError(
            fmt::format("{} has no group '{}': it is incomplete or not a bridgelb checkpoint",
                        file_, where(name).substr(file_.size() + 1)));
    Handle g(H5Gopen2(h_.id(), name.c_str(), H5P_DEFAULT), Handle::Kind::group);
    if (!g.valid()) throw InputError("HDF5: cannot open group " + where(name));
    return Location(std::move(g), file_, path_ == "/" ? "/" + name : path_ + "/" + name);
}

void Location::write(const std::string& name, std::span<const double> v) {
    write_dataset(h_.id(), where(name), name, v);
}
void Location::write(const std::string& name, std::span<const float> v) {
    write_dataset(h_.id(), where(name), name, v);
}
void Location::write(const std::string& name, std::span<const std::int64_t> v) {
    write_dataset(h_.id(), where(name), name, v);
}
void Location::write(const std::string& name, std::span<const std::uint8_t> v) {
    write_dataset(h_.id(), where(name), name, v);
}

Handle Location::open_dataset(const std::string& name) const {
    if (!has(name))
        throw InputError(
            fmt::format("{} lacks dataset {}: it is incomplete or not a bridgelb checkpoint", file_,
                        where(name)));
    Handle d(H5Dopen2(h_.id(), name.c_str(), H5P_DEFAULT), Handle::Kind::dataset);
    if (!d.valid()) throw InputError("HDF5: " + where(name) + " is not a dataset");
    return d;
}

std::string Location::element_type(const std::string& name) const {
    const Handle d = open_dataset(name);
    Handle t(H5Dget_type(d.id()), Handle::Kind::datatype);
    return type_name(t.id());
}

std::size_t Location::size_of(const std::string& name) const {
    const Handle d = open_dataset(name);
    Handle space(H5Dget_space(d.id()), Handle::Kind::dataspace);
    if (H5Sget_simple_extent_ndims(space.id()) != 1)
        throw InputError("HDF5: " + where(name) + " is not one-dimensional");
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space.id(), &n, nullptr);
    return std::size_t(n);
}

template <class T>
std::vector<T> Location::read(const std::string& name) const {
    const std::size_t n = size_of(name);
    const std::string type = element_type(name);
    if (type != TypeOf<T>::name)
        throw InputError(fmt::format(
            "{} holds {} values, expected {}: not a checkpoint of this bridgelb version",
            where(name), type, TypeOf<T>::name));
    const Handle d = open_dataset(name);
    std::vector<T> out(n);
    if (n > 0 && H5Dread(d.id(), TypeOf<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(fmt::format("{}: cannot read {} (the file is truncated or damaged)", file_,
                                     where(name)));
    return out;
}
template std::vector<double> Location::read<double>(const std::string&) const;
template std::vector<float> Location::read<float>(const std::string&) const;
template std::vector<std::int64_t> Location::read<std::int64_t>(const std::string&) const;
template std::vector<std::uint8_t> Location::read<std::uint8_t>(const std::string&) const;

void Location::write_box(const std::string& name, const CellBox& box, std::span<const double> v) {
    write_box_dataset(h_.id(), where(name), name, box, v);
}
void Location::write_box(const std::string& name, const CellBox& box, std::span<const float> v) {
    write_box_dataset(h_.id(), where(name), name, box, v);
}

template <class T>
std::vector<T> Location::read_box(const std::string& name, const CellBox& box) const {
    if (!box_inside(box))
        throw InputError(
            fmt::format("{}: a box of {}×{}×{} cells at ({}, {}, {}) lies outside the "
                        "{}×{}×{} lattice of {}",
                        file_, box.n[0], box.n[1], box.n[2], box.lo[0], box.lo[1], box.lo[2],
                        box.lattice[0], box.lattice[1], box.lattice[2], where(name)));
    const std::size_t n = size_of(name);
    if (std::int64_t(n) != box.lattice_values())
        throw InputError(
            fmt::format("{}: {} holds {} values where its lattice has {}: the file is "
                        "damaged",
                        file_, where(name), n, box.lattice_values()));
    const std::string type = element_type(name);
    if (type != TypeOf<T>::name)
        throw InputError(fmt::format(
            "{} holds {} values, expected {}: not a checkpoint of this bridgelb version",
            where(name), type, TypeOf<T>::name));
    const Handle d = open_dataset(name);
    Handle file_space(H5Dget_space(d.id()), Handle::Kind::dataspace);
    const hsize_t layer[1] = {hsize_t(box.n[0] * box.n[1] * box.per_cell)};
    Handle mem(H5Screate_simple(1, layer, nullptr), Handle::Kind::dataspace);
    std::vector<T> out(std::size_t(box.box_values()));
    for (std::int64_t z = 0; z < box.n[2] && layer[0] > 0; ++z) {
        select_layer(file_space.id(), box, z);
        if (H5Dread(d.id(), TypeOf<T>::mem(), mem.id(), file_space.id(), H5P_DEFAULT,
                    out.data() + z * std::int64_t(layer[0])) < 0)
            throw InputError(fmt::format("{}: cannot read {} (the file is truncated or damaged)",
                                         file_, where(name)));
    }
    return out;
}
template std::vector<double> Location::read_box<double>(const std::string&, const CellBox&) const;
template std::vector<float> Location::read_box<float>(const std::string&, const CellBox&) const;

void Location::write_text(const std::string& name, const std::string& text) {
    write(name, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                              text.size()));
}

std::string Location::read_text(const std::string& name) const {
    auto bytes = read<std::uint8_t>(name);
    return std::string(bytes.begin(), bytes.end());
}

std::vector<std::string> Location::children() const {
    std::vector<std::string> names;
    hsize_t idx = 0;
    if (H5Literate(h_.id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_link, &names) < 0)
        throw InputError(fmt::format("{}: cannot list {} (the file is damaged)", file_, path_));
    return names;
}

void Location::set_attribute(const std::string& name, const std::string& value) {
    Handle type(H5Tcopy(H5T_C_S1), Handle::Kind::datatype);
    H5Tset_size(type.id(), std::max<std::size_t>(value.size(), 1));
    H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::dataspace);
    if (H5Aexists(h_.id(), name.c_str()) > 0) H5Adelete(h_.id(), name.c_str());
    Handle a(H5Acreate2(h_.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
             Handle::Kind::attribute);
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    if (!a.valid() || H5Awrite(a.id(), type.id(), padded.data()) < 0)
        throw RunError(fmt::format("HDF5: cannot write attribute '{}' of {} (longer than 64 kB?)",
                                   name, where("")));
}

bool Location::has_attribute(const std::string& name) const {
    return H5Aexists(h_.id(), name.c_str()) > 0;
}

std::string Location::attribute(const std::string& name) const {
    if (!has_attribute(name))
        throw InputError(fmt::format(
            "{}: {} has no attribute '{}': the file is incomplete or not a bridgelb checkpoint",
            file_, path_, name));
    Handle a(H5Aopen(h_.id(), name.c_str(), H5P_DEFAULT), Handle::Kind::attribute);
    Handle type(H5Aget_type(a.id()), Handle::Kind::datatype);
    if (!a.valid() || H5Tget_class(type.id()) != H5T_STRING || H5Tis_variable_str(type.id()) > 0)
        throw InputError(fmt::format("{}: attribute '{}' of {} is not a fixed-length string", file_,
                                     name, path_));
    std::string s(H5Tget_size(type.id()), '\0');
    if (H5Aread(a.id(), type.id(), s.data()) < 0)
        throw InputError(fmt::format("{}: cannot read attribute '{}' of {}", file_, name, path_));
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
}

std::vector<std::string> Location::attribute_names() const {
    std::vector<std::string> names;
    hsize_t idx = 0;
    H5Aiterate2(h_.id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute, &names);
    return names;
}

File File::create(const std::string& path) {
    quiet();
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), Handle::Kind::file);
    if (!f.valid())
        throw RunError(fmt::format(
            "cannot create HDF5 file '{}': is the folder writable and is there disk space?", path));
    return File(std::move(f), path, "/");
}

File File::open(const std::string& path) {
    quiet();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError(fmt::format(
            "'{}' does not exist or is not a file: give the path of a checkpoint (.h5)", path));
    if (H5Fis_hdf5(path.c_str()) <= 0)
        throw InputError(fmt::format(
            "'{}' is not an HDF5 file (empty, truncated at the start, or another format): "
            "give a checkpoint written by bridgelb",
            path));
    Handle f = open_file(path, H5F_ACC_RDONLY);
    if (!f.valid())
        throw InputError(fmt::format(
            "'{}' cannot be opened as HDF5 (truncated or damaged, e.g. copied while it was "
            "written): use an earlier checkpoint",
            path));
    return File(std::move(f), path, "/");
}

File File::open_for_update(const std::string& path) {
    Handle f = open_file(path, H5F_ACC_RDWR);
    if (!f.valid())
        throw RunError(fmt::format(
            "cannot open HDF5 file '{}' for writing: is the folder writable and shared by every "
            "rank (checkpoint.folder on a file system all ranks see)?",
            path));
    return File(std::move(f), path, "/");
}

void File::flush() {
    if (h_.valid() && H5Fflush(h_.id(), H5F_SCOPE_GLOBAL) < 0)
        throw RunError("HDF5: cannot flush '" + file_ + "' (disk full?)");
}

void File::close() {
    if (!h_.valid()) return;
    const herr_t rc = H5Fclose(h_.release());  // released first: a failed close is not retried
    if (rc < 0) throw RunError("HDF5: closing '" + file_ + "' failed (disk full?)");
}

}  // namespace bridgelb::io::h5
