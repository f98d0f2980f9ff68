#include "bridgelb/units/converter.hpp"

#include <cmath>
#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

namespace bridgelb::units {
namespace {
constexpr double kCs2 = 1.0 / 3.0;
}

Converter::Converter(const ConverterInput& in)
    : dx_(in.dx), rho_(in.density), mu_(in.viscosity), velocity_(in.velocity), length_(in.length) {
    if (!(dx_ > 0)) throw InputError(fmt::format("lattice spacing dx = {:g} m must be > 0: set lattice.dx or lattice.cells_across", dx_));
    if (!(rho_ > 0)) throw InputError(fmt::format("fluid.density = {:g} kg/m³ must be > 0", rho_));
    if (!(mu_ > 0)) throw InputError(fmt::format("fluid viscosity = {:g} Pa·s must be > 0 (fluid.viscosity, or the rheology law's reference viscosity)", mu_));
    if (!(velocity_ > 0)) throw InputError(fmt::format("fluid.velocity_scale = {:g} m/s must be > 0", velocity_));
    const bool by_tau = in.target_tau > 0, by_u = in.target_lattice_velocity > 0;
    if (by_tau == by_u)
        throw InputError("give exactly one of lattice.tau (target relaxation time) and lattice.u_lattice (target lattice velocity)");
    from_tau_ = by_tau;
    const double nu = mu_ / rho_;
    if (by_tau) {
        if (in.target_tau <= 0.5) throw InputError(fmt::format("lattice.tau = {:g} must be > 0.5", in.target_tau));
        nu_lat_ = (in.target_tau - 0.5) * kCs2;
        dt_ = nu_lat_ * dx_ * dx_ / nu;
    } else {
        dt_ = in.target_lattice_velocity * dx_ / velocity_;
        nu_lat_ = nu * dt_ / (dx_ * dx_);
    }
    tau_ = nu_lat_ / kCs2 + 0.5;
    if (length_ <= 0) length_ = dx_;
}

double Converter::mach() const { return lattice_velocity() / std::sqrt(kCs2); }

double Converter::pressure_to_lattice_density(double pa) const {
    // p = c_s² (ρ_lat − 1) ρ (dx/dt)²
    return 1.0 + pa / (kCs2 * rho_ * (dx_ / dt_) * (dx_ / dt_));
}

double Converter::lattice_density_to_pressure(double rho_lat) const {
    return kCs2 * (rho_lat - 1.0) * rho_ * (dx_ / dt_) * (dx_ / dt_);
}

void Converter::check_stability(const Limits& lim) const {
    if (mach() > lim.max_mach) {
        std::string knob = from_tau_
                               ? fmt::format("lower lattice.tau (now {:g}), or refine lattice.dx, or lower the driving velocity/pressure", tau_)
                               : fmt::format("lower lattice.u_lattice (now {:g}) to at most {:g}", lattice_velocity(),
                                             lim.max_mach * std::sqrt(kCs2));
        throw InputError(fmt::format("Mach number {:.3g} exceeds {:g} (lattice velocity {:.3g} for U = {:g} m/s): {}",
                                     mach(), lim.max_mach, lattice_velocity(), velocity_, knob));
    }
    if (tau_ < lim.tau_min)
        throw InputError(fmt::format(
            "relaxation time τ = {:.4g} is below the stable minimum {:g}: raise lattice.tau, or "
            "raise lattice.u_lattice, or refine lattice.dx (τ − ½ grows with dt/dx²)",
            tau_, lim.tau_min));
    if (tau_ > lim.tau_max)
        throw InputError(fmt::format(
            "relaxation time τ = {:.4g} is above {:g} (bounce-back walls lose accuracy): lower "
            "lattice.tau or lattice.u_lattice, or coarsen lattice.dx",
            tau_, lim.tau_max));
}

std::string Converter::summary() const {
    return fmt::format(
        "  dx  = {:.6g} m\n  dt  = {:.6g} s\n  tau = {:.6g} (lattice viscosity {:.6g})\n"
        "  U   = {:g} m/s → lattice velocity {:.4g}, Ma = {:.4g}\n  Re  = {:.4g} (L = {:g} m)\n",
        dx_, dt_, tau_, nu_lat_, velocity_, lattice_velocity(), mach(), reynolds(), length_);
}

}  // namespace bridgelb::units
