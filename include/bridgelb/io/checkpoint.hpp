#pragma once
// Checkpoints: one HDF5 file holding the whole evolving state of a run, so that
// `bridgelb run CASE --restart FILE` continues it bitwise (same build, same thread count).
//
// Layout (format "bridgelb-checkpoint 3"; 2 held the fluid in its storage layout, 1 the
// two-lattice pull layout):
//   /                 attributes format, complete ("yes", written last), mode
//   /driver           step, time, RNG streams (std::mt19937_64 text), monitors (JSON), the case
//                     text, its overrides, its identity hash and key values, the bridgelb version
//   /fluid            cell_populations (f*_q of every interior cell as stored, solid cells 0,
//   [cell][q], x
//                     fastest: FluidCells, independent of the AA parity and of rank blocks),
//                     local_viscosity (the ν each cell relaxes with next; empty when
//                     Newtonian), force_field (a coupling's per-cell force; empty when off),
//                     shape [nx ny nz Q sizeof(Real)], steps_taken; ε, K, U when porous
//   /dem              flat particle arrays and contact history (dem::SystemState)
//
// A file is written under a temporary name, flushed, fsync'ed and renamed (CheckpointWriter),
// so a run killed at any moment leaves either the previous checkpoint or the new one, never a
// half file under the final name. Reading refuses (InputError) a file that is missing,
// truncated, not HDF5, not complete, or of another format version.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bridgelb/dem/state.hpp"
#include "bridgelb/io/hdf5.hpp"
#include "bridgelb/lbm/fluid.hpp"

namespace bridgelb::io {

inline constexpr const char* kCheckpointFormat = "bridgelb-checkpoint 3";

/// What a driver keeps besides the fluid and the particles.
struct DriverState {
    std::string mode;                        ///< "fluid", "dem", "coupled"
    long long step = 0;                      ///< driver steps taken
    double time_s = 0;                       ///< simulated time (s)
    std::map<std::string, std::string> rng;  ///< stream name → std::mt19937_64 state (operator<<)
    std::string monitors_json = "{}";        ///< running monitors the driver needs to go on
    std::string case_text, case_file, overrides;  ///< the case as given (overrides: "k=v" lines)
    std::string case_hash;    ///< identity of the case's effective values (case_identity)
    std::string case_values;  ///< those values, "key = value" per line, for "what differs"
    std::string version;      ///< bridgelb version that wrote the file
};

void save_driver(h5::Location& group, const DriverState& d);
DriverState load_driver(const h5::Location& group);

/// The evolving state of a lattice per interior cell (x fastest), independent of the storage
/// layout, the AA parity and the blocks a run is decomposed into (lbm::Fluid::
/// stored_population) with its local ν, force field and porous state: what a checkpoint
/// stores, so that a run restarts on any rank count.
template <class Real>
struct FluidCells {
    std::array<int, 3> n{0, 0, 0};  ///< cells per axis
    long long steps = 0;            ///< steps_taken (the AA parity)
    std::vector<Real> populations;  ///< [cell][q], f*_q as stored
    std::vector<double> viscosity;  ///< [cell] local ν the next step relaxes with; empty: none
    std::vector<double> force;      ///< [cell][3] per-cell force field; empty: none
    // The porous formulation (unresolved mode): ε and K of the last step and the U it produced,
    // which the face sweeps and the coupling read before the next step writes them anew. All
    // three empty for a plain fluid.
    std::vector<double> void_fraction;     ///< [cell] ε
    std::vector<double> drag_coefficient;  ///< [cell] K
    std::vector<double> porous_velocity;   ///< [cell][3] superficial U
    bool porous() const { return !void_fraction.empty(); }
};
/// The state of a whole Fluid (on a decomposed run: of its block).
template <class Real>
FluidCells<Real> fluid_cells(const lbm::Fluid<Real>& fl);

/// Writes the block of `cells` that starts at `offset` (the block's first cell in the lattice
/// `cells` covers; {0,0,0} and the same size for a whole lattice) into `fl`, whose step count
/// is set first. `file` names the source in errors.
template <class Real>
void restore_fluid_cells(const FluidCells<Real>& cells, const std::array<int, 3>& offset,
                         lbm::Fluid<Real>& fl, const std::string& file);

/// The fluid part (/fluid): shape, step count and FluidCells' arrays (ε, K and U only for the
/// unresolved mode's porous formulation), each one dataset over the whole lattice. `fl` is the
/// block at `offset` of the lattice `global` (the defaults: fl is the whole lattice). The first
/// block written into a group (rank 0's) writes the shape and step count and creates each
/// dataset at the lattice's size; every block writes its own slabs (h5::Location::write_box).
/// On MPI ranks each rank calls it in turn on the one file (app::Checkpointing::write), so no
/// rank holds more than its block.
template <class Real>
void save_fluid(h5::Location& group, const lbm::Fluid<Real>& fl,
                std::array<int, 3> global = {0, 0, 0}, std::array<int, 3> offset = {0, 0, 0});
/// Writes the stored state of fl's block into `fl`, which must be set up from the same case
/// (geometry, faces, model); only the block's slabs are read. `global` and `offset` as for
/// save_fluid. InputError naming the file when the lattice or precision differs.
template <class Real>
void load_fluid(const h5::Location& group, lbm::Fluid<Real>& fl,
                std::array<int, 3> global = {0, 0, 0}, std::array<int, 3> offset = {0, 0, 0});

/// The DEM part: every array of dem::SystemState as a dataset of its name, the scalars as
/// one-element datasets.
void save_dem(h5::Location& group, const dem::SystemState& st);
/// InputError naming the file when an array is missing or the layout version differs.
dem::SystemState load_dem(const h5::Location& group);

/// A checkpoint being written: to `path` + ".tmp", moved to `path` by commit(). Destroyed
/// without commit(), it removes the temporary file.
class CheckpointWriter {
  public:
    explicit CheckpointWriter(std::string path, const std::string& mode);
    ~CheckpointWriter();
    CheckpointWriter(const CheckpointWriter&) = delete;
    CheckpointWriter& operator=(const CheckpointWriter&) = delete;
    /// A new group for one part ("fluid", "dem", "driver").
    h5::Location part(const std::string& name) { return file_->create_group(name); }
    /// The open file (its root group).
    h5::Location& root() { return *file_; }
    /// Closes the temporary file (path + ".tmp") without committing it, so that another
    /// process (the next MPI rank) can open it for writing (h5::File::open_for_update);
    /// resume() reopens it here.
    void suspend();
    void resume();
    /// Marks the file complete, closes it, fsyncs it, renames it into place and fsyncs the
    /// folder. RunError on failure (the previous checkpoint is untouched).
    void commit();
    const std::string& path() const { return path_; }

  private:
    std::string path_, tmp_;
    std::unique_ptr<h5::File> file_;
    bool committed_ = false;
};

/// A checkpoint opened for reading; validates the format and completeness on open.
class CheckpointReader {
  public:
    explicit CheckpointReader(const std::string& path);
    bool has(const std::string& part) const { return file_.has(part); }
    h5::Location part(const std::string& name) const;  ///< InputError naming the file if absent
    std::string mode() const { return file_.attribute("mode"); }
    const std::string& path() const { return path_; }
    const h5::File& file() const { return file_; }

  private:
    std::string path_;
    h5::File file_;
};

/// Compares two checkpoints dataset by dataset, bitwise, in every group; returns one line per
/// difference (empty: identical). Skipped: /driver's case text, case file, overrides and
/// version (a restarted run may be given another run length on the command line).
/// tolerance > 0: floating-point values may differ by that fraction of their dataset's largest
/// magnitude (runs on other rank counts, whose sums are added in another order); integers and
/// bytes still bitwise. The report gets the largest such relative difference and its dataset.
/// parts: only these top-level parts (e.g. "dem"); empty: all.
struct CompareReport {
    double largest = 0;
    std::string largest_at;
};
std::vector<std::string> compare_checkpoints(const std::string& a, const std::string& b,
                                             double tolerance = 0, CompareReport* report = nullptr,
                                             const std::vector<std::string>& parts = {});

/// Checkpoint files of one run in `folder`: "<name>_step<NNNNNNNNNN>.h5", oldest first.
std::vector<std::string> list_checkpoints(const std::string& folder, const std::string& name);
/// The file name a checkpoint of `step` gets.
std::string checkpoint_path(const std::string& folder, const std::string& name, long long step);
/// Removes all but the newest `keep` checkpoints of the run (and stale temporary files).
void prune_checkpoints(const std::string& folder, const std::string& name, int keep);

}  // namespace bridgelb::io
