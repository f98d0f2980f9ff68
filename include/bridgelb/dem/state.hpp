#pragma once
// The complete mutable state of a dem::System, as flat arrays, for checkpoints and restarts.
//
// What is NOT in it comes from the case: species, wall material, pair specifications, wall
// shapes and velocities, Params. A restart builds the System from the same case (same species,
// pairs and walls, in the same order, no particles), then calls import_state(). Continuing
// from an imported state is bitwise identical to never having stopped (same thread count or
// not: the force sums do not depend on it), because the state carries the contact history,
// the pair list in its summation order and the skin reference positions that decide when the
// list is rebuilt.
//
// Layout. n = particle count, P = pair-list length, W = wall-candidate length.
// "3n" arrays hold x0 y0 z0 x1 y1 z1 … (particle-major, component-minor). Indices into the
// particle arrays are positions in this state (0..n−1), not ids. Each array below can be
// written as one dataset of its element type; the names are meant as dataset names.
#include <cstdint>
#include <vector>

namespace bridgelb::dem {

struct SystemState {
    /// Layout version; import_state refuses another one.
    static constexpr std::int64_t current_version = 2;  // 2: wall contact slots
    std::int64_t version = current_version;

    // ---- scalars ----------------------------------------------------------------------
    double time = 0;              ///< simulated time (s)
    std::int64_t steps = 0;       ///< steps taken
    std::int64_t next_id = 0;     ///< id the next added particle gets
    double skin = 0;              ///< Verlet skin in use (m); 0: not chosen yet
    double growth = 0;            ///< largest radius growth since the last list build (m)
    /// 1: the pair/wall lists below are current. 0 (a state gathered from several ranks, or
    /// one taken before the first list build): the pair and wall arrays hold only the touching
    /// contacts, whose springs the next list build takes by ids; x_build, r_build are empty.
    std::uint8_t lists_valid = 0;
    std::uint8_t forces_valid = 0;///< 1: contact_force/contact_torque belong to x, v, ω

    // ---- particles (n) ----------------------------------------------------------------
    std::vector<double> x, v, w;          ///< 3n: position (m), velocity (m/s), ω (rad/s)
    std::vector<double> contact_force;    ///< 3n: Σ pair + wall forces of the last evaluation (N)
    std::vector<double> contact_torque;   ///< 3n: Σ pair + wall torques of the last evaluation (N m)
    std::vector<double> external_force;   ///< 3n: coupling load (N)
    std::vector<double> external_torque;  ///< 3n: coupling torque (N m)
    std::vector<double> radius;           ///< n: current radius (m)
    std::vector<double> mass;             ///< n: (kg)
    std::vector<double> radius_programmed;///< n: initial radius, for expansion (m)
    std::vector<double> temperature;      ///< n: (K), NaN = none
    std::vector<double> t_active;         ///< n: activation time (s), NaN = not activated
    std::vector<double> x_build;          ///< 3n: positions at the last list build (m)
    std::vector<double> r_build;          ///< n: radii at the last list build (m)
    std::vector<std::int64_t> species;    ///< n: species index (order of add_species)
    std::vector<std::int64_t> id;         ///< n: stable particle id
    std::vector<std::int64_t> coordination;  ///< n: touching contacts at the last evaluation
    std::vector<std::uint8_t> active;     ///< n: expansion activated
    std::vector<std::uint8_t> fixed;      ///< n: not integrated

    // ---- particle pairs (P), in force-summation order ----------------------------------
    std::vector<std::int64_t> pair_i, pair_j;  ///< P: the two particles (history sign: i → j)
    std::vector<double> pair_shear;       ///< 3P: tangential spring of the pair (m)
    std::vector<double> pair_roll;        ///< 3P: rolling spring (epsd)
    std::vector<double> pair_fn;          ///< P: last normal force (N), diagnostics
    std::vector<std::uint8_t> pair_touch; ///< P: in contact at the last evaluation

    // ---- particle–wall candidates (W), grouped by particle ---------------------------------
    std::vector<std::int64_t> wall_particle, wall_index;  ///< W: particle and wall (order of add_wall)
    std::vector<std::int64_t> wall_slot;  ///< W: contact slot of the wall (dem/wall_contact.hpp)
    std::vector<double> wall_shear, wall_roll;  ///< 3W: springs
    std::vector<double> wall_point;       ///< 3W: last contact point (m), diagnostics
    std::vector<double> wall_fn;          ///< W: last normal force (N), diagnostics
    std::vector<std::uint8_t> wall_touch; ///< W: in contact at the last evaluation

    // ---- walls (count of add_wall) ----------------------------------------------------
    std::vector<std::uint8_t> wall_enabled;  ///< per wall: set_wall_enabled state

    std::size_t particle_count() const { return radius.size(); }
};

}  // namespace bridgelb::dem
