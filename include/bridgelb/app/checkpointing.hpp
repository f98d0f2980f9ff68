#pragma once
// The checkpoint policy of one run, shared by the mode drivers (fluid, dem, coupled):
// `[checkpoint] every_steps, keep, folder`, the --restart file and its checks, and the
// SIGINT/SIGTERM stop. A driver's hooks:
//
//   Checkpointing ck(c, opt, "fluid");              // installs the stop-signal handlers
//   if (ck.restarting()) { io::load_fluid(ck.restart().part("fluid"), fl); step =
//   ck.restart_driver().step; ... } for (...) {
//       step...
//       if (ck.due(step) || ck.stop_signal()) path = ck.write(driver_state, [&](auto& w) {
//       ...parts... }); if (int sig = ck.stop_signal()) return ck.stopped(sig, step, t, path);
//   }
#include <functional>
#include <memory>
#include <string>

#include "bridgelb/app/run_options.hpp"
#include "bridgelb/app/signals.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/dem/insertion.hpp"
#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/io/pvd.hpp"

namespace bridgelb::coupling {
class Coupler;
}

namespace bridgelb::coupling {
class Heat;
}

namespace bridgelb::app {

/// A case's identity for restarts: every key's effective value (defaults included, after
/// --set), except the keys a restart may change (restart_may_change).
struct CaseIdentity {
    std::string hash;    ///< 16 hex digits: FNV-1a (64 bit) of `values`
    std::string values;  ///< "key = value" lines in schema order
};
CaseIdentity case_identity(const config::Case& c);
/// How a checkpoint's case (then_values, CaseIdentity::values of the run that wrote it) differs
/// from this run's: `differ` lists the keys whose values differ, or that only one of them has;
/// `defaulted` the keys the checkpoint lacks that this case does not set (set_by_case false):
/// keys of a later bridgelb at their defaults, accepted on restart.
struct CaseDifferences {
    std::vector<std::string> differ, defaulted;
};
CaseDifferences case_differences(const std::string& then_values, const std::string& now_values,
                                 const std::function<bool(const std::string&)>& set_by_case);
/// Run length, output and checkpoint keys: a restart may give them new values.
bool restart_may_change(const std::string& generic_path);

class Checkpointing {
  public:
    /// Reads the [checkpoint] keys; with opt.restart, opens and validates that file (InputError
    /// naming it when unreadable, incomplete, of another mode or of another case).
    Checkpointing(const config::Case& c, const RunOptions& opt, std::string mode);

    bool restarting() const { return reader_ != nullptr; }
    const io::CheckpointReader& restart() const { return *reader_; }
    const io::DriverState& restart_driver() const { return restart_driver_; }

    /// A periodic checkpoint is due after the step that reached `step` from `previous`
    /// (a multiple of checkpoint.every_steps lies in (previous, step]).
    bool due(long long previous, long long step) const;
    bool due(long long step) const { return due(step - 1, step); }
    bool periodic() const { return every_ > 0; }
    /// The stop signal received (SIGINT/SIGTERM), or 0.
    int stop_signal() const { return pending_stop_signal(); }

    /// The driver part with the case identity, mode and version filled in.
    io::DriverState driver_state(long long step, double time_s) const;
    /// Writes a checkpoint of `d.step` (the driver part plus what `parts` adds), keeps the
    /// newest checkpoint.keep, and returns its path. Called by the rank that writes (rank 0).
    std::string write(const io::DriverState& d,
                      const std::function<void(io::CheckpointWriter&)>& parts);
    /// The same with a lattice divided over MPI ranks, collective: rank 0 writes the driver
    /// part and `parts`, then every rank in turn, rank 0 first, writes its blocks into the one
    /// file (`blocks`, given the file's root: io::save_fluid and the like with its block's
    /// place), so no rank holds more than its own block. Returns the path on rank 0, empty on
    /// the others. One rank: write(d, parts) and blocks on the same file.
    std::string write(const io::DriverState& d,
                      const std::function<void(io::CheckpointWriter&)>& parts,
                      const std::function<void(io::h5::Location&)>& blocks);
    /// Prints why the run stopped and how to go on; returns the exit code (128 + signal).
    int stopped(int sig, long long step, double time_s, const std::string& path) const;
    const std::string& folder() const { return folder_; }

  private:
    const config::Case& case_;
    std::string mode_, name_, folder_, out_dir_;
    long long every_ = 0;
    int keep_ = 3;
    CaseIdentity id_;
    std::unique_ptr<io::CheckpointReader> reader_;
    io::DriverState restart_driver_;
    StopSignals signals_;
};

/// A .pvd series that remembers its entries, so a checkpoint can store them and a restart
/// put them back (same add() as io::PvdSeries).
class ResumablePvd {
  public:
    /// On restart, `restored` is the JSON array of [t, file, part] a checkpoint stored.
    ResumablePvd(const std::string& path, const std::string& restored_json = "[]");
    void add(double time_s, const std::string& file_relative, int part = 0);
    std::string entries_json() const;

  private:
    io::PvdSeries pvd_;
    std::string entries_;  // JSON array text
};

/// The injector's random stream goes to d.rng["dem.inject"], its bookkeeping to
/// monitors["inject"]; restore_injector reads them back (InputError when absent).
/// Further inlets (k ≥ 1) go to d.rng["dem.inject.inlet<k>"] and monitors["inject_inlet<k>"].
void save_injectors(const std::vector<dem::Injector>& inj, io::DriverState& d,
                    std::string& monitors_json);
void restore_injectors(std::vector<dem::Injector>& inj, const io::DriverState& d,
                       const std::string& file);

struct CoupledState;
/// The coupled driver's checkpoint: /driver (CoupledState as JSON, the injector, the .pvd
/// entries), /dem (the grains), /coupling (the coupler's fluid and memory), /thermal (the
/// mud's temperature lattice, when the case has one). divided_grains (`--grains divided`):
/// each rank holds its own grains, gathered on rank 0 in id order with their springs (the file
/// a single rank writes, so the run restarts on any rank count, divided or not). Collective.
std::string write_coupled_checkpoint(Checkpointing& ck, const CoupledState& st,
                                     const dem::System& dem, const coupling::Coupler& coupler,
                                     const ResumablePvd& pvd, const coupling::Heat* heat = nullptr,
                                     bool divided_grains = false);
/// Restart of a coupled run: grains, coupler state, temperature and CoupledState from
/// ck.restart(); returns the stored .pvd entries (JSON) for ResumablePvd.
void restore_coupled_run(const Checkpointing& ck, dem::System& dem, coupling::Coupler& coupler,
                         CoupledState& st, coupling::Heat* heat = nullptr);
/// The stored .pvd entries of a restart ("[]" on a fresh start).
std::string restored_pvd_entries(const Checkpointing& ck);

/// `bridgelb checkpoint info FILE` (step, time, mode, case, version, parts), `case FILE` (the
/// stored case text), `compare A B` (bitwise, exit 1 listing what differs).
/// tolerance and parts (compare): io::compare_checkpoints's; 0 and none: bitwise, every part.
int checkpoint_command(const std::string& action, const std::vector<std::string>& files,
                       double tolerance = 0, const std::vector<std::string>& parts = {});

/// On restart, a CSV monitor keeps its header and the rows whose `column` (0: the first) is ≤
/// `upto` (rows a killed run wrote after its last checkpoint are dropped); rewritten atomically.
/// `slack_rel` allows for the rounding of a printed time.
void keep_csv_rows_upto(const std::string& path, double upto, double slack_rel = 0, int column = 0);

}  // namespace bridgelb::app
