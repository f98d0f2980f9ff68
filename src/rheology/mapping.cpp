#include "bridgelb/rheology/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

namespace bridgelb::rheology {

namespace {
// Shear-rate span [a, b] where pred(tau(g)) holds, from samples and bisection of the edges.
struct Span {
    bool any = false;
    double a = 0, b = 0;     // shear rates [1/s]
    double worst = 0;        // most extreme tau in the span
};

template <class Tau, class Bad>
Span find_span(const std::vector<double>& g, const Tau& tau, const Bad& bad, bool lowest) {
    Span s;
    std::size_t first = g.size(), last = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        const double t = tau(g[i]);
        if (!bad(t)) continue;
        if (!s.any || (lowest ? t < s.worst : t > s.worst)) s.worst = t;
        s.any = true;
        first = std::min(first, i), last = std::max(last, i);
    }
    if (!s.any) return s;
    auto edge = [&](double good, double badg) {  // bisection in log g between a good and a bad sample
        for (int k = 0; k < 60; ++k) {
            const double mid = std::sqrt(good * badg);
            (bad(tau(mid)) ? badg : good) = mid;
        }
        return badg;
    };
    s.a = first > 0 ? edge(g[first - 1], g[first]) : g[first];
    s.b = last + 1 < g.size() ? edge(g[last + 1], g[last]) : g[last];
    return s;
}
}  // namespace

LatticeMap map_to_lattice(const Law& law, double rho, double dx, double dt, const ShearRange& range,
                          const ClampSettings& clamp) {
    check(law);
    if (!(rho > 0) || !(dx > 0) || !(dt > 0))
        throw InputError(fmt::format("rheology: density, dx and dt must be > 0 (got rho = {}, dx = {}, dt = {})",
                                     rho, dx, dt));
    if (!(range.lo > 0) || !(range.hi >= range.lo))
        throw InputError(fmt::format("rheology: the shear-rate range needs 0 < rheology.shear_rate_min <= "
                                     "rheology.shear_rate_max (got {} .. {} 1/s)",
                                     range.lo, range.hi));
    if (!(clamp.tau_min > 0.5) || !(clamp.tau_max > clamp.tau_min))
        throw InputError(fmt::format("rheology: the relaxation-time window needs 0.5 < rheology.tau_min < "
                                     "rheology.tau_max (got {} .. {})",
                                     clamp.tau_min, clamp.tau_max));
    LatticeMap m;
    m.range = range, m.dx = dx, m.dt = dt, m.rho = rho;
    m.lattice_law = to_lattice(law, rho, dx, dt);
    const double to_lat = dt / (dx * dx);  // m²/s -> lattice
    auto nu_si = [&](double g) { return eta(law, g) / rho; };
    auto tau = [&](double g) { return tau_of_nu(nu_si(g) * to_lat); };

    const int S = 401;
    std::vector<double> g(S);
    for (int i = 0; i < S; ++i) g[i] = range.lo * std::pow(range.hi / range.lo, double(i) / (S - 1));
    m.nu_lo_si = INFINITY, m.nu_hi_si = 0;
    for (double x : g) m.nu_lo_si = std::min(m.nu_lo_si, nu_si(x)), m.nu_hi_si = std::max(m.nu_hi_si, nu_si(x));
    m.tau_lo = tau_of_nu(m.nu_lo_si * to_lat), m.tau_hi = tau_of_nu(m.nu_hi_si * to_lat);

    const Span low = find_span(g, tau, [&](double t) { return t < clamp.tau_min; }, true);
    const Span high = find_span(g, tau, [&](double t) { return t > clamp.tau_max; }, false);
    if (low.any || high.any) {
        std::string msg = fmt::format(
            "rheology: at dx = {:.4g} m and dt = {:.4g} s the mud ({}) cannot be held stable over the shear "
            "rates {:.4g}–{:.4g} 1/s: its kinematic viscosity {:.4g}–{:.4g} m²/s maps to tau = {:.4g}–{:.4g}, "
            "outside the window [{}, {}] (rheology.tau_min, rheology.tau_max).",
            dx, dt, describe(law), range.lo, range.hi, m.nu_lo_si, m.nu_hi_si, m.tau_lo, m.tau_hi, clamp.tau_min,
            clamp.tau_max);
        if (low.any)
            msg += fmt::format(" Shear rates {:.4g}–{:.4g} 1/s give tau down to {:.4g} < {} (too little viscosity "
                               "for the lattice).",
                               low.a, low.b, low.worst, clamp.tau_min);
        if (high.any)
            msg += fmt::format(" Shear rates {:.4g}–{:.4g} 1/s give tau up to {:.4g} > {} (too much viscosity "
                               "for the lattice).",
                               high.a, high.b, high.worst, clamp.tau_max);
        // nu* = nu dt/dx²: both ends scale with dt/dx², so one factor fixes one side.
        const double span_needed = (m.tau_hi - 0.5) / (m.tau_lo - 0.5);
        const double span_window = (clamp.tau_max - 0.5) / (clamp.tau_min - 0.5);
        if (span_needed > span_window) {
            msg += fmt::format(" The viscosity varies by a factor {:.3g} over that range, more than the window "
                               "holds ({:.3g}) at any dt: narrow rheology.shear_rate_min/shear_rate_max to the "
                               "shear rates the flow really has, or raise rheology.tau_max.",
                               span_needed, span_window);
        } else if (high.any) {
            msg += fmt::format(" Knob: reduce dt/dx² by a factor >= {:.3g} (a smaller time step: lower the "
                               "target relaxation time or lattice velocity, or a coarser dx), or raise "
                               "rheology.tau_max.",
                               (m.tau_hi - 0.5) / (clamp.tau_max - 0.5));
        } else {
            msg += fmt::format(" Knob: raise dt/dx² by a factor >= {:.3g} (a larger time step: raise the target "
                               "relaxation time or lattice velocity — mind the Mach number — or a finer dx), or "
                               "lower rheology.tau_min.",
                               (clamp.tau_min - 0.5) / (m.tau_lo - 0.5));
        }
        throw InputError(msg);
    }

    m.nu_min = clamp.nu_min_si ? *clamp.nu_min_si * to_lat : nu_of_tau(clamp.tau_min);
    m.nu_max = clamp.nu_max_si ? *clamp.nu_max_si * to_lat : nu_of_tau(clamp.tau_max);
    if (clamp.nu_min_si && tau_of_nu(m.nu_min) < 0.5 + 1e-6)
        throw InputError(fmt::format("rheology.nu_min = {:.4g} m²/s gives tau = {:.6g} <= 0.5 at dt = {:.4g} s, "
                                     "dx = {:.4g} m: raise it",
                                     *clamp.nu_min_si, tau_of_nu(m.nu_min), dt, dx));
    if (!(m.nu_max > m.nu_min))
        throw InputError(fmt::format("rheology: the viscosity clamp needs nu_min < nu_max (lattice {:.4g} .. {:.4g})",
                                     m.nu_min, m.nu_max));
    m.tau_clamp_min = tau_of_nu(m.nu_min), m.tau_clamp_max = tau_of_nu(m.nu_max);
    m.shear_rate_floor = clamp.shear_rate_floor_si * dt;
    m.policy = make_policy(m.lattice_law, m.nu_min, m.nu_max, m.shear_rate_floor);
    return m;
}

std::string format(const LatticeMap& m) {
    return fmt::format(
        "rheology on the lattice:\n"
        "  shear rates {:.4g}–{:.4g} 1/s -> nu = {:.4g}–{:.4g} m²/s -> tau = {:.4g}–{:.4g}\n"
        "  clamp nu* in [{:.4g}, {:.4g}] (tau {:.4g}–{:.4g}, nu = {:.4g}–{:.4g} m²/s), shear-rate floor "
        "{:.4g} 1/s\n",
        m.range.lo, m.range.hi, m.nu_lo_si, m.nu_hi_si,
        m.tau_lo, m.tau_hi, m.nu_min, m.nu_max, m.tau_clamp_min, m.tau_clamp_max, m.nu_min * m.dx * m.dx / m.dt,
        m.nu_max * m.dx * m.dx / m.dt, m.shear_rate_floor / m.dt);
}

nlohmann::json to_json(const LatticeMap& m) {
    return {{"shear_rate_range", {m.range.lo, m.range.hi}},
            {"nu_range", {m.nu_lo_si, m.nu_hi_si}},
            {"tau_range", {m.tau_lo, m.tau_hi}},
            {"clamp_nu_lattice", {m.nu_min, m.nu_max}},
            {"clamp_tau", {m.tau_clamp_min, m.tau_clamp_max}},
            {"clamp_nu", {m.nu_min * m.dx * m.dx / m.dt, m.nu_max * m.dx * m.dx / m.dt}},
            {"shear_rate_floor", m.shear_rate_floor / m.dt},
            {"lattice_law", to_json(m.lattice_law)}};
}

}  // namespace bridgelb::rheology
