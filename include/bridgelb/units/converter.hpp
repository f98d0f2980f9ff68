#pragma once
// The only place where SI and lattice units meet. Lattice units: dx = dt = 1, reference
// density 1, c_s² = 1/3. The case fixes dx (directly, or as cells across a named length), the
// fluid density and a viscosity, and a characteristic velocity; dt then follows either from a
// target relaxation time τ (ν_lat = (τ − ½)/3, dt = ν_lat dx²/ν) or from a target lattice
// velocity (dt = u_lat dx / U). This mirrors OpenLB's UnitConverter (Krause et al. 2021).
#include <string>

namespace bridgelb::units {

struct ConverterInput {
    double dx = 0;                    ///< m
    double density = 1000;            ///< kg/m³
    double viscosity = 1e-3;          ///< dynamic, Pa·s (reference value: Newtonian, or the
                                      ///< viscosity τ is targeted at for a non-Newtonian law)
    double velocity = 0.01;           ///< characteristic velocity U, m/s
    double length = 0;                ///< characteristic length L for Re, m
    double target_tau = 0;            ///< > 0: choose dt from τ
    double target_lattice_velocity = 0;  ///< > 0: choose dt from u_lat = U dt/dx
};

/// Stability limits the converter enforces (documented in docs/theory.md, "Units").
struct Limits {
    double max_mach = 0.1;  ///< Ma = u_lat/c_s
    double tau_min = 0.505;
    double tau_max = 10.0;
};

class Converter {
public:
    /// Throws InputError when the input is inconsistent (both or neither dt rule, dx ≤ 0, …).
    explicit Converter(const ConverterInput& in);

    double dx() const { return dx_; }
    double dt() const { return dt_; }
    double density() const { return rho_; }
    double tau() const { return tau_; }                      ///< at the reference viscosity
    double lattice_viscosity() const { return nu_lat_; }     ///< kinematic, lattice
    double lattice_velocity() const { return velocity_ * dt_ / dx_; }  ///< of U
    double mach() const;                                     ///< u_lat/c_s
    double reynolds() const { return velocity_ * length_ * rho_ / mu_; }
    double characteristic_velocity() const { return velocity_; }
    double characteristic_length() const { return length_; }

    // SI → lattice
    double to_lattice_length(double m) const { return m / dx_; }
    double to_lattice_time(double s) const { return s / dt_; }
    double to_lattice_velocity(double m_s) const { return m_s * dt_ / dx_; }
    double to_lattice_kinematic_viscosity(double m2_s) const { return m2_s * dt_ / (dx_ * dx_); }
    double to_lattice_shear_rate(double per_s) const { return per_s * dt_; }
    /// Body-force density (N/m³) or acceleration (m/s²) to a lattice acceleration.
    double to_lattice_acceleration(double m_s2) const { return m_s2 * dt_ * dt_ / dx_; }
    double to_lattice_force_density(double n_m3) const {
        return to_lattice_acceleration(n_m3 / rho_);
    }
    /// Gauge pressure (Pa) to lattice density ρ_lat = 1 + p/(c_s² ρ u²-scale).
    double pressure_to_lattice_density(double pa) const;

    // lattice → SI
    double to_si_length(double l) const { return l * dx_; }
    double to_si_time(double t) const { return t * dt_; }
    double to_si_velocity(double u) const { return u * dx_ / dt_; }
    double to_si_kinematic_viscosity(double nu) const { return nu * dx_ * dx_ / dt_; }
    double to_si_shear_rate(double g) const { return g / dt_; }
    double lattice_density_to_pressure(double rho_lat) const;  ///< gauge, Pa
    double to_si_density(double rho_lat) const { return rho_lat * rho_; }
    /// Lattice force (mass·length/time² in lattice units) to newtons.
    double to_si_force(double f) const { return f * rho_ * dx_ * dx_ * dx_ * dx_ / (dt_ * dt_); }
    double to_si_volume_flux(double q) const { return q * dx_ * dx_ * dx_ / dt_; }

    /// τ for a kinematic viscosity in m²/s.
    double tau_for(double nu_si) const { return 3.0 * to_lattice_kinematic_viscosity(nu_si) + 0.5; }

    /// InputError naming the knob to turn when Ma or τ is outside `lim`.
    void check_stability(const Limits& lim) const;

    /// Multi-line human summary (dx, dt, τ, Ma, Re).
    std::string summary() const;

private:
    double dx_, dt_, rho_, mu_, velocity_, length_, nu_lat_, tau_;
    bool from_tau_;
};

}  // namespace bridgelb::units
