#pragma once
// Particle insertion. Random sequential insertion (largest first) of non-overlapping spheres
// in a region, to a target solids volume fraction or particle count, several species mixed
// by volume, each with its own size distribution; and continuous injection through an inlet
// area at a set solids concentration and velocity. Both split the solids among the species by
// volume (VolumeSplit). Every random draw comes from one seeded generator, so a seed gives the
// same particles on any machine with the same library.
#include <cstdint>
#include <string>
#include <vector>

#include "bridgelb/dem/psd.hpp"
#include "bridgelb/dem/system.hpp"
#include "bridgelb/geometry/sdf.hpp"

namespace bridgelb::dem {

struct SpeciesShare {
    int species = 0;
    double fraction = 1;  ///< share of the solids volume (of the count, when inserting by count)
    SizeDistribution psd;
};

/// Splits a sequence of grains among the species of a mix by volume: the next grain goes to the
/// species furthest below its share of the volume so far (the first on a tie), and its diameter
/// is then drawn from that species' PSD, by number, so that the species' own volume follows its
/// PSD by volume. Each species' volume stays within one of its grains of its share however
/// different the sizes; a draw by number share instead would give a 1:1 blend of 0.2–1 mm and
/// 1.6 mm grains ~99 % coarse by volume.
class VolumeSplit {
  public:
    explicit VolumeSplit(std::size_t species = 0) : volume_(species, 0.0) {}
    /// Index into `mix` of the next grain's species (mix has as many entries as this split).
    std::size_t next(const std::vector<SpeciesShare>& mix) const;
    void add(std::size_t q, double volume);
    double total() const { return total_; }
    /// Volume booked to each mix entry (m³), for checkpoints.
    const std::vector<double>& volumes() const { return volume_; }
    void restore(std::vector<double> volumes);

  private:
    std::vector<double> volume_;
    double total_ = 0;
};

struct InsertRequest {
    geometry::ShapePtr region;    ///< where centres may go (sdf < −r inside); finite bounds
    double volume_fraction = 0;   ///< solids volume / region volume (used when count == 0)
    std::size_t count = 0;        ///< exact number of particles (0: use volume_fraction)
    std::vector<SpeciesShare> mix;
    std::uint64_t seed = 1;
    int max_attempts = 5000;      ///< random tries per particle before giving up
    Vec3 velocity = Vec3::Zero();
    /// true: the whole grain inside the region (sdf < −r); false: only its centre (sdf < 0),
    /// the grain may reach out of it (LIGGGHTS' `all_in no`), so a region thinner than a
    /// grain can still hold grains. Walls and other grains are avoided either way.
    bool whole_grain_inside = true;
    /// With centres only: a shape the whole grain must lie in (the domain box, so no grain
    /// reaches through an open face); null: none.
    geometry::ShapePtr container;
};

struct InsertReport {
    std::size_t inserted = 0;
    double region_volume = 0;     ///< m³ (region ∩ open side of every wall), Monte Carlo
    double volume_fraction = 0;   ///< reached
};

/// Inserts into `sys` avoiding its particles and walls. InputError when the target cannot be
/// reached, saying how far insertion got.
InsertReport insert_random(System& sys, const InsertRequest& req);

/// Continuous injection through a rectangular (or circular, radius > 0) inlet.
struct InjectRequest {
    Vec3 centre = Vec3::Zero();
    Vec3 direction = Vec3(1, 0, 0);  ///< flow direction into the domain (unit)
    Vec3 axis_u = Vec3(0, 1, 0);     ///< in-plane axis of the rectangle
    double half_u = 1e-3, half_v = 1e-3;  ///< rectangle half sizes (m)
    double radius = 0;               ///< > 0: a disk of this radius instead
    double concentration = 0.1;      ///< solids volume fraction of the injected stream
    double speed = 0.1;              ///< m/s
    double start = 0, stop = 1e300;  ///< injection window (s)
    std::vector<SpeciesShare> mix;
    std::uint64_t seed = 7;
};

class Injector {
public:
    explicit Injector(InjectRequest r);
    /// Injects what the stream carries between the last call and sys.time().
    std::size_t step(System& sys);
    std::size_t injected() const { return injected_; }
    double area() const;
    /// Stream speed (m/s) for the following step() calls, e.g. the fluid's mean normal velocity
    /// over the inlet, so that the solids rate is concentration × that flux; ≤ 0 injects nothing.
    void set_speed(double speed) { r_.speed = speed > 0 ? speed : 0.0; }
    /// Sample points over the inlet area (equal-area rings of a disk, a grid on a rectangle), for
    /// averaging a field over it.
    std::vector<Vec3> inlet_points() const;
    const Vec3& direction() const { return r_.direction; }

    /// Running state, for checkpoints: the random stream (std::mt19937_64 as text) and the
    /// injection bookkeeping. restore() continues bitwise where state() was taken.
    struct State {
        std::string rng;
        double last_t = -1, debt = 0, pending_d = 0;
        int pending_s = 0;
        std::size_t injected = 0;
        /// Volume booked per mix entry, the pending grain's included (VolumeSplit); empty (a
        /// checkpoint older than the split by volume): the split starts afresh.
        std::vector<double> species_volume;
    };
    State state() const;
    void restore(const State& s);

private:
    InjectRequest r_;
    std::mt19937_64 rng_;
    double last_t_ = -1, debt_ = 0;
    double pending_d_ = 0;
    int pending_s_ = 0;
    std::size_t injected_ = 0;
    VolumeSplit split_;
};

}  // namespace bridgelb::dem
