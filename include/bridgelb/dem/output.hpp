#pragma once
// DEM output, all SI: particles as VTK poly data (vertices with id, species, radius,
// velocity, angular velocity, force, coordination number, activated flag) and contacts as
// line cells between the grain centres (or a centre and its wall point) carrying the normal
// and tangential force and whether cohesion acts (the force network); CSV series of energies
// and contact counts. Files are written through a temporary name and renamed.
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bridgelb/dem/system.hpp"

namespace bridgelb::dem {

/// Per-particle arrays a coupling adds to the particle file (e.g. hydrodynamic force, cluster id).
struct ExtraPointData {
    std::vector<std::pair<std::string, std::vector<Vec3>>> vectors;
    std::vector<std::pair<std::string, std::vector<double>>> scalars;
    /// Whether the grains' temperatures are written. Unset: when every grain has a finite one
    /// (never NaN on disk); the pieces of one frame on MPI ranks decide it together, so that
    /// every piece carries the arrays the .pvtp declares.
    std::optional<bool> temperature;
};

/// The arrays of a poly-data file, each (name, VTK XML type such as "Float64", components):
/// what the .pvtp that joins the pieces of a frame declares (io::write_pvtp).
struct PolyArrays {
    struct Array {
        std::string name, type;
        int components = 1;
    };
    std::vector<Array> point, cell;
};

/// metadata: run parameters and version, stored as field data. Returns the arrays written.
PolyArrays write_particles_vtp(const std::string& path, const System& s,
                               const std::map<std::string, std::string>& metadata = {},
                               const ExtraPointData& extra = {});
/// The same from particle arrays (x, v, w, f, r, id, species, coordination, active,
/// temperature are read): the grains of several ranks gathered on one, or one rank's piece.
PolyArrays write_particles_vtp(const std::string& path, const Particles& p,
                               const std::map<std::string, std::string>& metadata = {},
                               const ExtraPointData& extra = {});
/// Per-grain labels a coupling puts on the contacts, e.g. the bridge each grain belongs to
/// (−1: none): a contact carries the label its grains share (a wall contact: its grain's), −1
/// when they differ.
using GrainLabels = std::vector<std::pair<std::string, std::vector<long long>>>;

/// Cell arrays: normal_force (N, > 0 compressive, cohesion included), tangential_force (N, the
/// vector on the first grain), cohesive (1 where the cohesion law acts), wall (−1: a grain pair,
/// else the wall index), then each of `labels`.
PolyArrays write_contacts_vtp(const std::string& path, const System& s,
                              const std::map<std::string, std::string>& metadata = {},
                              const GrainLabels& labels = {});
/// The same from a contact list of `grains` grains (labels index them by ContactInfo::i, j).
PolyArrays write_contacts_vtp(const std::string& path, const std::vector<ContactInfo>& contacts,
                              std::size_t grains,
                              const std::map<std::string, std::string>& metadata = {},
                              const GrainLabels& labels = {});

/// One row of the energy series; energy_row(s) is a System's own, and a run on several ranks
/// adds its ranks' rows (parallel reductions) before writing it.
struct EnergyRow {
    double time = 0, kinetic = 0, gravity = 0, elastic = 0;
    std::size_t particles = 0, pair_contacts = 0, wall_contacts = 0, coordination_sum = 0;
    double mean_coordination() const {
        return particles == 0 ? 0.0 : double(coordination_sum) / double(particles);
    }
};
EnergyRow energy_row(const System& s);

/// time, kinetic (translational + rotational), gravitational and elastic energy, particles,
/// pair and wall contacts, mean coordination number.
class EnergySeries {
public:
    /// append: continue an existing series (a restart), without writing the header again.
    explicit EnergySeries(const std::string& path, bool append = false);
    void add(const System& s);
    void add(const EnergyRow& row);

  private:
    std::ofstream f_;
};

}  // namespace bridgelb::dem
