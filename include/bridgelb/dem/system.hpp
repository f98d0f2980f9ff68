#pragma once
// The DEM system: particles (structure of arrays), species, walls from signed-distance shapes,
// a Verlet-skin pair list, and velocity-Verlet integration of translation and rotation.
//
// Forces are computed race-free and deterministically: one pass over the pair list (each pair
// once, in parallel) stores the pair's force and torques; a second pass over the particles
// gathers them in a fixed order (plus the wall contacts, gravity and external loads). The sum
// order never depends on the thread count, so results are bitwise identical for any number
// of threads.
//
// Fluid coupling: a coupling sets each particle's load once per fluid step, with
// set_external_load(i, F, T) or by writing external_force()/external_torque(); the load is
// then held fixed for every substep of advance(n, dt). advance() re-forms the stored totals
// (Particles::f, t = contact + gravity + load) on entry, so a load or gravity changed between
// two advance() calls acts from the first half-kick on.
//
// Checkpoints: export_state()/import_state() (state.hpp) carry everything needed to continue
// a run bitwise.
//
// Decomposed runs (several MPI ranks; docs/architecture.md, "Parallel DEM"): each rank's System
// holds the grains it owns and ghost copies of its neighbours' grains near its block
// (Particles::ghost). A ghost is never integrated, has no wall contacts and no pair with another
// ghost, and is left out of every diagnostic; an owned–ghost pair is evaluated on both ranks
// (each keeps the force on its own grain) and counted on the rank of the smaller id. The
// System asks its Exchange (set_exchange; parallel/dem_exchange.hpp implements it, so MPI stays
// out of dem/) before every list build to move grains to their owners and to lay out the
// ghosts anew, and after every drift to refresh the ghosts; contact history goes by particle
// ids through that renumbering (contact_history / carry_history).
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "bridgelb/core/vec3.hpp"
#include "bridgelb/dem/contact.hpp"
#include "bridgelb/dem/laws.hpp"
#include "bridgelb/dem/species.hpp"
#include "bridgelb/dem/state.hpp"
#include "bridgelb/dem/wall_contact.hpp"
#include "bridgelb/geometry/sdf.hpp"

namespace bridgelb::dem {

struct Params {
    Vec3 gravity = Vec3(0, 0, -9.81);  ///< m/s²
    double skin = -1;       ///< Verlet skin (m); < 0 → 0.25 × the smallest diameter
    bool dt_override = false;  ///< accept dt > 0.2 t_R (the check is then only reported)
    double v_char = 1.0;    ///< impact speed for the reported Hertz contact time (m/s)
    /// false: grains pass through one another (no pair contacts; walls still act): a
    /// contact-free suspension, e.g. hindered settling in a periodic box, whose seams the
    /// pair search does not see across.
    bool pair_contacts = true;
};

/// Particle arrays (SI). Index order is insertion order; ids are unique and stable.
struct Particles {
    std::vector<Vec3> x, v, w;       ///< position, velocity, angular velocity
    std::vector<Vec3> f, t;          ///< total force and torque of the last evaluation
    std::vector<Vec3> fext, text;    ///< external (fluid) force and torque, held fixed
    std::vector<double> r, m, inv_m, inv_i;
    std::vector<double> r_prog;      ///< programmed (initial) radius, for expansion
    std::vector<double> temperature; ///< local temperature (K) set by a coupling; NaN = none
    std::vector<double> t_active;    ///< activation time (s); NaN until activated
    std::vector<int> species;
    std::vector<std::int64_t> id;
    std::vector<std::uint8_t> active;  ///< expansion activated (1 for non-expandable species)
    std::vector<std::uint8_t> fixed;   ///< 1: not integrated (a static particle)
    /// 1: a copy of another rank's grain (decomposed runs): not integrated, no walls, not in
    /// the diagnostics; its x, v, ω come from its owner every step.
    std::vector<std::uint8_t> ghost;
    std::vector<int> coordination;     ///< touching contacts (pairs + walls) at last evaluation
    std::size_t size() const { return x.size(); }
};

/// One contact for output and diagnostics.
struct ContactInfo {
    int i;       ///< particle
    int j;       ///< other particle, or −1 − wall index
    Vec3 xi, xj; ///< particle centre and the other centre / wall contact point
    double fn;   ///< normal force magnitude incl. cohesion (N), > 0 repulsive
    Vec3 ft = Vec3::Zero();  ///< tangential (friction) force on i (N)
    bool cohesive = false;   ///< the contact's cohesion law acts (a law, energy > 0, activated)
};

/// One particle's row of Particles (forces excluded: the next evaluation forms them), to move
/// it between the Systems of two ranks.
struct ParticleRow {
    Vec3 x, v, w, fext, text;
    double r = 0, m = 0, r_prog = 0, temperature = 0, t_active = 0;
    int species = 0, coordination = 0;
    std::int64_t id = 0;
    std::uint8_t active = 0, fixed = 0;
};

/// One touching contact's springs keyed by particle ids, so they survive renumbering and a
/// grain's move to another rank. b ≥ 0: the other grain's id (springs as seen from a, a → b);
/// b < 0: wall −1 − b at its contact slot `slot`.
struct ContactHistory {
    std::int64_t a = 0, b = 0;
    int slot = 0;
    Vec3 shear = Vec3::Zero(), roll = Vec3::Zero();
};

class System;

/// What a System decomposed over ranks asks of the others. Every call is collective: each
/// rank's System makes the same calls in the same order (advance and compute_forces are
/// collective then).
class Exchange {
  public:
    virtual ~Exchange() = default;
    virtual bool any(bool local) = 0;      ///< logical or over the ranks
    virtual double min(double local) = 0;  ///< minimum over the ranks
    /// Element-wise maximum over the ranks, in place (one collective for several values).
    virtual void max(std::span<double> values) = 0;
    /// Every rank's values, concatenated in rank order, on every rank (one collective; the
    /// ranks may give different counts).
    virtual std::vector<double> gather_all(std::span<const double> local) = 0;
    /// This rank's block holds x (a new grain there is this rank's).
    virtual bool owns(const Vec3& x) const = 0;
    /// Before a list build: grains to the ranks holding their centres (their history with
    /// them, carry_history), ghosts laid out anew.
    virtual void migrate(System& s) = 0;
    /// After a drift: the ghosts' x, v, ω from their owners.
    virtual void refresh(System& s) = 0;
};

/// Result of the time-step check.
struct TimeStepReport {
    double rayleigh = 0;   ///< t_R of the critical species/radius (s)
    double hertz = 0;      ///< Hertz contact time at Params::v_char (s)
    double limit = 0;      ///< 0.2 t_R
    std::string critical;  ///< which species/radius sets t_R
};

class System {
public:
    explicit System(Params p = {});
    ~System();
    System(const System&) = delete;
    System& operator=(const System&) = delete;

    // ---- set-up -----------------------------------------------------------------------
    int add_species(const Species& s);
    int species_index(const std::string& name) const;  ///< −1 if unknown
    const std::vector<Species>& species() const { return species_; }
    void set_wall_material(const WallMaterial& w) { wall_ = w, dirty_coeffs_ = true; }
    /// Laws and values for one species pair; unset pairs use default_pair().
    void set_pair(int a, int b, const PairSpec& s);
    void set_wall_pair(int a, const PairSpec& s);
    PairSpec& default_pair() { return default_pair_; }
    /// A wall: the region where shape->sdf ≥ 0 (the shape is the open, fluid side). Returns
    /// its index. `velocity` moves the wall surface tangentially (its shape does not move).
    int add_wall(geometry::ShapePtr shape, const Vec3& velocity = Vec3::Zero());
    std::size_t wall_count() const { return walls_.size(); }
    /// Switches a wall off (e.g. lifting the cylinder of a column-collapse test) or on again.
    void set_wall_enabled(int w, bool on);
    bool wall_enabled(std::size_t w) const { return walls_.at(w).enabled; }
    const geometry::Shape& wall_shape(std::size_t w) const { return *walls_.at(w).shape; }
    std::size_t add_particle(const Vec3& x, double radius, int species, const Vec3& v = Vec3::Zero(),
                             const Vec3& w = Vec3::Zero());
    /// A particle from its row (another rank's grain: ghost = true for a copy of it).
    std::size_t add_row(const ParticleRow& row, bool ghost);
    ParticleRow row(std::size_t i) const;
    /// Removes the particles for which `drop(i)` is true (e.g. those leaving an outlet).
    std::size_t remove_particles(const std::function<bool(std::size_t)>& drop);
    /// Renumbers the particles in cell order (z, then y, then x, cells of the largest
    /// diameter) so that touching grains sit close in memory; ids, contact history, forces
    /// and the trajectory are unchanged (the force sums may differ in the last bit). Returns
    /// the old index of each new position. Whoever keeps per-particle data by index (a
    /// coupling) must renumber it too, so the System never does this by itself.
    std::vector<std::size_t> sort_spatially();

    // ---- running ----------------------------------------------------------------------
    /// n velocity-Verlet steps of dt; external loads held fixed. Checks dt on first use.
    void advance(int n, double dt);
    /// Throws InputError when dt > 0.2 t_R (unless Params::dt_override), with the limit.
    TimeStepReport check_time_step(double dt) const;
    TimeStepReport time_step_report() const;
    double time() const { return time_; }
    void set_time(double t) { time_ = t; }
    std::int64_t steps() const { return steps_; }
    Params& params() { return params_; }
    const Params& params() const { return params_; }

    // ---- state and hooks ---------------------------------------------------------------
    Particles& particles() { return p_; }
    const Particles& particles() const { return p_; }
    std::vector<Vec3>& external_force() { return p_.fext; }
    std::vector<Vec3>& external_torque() { return p_.text; }
    std::vector<double>& temperature() { return p_.temperature; }
    /// The coupling load of particle i (N, N m), held fixed during the next advance().
    void set_external_load(std::size_t i, const Vec3& force, const Vec3& torque);

    // ---- checkpoints (state.hpp) -------------------------------------------------------
    /// Everything that changes during a run, as flat arrays.
    SystemState export_state() const;
    /// Replaces the particles, contact history, lists, time and step count with `s`. The
    /// System must have been built from the same case (species, pairs and walls in the same
    /// order); its particles, if any, are dropped. Throws InputError naming the array when a
    /// size or index does not fit.
    void import_state(const SystemState& s);
    /// Recomputes forces for the current state (e.g. after moving particles by hand).
    void compute_forces();

    // ---- decomposition (several ranks) -------------------------------------------------
    /// The exchange of a decomposed run (not owned; nullptr: one rank).
    void set_exchange(Exchange* e) { exchange_ = e, need_rebuild_ = true; }
    Exchange* exchange() const { return exchange_; }
    /// Counts the id of a grain another rank adds (injection on ranks: every rank numbers the
    /// same grains alike, and the owner's add_particle takes that id).
    void skip_id() { ++next_id_; }
    /// Every touching contact of an owned grain, keyed by ids (walls: owned grains only).
    std::vector<ContactHistory> contact_history() const;
    /// Every spring the next list build takes over: contact_history() and then the carried ones
    /// (a migration's or a share's, until that build); the first of a key wins. A checkpoint
    /// between a migration and the next build keeps the springs of the migrated contacts.
    std::vector<ContactHistory> springs() const;
    /// Springs the next list build takes for the contacts it finds (by ids), besides its own
    /// touching ones (which come first when both have a contact); added to those carried so far.
    void carry_history(std::vector<ContactHistory> h);
    /// A decomposed run's share of a whole system (a fresh insertion or a restart's imported
    /// state): keeps the grains for which keep(i) is true (its block's), carries the touching
    /// contacts of all of them to the next list build by ids, and keeps the kept grains'
    /// forces of the last evaluation valid through the ranks' first exchange: re-evaluating
    /// them would turn the tangential springs on by one more step, and a restart would no
    /// longer continue the run.
    void keep_share(const std::function<bool(std::size_t)>& keep);
    /// Largest radius (ghosts included; 0 without particles).
    double largest_radius() const;
    /// Verlet skin in use (m); 0 until the first list build chooses it.
    double skin() const;
    /// The skin a first list build picks when the smallest radius is rmin (Params::skin).
    double skin_for(double rmin) const { return params_.skin > 0 ? params_.skin : 0.5 * rmin; }
    std::size_t owned_count() const;       ///< particles that are not ghosts
    std::size_t coordination_sum() const;  ///< Σ coordination of the owned particles

    // ---- diagnostics -------------------------------------------------------------------
    double kinetic_energy() const;       ///< translational + rotational (J)
    double gravity_energy() const;       ///< −Σ m g·x (J)
    double elastic_energy() const;       ///< normal springs of touching contacts (J)
    std::size_t pair_contacts() const;   ///< touching particle pairs
    std::size_t wall_contacts() const;   ///< touching particle–wall contacts
    double mean_coordination() const;
    std::size_t neighbour_builds() const { return builds_; }
    std::vector<ContactInfo> contacts() const;
    /// Coefficients used for species a with b (b = −1: the wall).
    PairCoeffs coeffs(int a, int b);
    LawSet laws(int a, int b);

    struct Impl;

private:
  void prepare(double dt, bool collective = false);
  void exchange_and_rebuild();
  void update_expansion();
  void rebuild();
  void index_lists();
  void refresh_totals();
  void forces(double dt, bool kick);

  Params params_;
  std::vector<Species> species_;
  WallMaterial wall_;
  PairSpec default_pair_;
  std::vector<std::pair<std::pair<int, int>, PairSpec>> pair_specs_;  ///< (a,b), b=−1 wall
  struct Wall {
      geometry::ShapePtr shape;
      Vec3 velocity;
      bool enabled = true;
      WallSlots slots;  ///< its contact slots (faces, edges, nearest point)
    };
    std::vector<Wall> walls_;
    Particles p_;
    double time_ = 0;
    std::int64_t steps_ = 0;
    std::int64_t next_id_ = 0;
    bool dirty_coeffs_ = true, need_rebuild_ = true, forces_valid_ = false;
    /// keep_share's forces by id (id, contact force, contact torque), until the next build.
    std::vector<std::tuple<std::int64_t, Vec3, Vec3>> kept_forces_;
    bool forces_kept_ = false;
    double checked_dt_ = -1, checked_rmin_ = -1;
    std::size_t builds_ = 0;
    Exchange* exchange_ = nullptr;
    std::unique_ptr<Impl> impl_;
};

}  // namespace bridgelb::dem
