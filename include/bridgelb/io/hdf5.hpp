#pragma once
// Thin RAII wrappers over the HDF5 C API, for checkpoints: files, groups, 1-D datasets of
// double / float / int64 / uint8, and string attributes. Every handle closes itself.
//
//   auto f = io::h5::File::create(path);             // truncates; RunError if it cannot
//   auto g = f.create_group("fluid");
//   g.write("populations", std::span<const double>(pops));
//   g.set_attribute("law", "power-law");
//   ...
//   auto r = io::h5::File::open(path);               // InputError naming the file when it is
//   auto v = r.group("fluid").read<double>("populations");   // missing, truncated or not HDF5
//
// A lattice's per-cell values are one 1-D dataset, [cell][per_cell] with x fastest; a box of
// cells (one MPI rank's block) is written into and read from its part of it (write_box,
// read_box), so no process needs the whole lattice in memory.
//
// HDF5's own error stack printing is switched off: failures become exceptions with the file,
// the object and what to do. Reading a missing or mistyped object is an InputError (the file is
// the user's input); failing to write is a RunError.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace bridgelb::io::h5 {

using hid = std::int64_t;  // hid_t of HDF5 ≥ 1.10, without including hdf5.h here

/// An owned HDF5 identifier, closed with the function matching its kind.
class Handle {
  public:
    enum class Kind { file, group, dataset, dataspace, attribute, datatype, plist };
    Handle() = default;
    Handle(hid id, Kind k) : id_(id), kind_(k) {}
    Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { close(); }
    void close() noexcept;
    /// Gives up ownership without closing.
    hid release() noexcept {
        const hid i = id_;
        id_ = -1;
        return i;
    }
    hid id() const { return id_; }
    bool valid() const { return id_ >= 0; }

  private:
    hid id_ = -1;
    Kind kind_ = Kind::file;
};

/// A box of cells in a lattice whose values are stored [cell][per_cell], x fastest: the box's
/// values in the same order are its part of the lattice's dataset.
struct CellBox {
    std::array<std::int64_t, 3> lattice{0, 0, 0};  ///< the whole lattice, cells per axis
    std::array<std::int64_t, 3> lo{0, 0, 0};       ///< the box's first cell
    std::array<std::int64_t, 3> n{0, 0, 0};        ///< the box's cells per axis
    std::int64_t per_cell = 1;
    std::int64_t lattice_values() const { return lattice[0] * lattice[1] * lattice[2] * per_cell; }
    std::int64_t box_values() const { return n[0] * n[1] * n[2] * per_cell; }
};

/// A file or a group: something that holds datasets, attributes and groups.
class Location {
  public:
    /// `file` and `path` name it in messages ("ckpt.h5", "/fluid").
    Location(Handle h, std::string file, std::string path)
        : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)) {}
    Location(Location&&) noexcept = default;
    Location& operator=(Location&&) noexcept = default;

    Location create_group(const std::string& name);
    Location group(const std::string& name) const;  ///< InputError when absent
    bool has(const std::string& name) const;        ///< a link (group or dataset) of that name

    void write(const std::string& name, std::span<const double> v);
    void write(const std::string& name, std::span<const float> v);
    void write(const std::string& name, std::span<const std::int64_t> v);
    void write(const std::string& name, std::span<const std::uint8_t> v);
    /// Writes `v` (box.box_values() of them) into the box's part of the 1-D dataset `name`,
    /// which is created with box.lattice_values() elements when absent (the first box written).
    /// RunError on a size mismatch or a failed write.
    void write_box(const std::string& name, const CellBox& box, std::span<const double> v);
    void write_box(const std::string& name, const CellBox& box, std::span<const float> v);
    /// The box's part of the 1-D dataset `name`, which must hold box.lattice_values() elements
    /// of type T (InputError naming the file otherwise).
    template <class T>
    std::vector<T> read_box(const std::string& name, const CellBox& box) const;
    /// Reads a whole 1-D dataset; InputError when absent or of another element type.
    template <class T>
    std::vector<T> read(const std::string& name) const;
    /// Element count of a 1-D dataset (InputError when absent).
    std::size_t size_of(const std::string& name) const;
    /// Element type of a dataset: "float64", "float32", "int64", "uint8" or "other".
    std::string element_type(const std::string& name) const;
    /// Names of the links (groups and datasets) directly below, in name order.
    std::vector<std::string> children() const;
    bool is_group(const std::string& name) const;

    /// Long text (case files, JSON) as a uint8 dataset: attributes are limited to 64 kB.
    void write_text(const std::string& name, const std::string& text);
    std::string read_text(const std::string& name) const;

    void set_attribute(const std::string& name, const std::string& value);
    std::string attribute(const std::string& name) const;  ///< InputError when absent
    bool has_attribute(const std::string& name) const;
    std::vector<std::string> attribute_names() const;

    const std::string& file_name() const { return file_; }
    const std::string& path() const { return path_; }
    hid id() const { return h_.id(); }

  protected:
    std::string where(const std::string& name) const;  ///< "file:/group/name"
    /// InputError when absent or not a dataset.
    Handle open_dataset(const std::string& name) const;
    Handle h_;
    std::string file_, path_;
};

class File : public Location {
  public:
    /// Creates (truncates) `path` for writing. RunError when it cannot.
    static File create(const std::string& path);
    /// Opens `path` read-only. InputError naming the file when it is absent, unreadable,
    /// truncated or not HDF5.
    static File open(const std::string& path);
    /// Opens an existing file for writing (a checkpoint that the ranks fill in turn). RunError
    /// when it cannot.
    static File open_for_update(const std::string& path);
    /// Flushes HDF5's buffers to the operating system.
    void flush();
    /// Closes the file (idempotent); RunError when the final write fails.
    void close();

  private:
    using Location::Location;
};

extern template std::vector<double> Location::read<double>(const std::string&) const;
extern template std::vector<float> Location::read<float>(const std::string&) const;
extern template std::vector<std::int64_t> Location::read<std::int64_t>(const std::string&) const;
extern template std::vector<std::uint8_t> Location::read<std::uint8_t>(const std::string&) const;
extern template std::vector<double> Location::read_box<double>(const std::string&,
                                                               const CellBox&) const;
extern template std::vector<float> Location::read_box<float>(const std::string&,
                                                             const CellBox&) const;

}  // namespace bridgelb::io::h5
