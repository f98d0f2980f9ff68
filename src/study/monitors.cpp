#include "bridgelb/study/monitors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "bridgelb/core/error.hpp"

namespace bridgelb::study {
namespace {

nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

LossMonitor::LossMonitor(const LossOptions& opt) : opt_(opt) {
    if (!(opt.fracture_volume > 0))
        throw InputError(
            fmt::format("loss monitor: the fracture volume must be > 0 m³ (got {:g}); "
                        "give SlotFrame::volume()",
                        opt.fracture_volume));
    if (!(opt.plug_threshold > 0 && opt.plug_threshold <= 1))
        throw InputError(
            fmt::format("loss monitor: the plug threshold on Q/Q0 must be in (0, 1] "
                        "(got {:g})",
                        opt.plug_threshold));
    if (opt.q0 > 0) q0_ = opt.q0, dp0_ = opt.dp0, q0_rule_ = "fixed", frozen_ = true;
}

const LossRow& LossMonitor::add(const LossSample& s) {
    if (!rows_.empty() && !(s.t > rows_.back().s.t))
        throw InputError(
            fmt::format("loss monitor: sample times must increase ({:g} s after {:g} s)", s.t,
                        rows_.back().s.t));
    const bool arrived = s.n_fracture > 0 || s.n_lost > 0;
    if (!frozen_) {
        if (!arrived) {
            // The particle-free loss rate: updated until the first grain enters the fracture.
            q0_ = s.q_out, dp0_ = s.dp, q0_rule_ = "pre-arrival";
        } else {
            if (rows_.empty()) q0_ = s.q_out, dp0_ = s.dp, q0_rule_ = "first-sample";
            frozen_ = true;
        }
    } else if (q0_rule_ == "fixed" && std::isnan(dp0_) && rows_.empty()) {
        dp0_ = s.dp;
    }

    LossRow row;
    row.s = s;
    row.q0 = q0_;
    if (std::isfinite(s.passed_volume)) {
        row.passed_volume = s.passed_volume;
    } else if (!rows_.empty()) {
        const LossRow& prev = rows_.back();
        row.passed_volume = prev.passed_volume + 0.5 * (prev.s.q_out + s.q_out) * (s.t - prev.s.t);
    }
    if (q0_ > 0) {
        row.q_ratio = s.q_out / q0_;
        row.t_dimensionless = s.t * q0_ / opt_.fracture_volume;
        if (std::isfinite(s.dp) && std::isfinite(dp0_) && s.dp != 0 && dp0_ != 0)
            row.conductance_ratio = (s.q_out / s.dp) / (q0_ / dp0_);
    }
    row.passed_ratio = row.passed_volume / opt_.fracture_volume;
    row.plugged = s.n_bridges > 0 && row.q_ratio < opt_.plug_threshold;
    if (s.n_bridges > 0 && std::isnan(first_bridge_t_))
        first_bridge_t_ = s.t, first_bridge_d_ = s.plug_front;
    if (row.plugged && std::isnan(plug_t_)) plug_t_ = s.t, spurt_ratio_ = row.passed_ratio;
    rows_.push_back(row);
    return rows_.back();
}

double LossMonitor::plugged_since() const {
    double since = kNaN;
    for (auto r = rows_.rbegin(); r != rows_.rend() && r->plugged; ++r) since = r->s.t;
    return since;
}

double LossMonitor::q_ratio_at_passed_ratio(double v) const {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        const LossRow& b = rows_[i];
        if (!(b.passed_ratio >= v)) continue;
        if (i == 0 || b.passed_ratio == rows_[i - 1].passed_ratio) return b.q_ratio;
        const LossRow& a = rows_[i - 1];
        const double w = (v - a.passed_ratio) / (b.passed_ratio - a.passed_ratio);
        return a.q_ratio + w * (b.q_ratio - a.q_ratio);
    }
    return kNaN;
}

std::string LossMonitor::csv_header() {
    return "t_s,q_out_m3_s,q0_m3_s,q_ratio,dp_pa,conductance_ratio,passed_volume_m3,passed_ratio,"
           "t_dimensionless,n_wellbore,n_fracture,n_lost,n_bridges,plug_front_m,bridge_wall_force_"
           "N,plugged\n";
}

std::string LossMonitor::csv_row(const LossRow& r) {
    // A value that does not exist yet (Q0 before the grains arrive, the plug front and the wall
    // force without a bridge) is an empty field, which CSV readers take as missing, not "nan".
    auto v = [](double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : std::string(); };
    return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", v(r.s.t), v(r.s.q_out),
                       v(r.q0), v(r.q_ratio), v(r.s.dp), v(r.conductance_ratio), v(r.passed_volume),
                       v(r.passed_ratio), v(r.t_dimensionless), r.s.n_wellbore, r.s.n_fracture,
                       r.s.n_lost, r.s.n_bridges, v(r.s.plug_front), v(r.s.bridge_wall_force),
                       r.plugged ? 1 : 0);
}

nlohmann::json LossMonitor::summary() const {
    nlohmann::json j;
    j["q0_m3_s"] = number(q0_);
    j["q0_rule"] = q0_rule_;
    j["dp0_pa"] = number(dp0_);
    j["fracture_volume_m3"] = opt_.fracture_volume;
    j["plug_threshold"] = opt_.plug_threshold;
    j["samples"] = rows_.size();
    j["first_bridge_time_s"] = number(first_bridge_t_);
    j["first_bridge_distance_m"] = number(first_bridge_d_);
    j["plug_time_s"] = number(plug_t_);
    j["plugged"] = !rows_.empty() && rows_.back().plugged;
    j["plugged_since_s"] = number(plugged_since());
    j["spurt_loss_ratio"] = number(spurt_ratio_);
    j["spurt_loss_m3"] = number(spurt_ratio_ * opt_.fracture_volume);
    j["q_ratio_at_passed_ratio"] = nlohmann::json::array();
    for (double v : opt_.report_passed_ratios)
        j["q_ratio_at_passed_ratio"].push_back(
            {{"passed_ratio", v}, {"q_ratio", number(q_ratio_at_passed_ratio(v))}});
    if (rows_.empty()) return j;
    const LossRow& last = rows_.back();
    j["t_end_s"] = last.s.t;
    j["final_q_out_m3_s"] = last.s.q_out;
    j["final_q_ratio"] = number(last.q_ratio);
    j["final_conductance_ratio"] = number(last.conductance_ratio);
    j["final_dp_pa"] = number(last.s.dp);
    j["passed_volume_m3"] = last.passed_volume;
    j["passed_ratio"] = last.passed_ratio;
    j["t_dimensionless_end"] = number(last.t_dimensionless);
    j["n_wellbore"] = last.s.n_wellbore, j["n_fracture"] = last.s.n_fracture;
    j["n_lost"] = last.s.n_lost, j["n_bridges"] = last.s.n_bridges;
    j["plug_front_m"] = number(last.s.plug_front);
    j["final_bridge_wall_force_N"] = number(last.s.bridge_wall_force);
    double fmax = kNaN;
    for (const LossRow& r : rows_)
        if (std::isfinite(r.s.bridge_wall_force))
            fmax = std::isnan(fmax) ? r.s.bridge_wall_force : std::max(fmax, r.s.bridge_wall_force);
    j["max_bridge_wall_force_N"] = number(fmax);
    // Extremes after the first grain reached the fracture (before it, Q/Q0 = 1 by the rule).
    double qmin = kNaN, qmax = kNaN;
    for (const LossRow& r : rows_) {
        if (!(r.s.n_fracture > 0 || r.s.n_lost > 0) || !std::isfinite(r.q_ratio)) continue;
        qmin = std::isnan(qmin) ? r.q_ratio : std::min(qmin, r.q_ratio);
        qmax = std::isnan(qmax) ? r.q_ratio : std::max(qmax, r.q_ratio);
    }
    j["min_q_ratio"] = number(qmin);
    j["max_q_ratio"] = number(qmax);
    return j;
}

}  // namespace bridgelb::study
