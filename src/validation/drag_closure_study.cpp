// `bridgelb compare-drag` (validation/drag_closure.hpp, run_study): the a-priori drag closure
// study over random frozen configurations, written as CSV, a Markdown table of bins and JSON.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <set>

#include "bridgelb/core/error.hpp"
#include "bridgelb/validation/drag_closure.hpp"

namespace bridgelb::validation::closure {
namespace {

double norm(const std::array<double, 3>& a) {
    return std::hypot(a[0], a[1], a[2]);
}

// Local solid fraction of grain i: the grain volume whose centres lie within R = 1.5 d of its
// centre (itself included; periodic images on periodic axes) over the sphere of radius R. A
// neighbourhood count, not a kernel average: it ranks how crowded a grain is, in the same
// way for every configuration.
double local_solid_fraction(const FrozenConfig& c, std::size_t i) {
    const double R = 1.5;
    const auto L = c.box();
    double v = 0;
    for (std::size_t j = 0; j < c.x.size(); ++j) {
        double r2 = 0;
        for (int a = 0; a < 3; ++a) {
            double dd = c.x[j][a] - c.x[i][a];
            if (a < 2 || !c.slot) dd -= L[a] * std::round(dd / L[a]);
            r2 += dd * dd;
        }
        if (r2 <= R * R) v += std::numbers::pi / 6 * c.d[j] * c.d[j] * c.d[j];
    }
    return v / (4.0 / 3.0 * std::numbers::pi * R * R * R);
}

// Surface gap to the nearest wall, in d (infinite in a suspension).
double wall_gap(const FrozenConfig& c, std::size_t i) {
    if (!c.slot) return std::numeric_limits<double>::infinity();
    const double h = c.box()[2];
    return std::min(c.x[i][2], h - c.x[i][2]) - 0.5 * c.d[i];
}

// Observed order p of f(h) = f0 + C h^p from three resolutions (h = 1/n), by bisection on the
// ratio of differences; NaN when the differences change sign (not in the asymptotic range).
double observed_order(const std::vector<double>& n, const std::vector<double>& f) {
    if (n.size() < 3) return std::nan("");
    const double h1 = 1 / n[0], h2 = 1 / n[1], h3 = 1 / n[2];
    const double r = (f[0] - f[1]) / (f[1] - f[2]);
    if (!(r > 0) || !std::isfinite(r)) return std::nan("");
    auto g = [&](double p) {
        return (std::pow(h1, p) - std::pow(h2, p)) / (std::pow(h2, p) - std::pow(h3, p)) - r;
    };
    double lo = 0.05, hi = 8;
    if (g(lo) * g(hi) > 0) return std::nan("");
    for (int it = 0; it < 100; ++it) {
        const double m = 0.5 * (lo + hi);
        (g(lo) * g(m) <= 0 ? hi : lo) = m;
    }
    return 0.5 * (lo + hi);
}

struct Stat {
    std::vector<double> v;
    double mean() const {
        double s = 0;
        for (double x : v) s += x;
        return v.empty() ? std::nan("") : s / double(v.size());
    }
    // half-width of the 95 % interval of the mean (normal approximation; n ≥ 2)
    double half95() const {
        if (v.size() < 2) return std::nan("");
        const double m = mean();
        double s = 0;
        for (double x : v) s += (x - m) * (x - m);
        return 1.96 * std::sqrt(s / double(v.size() - 1) / double(v.size()));
    }
};

std::string bin_of(double x, const std::vector<double>& edges) {
    for (std::size_t k = 0; k + 1 < edges.size(); ++k)
        if (x >= edges[k] && x < edges[k + 1])
            return std::isinf(edges[k + 1]) ? fmt::format("≥ {:g}", edges[k])
                                            : fmt::format("{:g}–{:g}", edges[k], edges[k + 1]);
    return "other";
}

}  // namespace

int run_study(const StudyOptions& o) {
    if (o.kind != "suspension" && o.kind != "packing" && o.kind != "slot")
        throw InputError("compare-drag: --kind '" + o.kind +
                         "' is not known; use suspension, packing or slot");
    if (o.configs < 1) throw InputError("compare-drag: --configs must be at least 1");
    if (o.first_seed < 1) throw InputError("compare-drag: --first-seed must be at least 1");
    if (o.base_per_d < 1)
        throw InputError(
            fmt::format("compare-drag: --base-per-d {} must be at least 1 (3: d = 3 base lengths)",
                        o.base_per_d));
    if (o.resolved.empty() || o.dx.empty() || o.widths.empty() || o.laws.empty())
        throw InputError("compare-drag: give at least one --resolved, --dx, --width and --law");
    std::vector<int> res = o.resolved;
    std::sort(res.begin(), res.end());
    std::vector<unresolved::DragLaw> laws;
    for (auto& l : o.laws) laws.push_back(unresolved::drag_law(l));
    int edge_multiple = 1;
    for (int d : o.dx) edge_multiple = std::lcm(edge_multiple, d);
    std::filesystem::create_directories(o.out);
    std::ofstream grains(o.out + "/grains.csv"), configs(o.out + "/configs.csv"),
        conv(o.out + "/convergence.csv");
    grains << "kind,phi,d_over_h,seed,grain,wall_gap,local_phi,cells_per_d,law,dx_over_d,width,Fr_"
              "x,Fr_y,Fr_z,Fr,"
              "Fu_x,Fu_y,Fu_z,Fu,ratio,cosine,eps_seen,u_seen,F_law\n";
    configs << "kind,phi,d_over_h,seed,grains,cells_per_d,law,dx_over_d,width,gradient_resolved,"
               "gradient_unresolved,"
               "gradient_ratio,mean_ratio,mean_cosine,law_over_resolved,steps_resolved,steps_"
               "unresolved\n";
    conv << "kind,phi,d_over_h,seed,cells_per_d,mean_force,gradient,steps,cells,converged\n";
    const FlowParams flow{o.reynolds};
    const std::vector<double> dh_list = o.kind == "slot" ? o.d_over_h : std::vector<double>{0.0};
    // bins: key → the ratios, the cosines and the configurations that put a grain in the bin
    struct Bin {
        Stat ratio, cosine;
        std::set<std::string> configs;
    };
    std::map<std::string, Bin> by_phi, by_dh, by_gap;
    std::map<std::string, Stat> gradient_ratio;
    nlohmann::json summary = {
        {"kind", o.kind}, {"reynolds", o.reynolds}, {"configs", nlohmann::json::array()}};
    const auto t0 = std::chrono::steady_clock::now();
    for (double phi : o.phi)
        for (double dh : dh_list)
            for (int seed = o.first_seed; seed < o.first_seed + o.configs; ++seed) {
                const int b = o.base_per_d;
                const auto sd = std::uint64_t(seed);
                const FrozenConfig c =
                    o.kind == "slot"
                        ? random_slot(o.grains, phi, dh, sd, o.gap, o.gap, b, edge_multiple)
                    : o.kind == "packing"
                        ? random_packing(o.grains, phi, sd, o.gap, b, edge_multiple)
                        : random_suspension(o.grains, phi, sd, o.gap, b, edge_multiple);
                const double dh_actual = c.slot ? 1.0 / c.box()[2] : 0.0;
                std::vector<ModeForces> rf;
                std::vector<double> ns, fm, gm;
                for (int r : res) {
                    rf.push_back(resolved_forces(c, r, flow));
                    double m = 0;
                    for (auto& F : rf.back().force) m += norm(F) / double(c.x.size());
                    ns.push_back(double(o.base_per_d) * r), fm.push_back(m),
                        gm.push_back(rf.back().gradient);
                    conv << fmt::format("{},{:.4f},{:.4f},{},{},{:.6g},{:.6g},{},{},{}\n", o.kind,
                                        c.solid_fraction(), dh_actual, seed, o.base_per_d * r, m,
                                        rf.back().gradient, rf.back().steps, rf.back().cells,
                                        rf.back().converged);
                    spdlog::info(
                        "compare-drag: {} phi {:.3f} d/h {:.2f} seed {}: resolved {} cells per d, "
                        "mean F {:.4f}, "
                        "{} steps{}",
                        o.kind, c.solid_fraction(), dh_actual, seed, o.base_per_d * r, m,
                        rf.back().steps, rf.back().converged ? "" : " (NOT converged)");
                }
                const ModeForces& truth = rf.back();
                nlohmann::json cj = {{"phi", c.solid_fraction()},
                                     {"d_over_h", dh_actual},
                                     {"seed", seed},
                                     {"grains", c.x.size()},
                                     {"box_d", c.box()},
                                     {"cells_per_d", ns},
                                     {"mean_force", fm},
                                     {"gradient", gm},
                                     {"order_mean_force", observed_order(ns, fm)},
                                     {"order_gradient", observed_order(ns, gm)},
                                     {"converged", truth.converged},
                                     {"unresolved", nlohmann::json::array()}};
                for (std::size_t li = 0; li < laws.size(); ++li)
                    for (int dxb : o.dx)
                        for (double w : o.widths) {
                            UnresolvedSetup s{laws[li], dxb, w};
                            if (c.box_b[2] % dxb !=
                                0) {  // a slot whose aperture this dx does not divide
                                spdlog::warn(
                                    "compare-drag: dx = {:.3g} d does not divide the aperture "
                                    "{:.3g} d: set-up "
                                    "skipped for d/h = {:.2f}",
                                    dxb / double(o.base_per_d), c.box()[2], dh_actual);
                                continue;
                            }
                            const ModeForces u = unresolved_forces(c, s, flow);
                            const GrainComparison g = compare(truth, u);
                            const std::string setup = fmt::format(
                                "{} dx={:.3g}d w={:g}", o.laws[li], dxb / double(o.base_per_d), w);
                            for (std::size_t i = 0; i < c.x.size(); ++i) {
                                const auto& a = truth.force[i];
                                const auto& b = u.force[i];
                                const double wg = wall_gap(c, i), lp = local_solid_fraction(c, i);
                                grains << fmt::format(
                                    "{},{:.4f},{:.4f},{},{},{:.4f},{:.4f},{},{},{:.4g},{:g},{:.6g},"
                                    "{:.6g},{:.6g},{:.6g},{:.6g},"
                                    "{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.5f},{:.5f},{:.6g}\n",
                                    o.kind, c.solid_fraction(), dh_actual, seed, i, wg, lp,
                                    o.base_per_d * res.back(), o.laws[li],
                                    dxb / double(o.base_per_d), w, a[0], a[1], a[2], norm(a), b[0],
                                    b[1], b[2], norm(b), g.ratio[i], g.cosine[i], u.eps[i],
                                    u.seen[i], u.law_force);
                                auto add = [&](auto& m, const std::string& key) {
                                    Bin& bin = m[setup + " | " + key];
                                    bin.ratio.v.push_back(g.ratio[i]);
                                    bin.cosine.v.push_back(g.cosine[i]);
                                    bin.configs.insert(fmt::format("{} {} {}", phi, dh, seed));
                                };
                                add(by_phi, "local phi " + bin_of(lp, {0, 0.05, 0.1, 0.2, 0.3, 0.4,
                                                                       0.5, 0.6, 1.0}));
                                if (c.slot) {
                                    add(by_dh, "d/h " + fmt::format("{:.2f}", dh_actual));
                                    add(by_gap,
                                        "wall gap " +
                                            bin_of(wg, {0, 0.25, 0.5, 1.0,
                                                        std::numeric_limits<double>::infinity()}));
                                }
                            }
                            const double gr = u.gradient / truth.gradient;
                            gradient_ratio[setup +
                                           (c.slot ? fmt::format(" | d/h {:.2f}", dh_actual) : "") +
                                           fmt::format(" | phi {:.3f}", c.solid_fraction())]
                                .v.push_back(gr);
                            double fr_mean = 0;
                            for (auto& F : truth.force)
                                fr_mean += norm(F) / double(truth.force.size());
                            configs << fmt::format(
                                "{},{:.4f},{:.4f},{},{},{},{},{:.4g},{:g},{:.6g},{:.6g},{:.6g},{:."
                                "6g},{:.6g},{:.6g},{},{}\n",
                                o.kind, c.solid_fraction(), dh_actual, seed, c.x.size(),
                                o.base_per_d * res.back(), o.laws[li], dxb / double(o.base_per_d),
                                w, truth.gradient, u.gradient, gr, g.mean_ratio, g.mean_cosine,
                                u.law_force / fr_mean, truth.steps, u.steps);
                            cj["unresolved"].push_back({{"setup", setup},
                                                        {"gradient", u.gradient},
                                                        {"gradient_ratio", gr},
                                                        {"mean_ratio", g.mean_ratio},
                                                        {"total_ratio", g.total_ratio},
                                                        {"mean_cosine", g.mean_cosine},
                                                        {"law_force", u.law_force},
                                                        {"converged", u.converged}});
                        }
                summary["configs"].push_back(cj);
                grains.flush(), configs.flush(), conv.flush();
            }
    // bins.md
    std::ofstream md(o.out + "/bins.md");
    md << fmt::format(
        "# compare-drag: {} configurations, Re = {:g}, reference resolved at {} cells per d\n\n",
        o.kind, o.reynolds, o.base_per_d * res.back());
    md << "Ratios |F_unresolved| / |F_resolved| per grain, means with 95 % intervals (1.96 "
          "s/√n).\n\n";
    auto table = [&](const char* title, const std::map<std::string, Bin>& m) {
        if (m.empty()) return;
        md << "## " << title
           << "\n\n| set-up | bin | configurations | grains | ratio | 95 % | cosine "
              "|\n|---|---|---|---|---|---|---|\n";
        for (auto& [k, st] : m) {
            const auto bar = k.find(" | ");
            md << fmt::format("| {} | {} | {} | {} | {:.3f} | ± {:.3f} | {:.3f} |\n",
                              k.substr(0, bar), k.substr(bar + 3), st.configs.size(),
                              st.ratio.v.size(), st.ratio.mean(), st.ratio.half95(),
                              st.cosine.mean());
        }
        md << "\n";
    };
    table("By local solid fraction", by_phi);
    table("By grain-to-aperture ratio", by_dh);
    table("By gap to the nearest wall (d)", by_gap);
    md << "## Mean pressure gradient at the same U_s, unresolved / resolved (inverse conductance "
          "ratio)\n\n"
          "| set-up | configurations | n | ratio | 95 % |\n|---|---|---|---|---|\n";
    for (auto& [k, st] : gradient_ratio) {
        const auto bar = k.find(" | ");
        md << fmt::format("| {} | {} | {} | {:.3f} | ± {:.3f} |\n", k.substr(0, bar),
                          k.substr(bar + 3), st.v.size(), st.mean(), st.half95());
    }
    summary["wall_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ofstream(o.out + "/summary.json") << summary.dump(2) << "\n";
    spdlog::info(
        "compare-drag: wrote {}/grains.csv, configs.csv, convergence.csv, bins.md, summary.json "
        "({:.0f} s)",
        o.out, summary["wall_s"].get<double>());
    return 0;
}

}  // namespace bridgelb::validation::closure
