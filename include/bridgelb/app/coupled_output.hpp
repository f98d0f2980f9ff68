#pragma once
// What the coupled run (run_coupled.hpp) writes: the loss-rate CSV (<name>_loss.csv: one row
// per sample of the study's loss monitor, then the flow through every other open face), the
// per-grain hydrodynamic forces (<name>_grains.csv), fluid VTI frames, grain VTP frames and the
// contact network (VTP) in one PVD series (<name>.pvd: parts 0, 1, 2, so ParaView opens them
// side by side), the JSON summary (<name>_summary.json), the progress line's monitors and the
// closing verdict on stdout. Fluid frames, grain frames (with the contacts) and the grains CSV
// each have their own switch and interval (output.vtk, output.particles, output.grains_csv).
// On a restart the CSVs keep the rows up to the checkpoint.
#include <cstdint>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/coupled_setup.hpp"
#include "bridgelb/app/progress.hpp"
#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/app/run_options.hpp"
#include "bridgelb/coupling/coupler.hpp"
#include "bridgelb/study/bridges.hpp"
#include "bridgelb/study/snapshot.hpp"

namespace bridgelb::coupling {
class Heat;
}

namespace bridgelb::app {

class CoupledOutput {
  public:
    /// fh, th: the loop's hydrodynamic loads of the last step per grain (shown in the frames).
    /// The references outlive the output.
    CoupledOutput(const config::Case& c, const coupling::LatticeSetup& s,
                  const units::Converter& conv, const CoupledSetup& p, const RunOptions& opt,
                  const Checkpointing& ck, CoupledState& st, const dem::System& dem,
                  const coupling::Coupler& coupler, std::vector<Vec3>& fh, std::vector<Vec3>& th);

    /// A loss-monitor sample of the present state (snapshot, Δp, regions, bridge) and its CSV row.
    void monitor();
    /// The fluid frame, the grain frame (and its contacts) and the grains CSV rows that are due
    /// at the present step, each by its own interval.
    void write_due();
    /// Each output that is switched on and not yet written at the present step (the first
    /// step, the last, a stopped run).
    void write_all();
    /// Writes <name>_summary.json and returns it. A case without a fracture reports its
    /// domain as its one region and no loss-rate verdict (no Q/Q0, bridge or "study").
    nlohmann::json summary(const std::string& status, const RunEnd& end, const Progress& progress);
    /// The monitors of the progress line (after monitor()).
    std::string progress_monitors() const;
    /// The closing lines on stdout.
    void verdict(const RunEnd& end, const Progress& progress) const;

    /// Rank 0's (the other ranks of a run on MPI ranks write nothing).
    ResumablePvd& pvd() { return *pvd_; }
    /// The mud's temperature field, when the case has one: T in the fluid frames, its
    /// figures in the summary.
    void set_heat(const coupling::Heat* heat) { heat_ = heat; }
    long long lost() const { return p_.loss_face >= 0 ? st_.left[p_.loss_face] : 0; }
    /// The grains are divided between the MPI ranks (`--grains divided`): each rank holds its
    /// own and copies; the frames, the CSV and the study's snapshot gather them on rank 0, which
    /// gives the snapshot's figures to the other ranks (every call below is collective then).
    void set_divided(bool on) { divided_ = on; }
    double q_ratio() const { return last_ratio_; }

  private:
    /// The study's pressure drop across the fracture (study::fracture_pressure_drop) from each
    /// rank's block. Collective on ranks.
    double pressure_drop();
    const coupling::Heat* heat_ = nullptr;
    bool divided_ = false;
    long long present_ = 0;              // grains in the run (all ranks'), as of the last monitor()
    long long regions_[2] = {0, 0};      // divided: rank 0's wellbore / fracture counts
    long long first_bridge_grains_ = 0;  // divided: rank 0's first bridge's grains
    /// The grains as one rank holds them all: this rank's (replicated), or every rank's own
    /// gathered on rank 0 in id order, with their contacts and the step's loads when asked
    /// (divided; collective, the other ranks get none).
    struct Grains {
        dem::Particles gathered;
        std::vector<dem::ContactInfo> contacts;
        std::vector<Vec3> fh, th;
    };
    Grains gather(bool contacts, bool loads) const;
    const dem::Particles& particles_of(const Grains& g) const {
        return divided_ ? g.gathered : dem_.particles();
    }
    void region_counts(long long& wellbore, long long& fracture) const;
    std::string domain_region() const;  ///< without a fracture: the shape ("box", "pipe")
    std::string faces_left() const;     ///< "N left through F" for every open face
    long long other_out() const;
    void write_fluid();
    void write_grains();  // the grain frame and its contacts
    void write_grain_frame_pieces(const Grains& g);  // divided grains: one piece per rank
    void write_grains_csv();

    /// One output's switch, interval (steps; 0: only the first and the last) and the step it
    /// was last written at.
    struct Schedule {
        bool on = true;
        long long every = 0;
        long long last = -1;
        bool due(long long step) const {
            return on && every > 0 && step % every == 0 && last != step;
        }
    };

    const config::Case& c_;
    const coupling::LatticeSetup& s_;
    const units::Converter& conv_;
    const CoupledSetup& p_;
    const RunOptions& opt_;
    CoupledState& st_;
    const dem::System& dem_;
    const coupling::Coupler& coupler_;
    std::vector<Vec3>&fh_, &th_;
    std::string name_, mode_;
    Schedule fluid_out_, grains_out_, csv_out_;
    bool contacts_ = true;
    std::map<std::string, std::string> meta_;
    bool root_ = true;  // rank 0 (or the one rank): the rank that writes the files
    std::optional<ResumablePvd> pvd_;
    std::ofstream csv_, grains_csv_;
    bool grains_header_due_ = false;  // written with the first rows (T_K with a temperature)
    study::BridgeOptions bo_;
    double pair_gap_ = 0;
    std::vector<int> other_open_;  // open faces other than the loss face
    study::Snapshot snap_;
    double last_ratio_ = 1.0;
    std::vector<double> pressure_buf_;  // per monitor sample: the fracture's pressure drop
    std::vector<std::uint8_t> flags_buf_;
};

}  // namespace bridgelb::app
