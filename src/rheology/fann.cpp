#include "bridgelb/rheology/fann.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

#include "bridgelb/core/error.hpp"

namespace bridgelb::rheology {

namespace {
constexpr double kPaPerLbPer100ft2 = 0.47880259;  // 1 lbf/100ft² in Pa

std::string rpm_str(double rpm) { return fmt::format("{:g}", rpm); }

const FannReading* at(const std::vector<FannReading>& r, double rpm) {
    for (auto& x : r)
        if (x.rpm == rpm) return &x;
    return nullptr;
}

struct Sums {  // least squares of y = a + b x
    double a = 0, b = 0;
};
Sums linear_fit(const std::vector<double>& x, const std::vector<double>& y) {
    const double N = double(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    const double det = N * sxx - sx * sx;
    Sums s;
    s.b = (N * sxy - sx * sy) / det;
    s.a = (sy - s.b * sx) / N;
    return s;
}

// Herschel–Bulkley for a fixed n: least squares in (tau0 >= 0, K); returns the residual sum.
double hb_for_n(const std::vector<double>& g, const std::vector<double>& t, double n, double& tau0, double& K) {
    std::vector<double> x(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) x[i] = std::pow(g[i], n);
    Sums s = linear_fit(x, t);
    tau0 = s.a, K = s.b;
    if (tau0 < 0) {  // project onto tau0 = 0: a one-parameter fit through the origin
        double sxy = 0, sxx = 0;
        for (std::size_t i = 0; i < x.size(); ++i) sxy += x[i] * t[i], sxx += x[i] * x[i];
        tau0 = 0, K = sxy / sxx;
    }
    double r = 0;
    for (std::size_t i = 0; i < x.size(); ++i) r += std::pow(tau0 + K * x[i] - t[i], 2);
    return r;
}
// The Fann fit of each law that has one: fit(std::type_identity<L>, readings, result) fills
// f.fitted, method, parameters and field units. A law without an overload here is refused
// with the list of those that have one.
struct Readings {
    const std::vector<double>& g;  // [1/s]
    const std::vector<double>& t;  // [Pa]
    std::size_t N;
    const FannReading *r600, *r300;
    bool api;        // θ600 and θ300 given: the API RP 13D relations
    std::string ls;  // "least squares (N readings)"
    double m;        // Papanastasiou parameter for the regularised laws
    const std::string& where;
};

void fit(std::type_identity<Newtonian>, const Readings& rd, FannFit& f) {
    const auto& [g, t, N, r600, r300, api, ls, m, where] = rd;
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < N; ++i) sxy += g[i] * t[i], sxx += g[i] * g[i];
    Newtonian l{sxy / sxx};
    f.method = ls + ", through the origin";
    f.fitted = l;
    f.parameters = {{"mu", "Pa·s", l.mu}};
    f.field_units = {{"mu", "cP", l.mu * 1e3}};
}

void fit(std::type_identity<PowerLaw>, const Readings& rd, FannFit& f) {
    const auto& [g, t, N, r600, r300, api, ls, m, where] = rd;
    PowerLaw l;
    if (api) {
        // API RP 13D: n = 3.32 log10(θ600/θ300) (3.32 = 1/log10 2), K = 5.11 θ300 / 511^n
        // dyn·s^n/cm².
        l.n = std::log10(r600->dial / r300->dial) / std::log10(2.0);
        l.K = r300->dial * kFannPaPerDegree / std::pow(300 * kFannShearRatePerRpm, l.n);
        f.method = "API RP 13D from θ600/θ300";
    } else {
        std::vector<double> lx, ly;
        for (std::size_t i = 0; i < N; ++i)
            if (t[i] > 0) lx.push_back(std::log(g[i])), ly.push_back(std::log(t[i]));
        if (lx.size() < 2)
            throw InputError(where + ": a power law needs at least two readings above 0°");
        Sums s = linear_fit(lx, ly);
        l.n = s.b, l.K = std::exp(s.a);
        f.method = fmt::format("least squares of log τ on log γ̇ ({} readings)", lx.size());
    }
    f.fitted = l;
    f.parameters = {{"K", "Pa·s^n", l.K}, {"n", "1", l.n}};
    f.field_units = {{"K", "lb·s^n/100ft²", l.K / kPaPerLbPer100ft2}, {"n", "1", l.n}};
}

void fit(std::type_identity<Bingham>, const Readings& rd, FannFit& f) {
    const auto& [g, t, N, r600, r300, api, ls, m, where] = rd;
    Bingham l;
    l.m = m;
    if (api) {
        // API RP 13D: PV = θ600 − θ300 [cP], YP = θ300 − PV [lb/100ft²]; here with the
        // instrument's own factors, so PV = Δτ/Δγ̇ and YP = τ300 − PV γ̇300 exactly.
        const double g3 = 300 * kFannShearRatePerRpm, g6 = 600 * kFannShearRatePerRpm;
        const double t3 = r300->dial * kFannPaPerDegree, t6 = r600->dial * kFannPaPerDegree;
        l.pv = (t6 - t3) / (g6 - g3);
        l.yp = t3 - l.pv * g3;
        f.method = "API RP 13D from θ600/θ300 (PV = θ600 − θ300, YP = θ300 − PV)";
    } else {
        Sums s = linear_fit(g, t);
        l.pv = s.b, l.yp = s.a;
        f.method = ls;
    }
    f.fitted = l;
    f.parameters = {{"pv", "Pa·s", l.pv}, {"yp", "Pa", l.yp}};
    if (api)
        f.field_units = {{"PV", "cP", r600->dial - r300->dial},
                         {"YP", "lb/100ft²", r300->dial - (r600->dial - r300->dial)}};
    else
        f.field_units = {{"PV", "cP", l.pv * 1e3}, {"YP", "lb/100ft²", l.yp / kPaPerLbPer100ft2}};
    if (l.yp < 0)
        throw InputError(
            fmt::format("{}: the Bingham fit gives a negative yield point YP = {:.4g} Pa; a "
                        "negative yield stress is not physical (the readings bend upwards) — "
                        "use rheology.law = \"power-law\" or \"herschel-bulkley\"",
                        where, l.yp));
}

void fit(std::type_identity<HerschelBulkley>, const Readings& rd, FannFit& f) {
    const auto& [g, t, N, r600, r300, api, ls, m, where] = rd;
    if (N < 3)
        throw InputError(
            fmt::format("{}: herschel-bulkley has three parameters and needs at least three "
                        "Fann readings (got {})",
                        where, N));
    // Coarse scan, then golden-section refinement of the residual in n.
    double best_n = 1, best_r = INFINITY, tau0 = 0, K = 0;
    const double n_lo = 0.01, n_hi = 3.0, dn = 0.01;
    for (double n = n_lo; n <= n_hi + 1e-12; n += dn) {
        double r = hb_for_n(g, t, n, tau0, K);
        if (r < best_r) best_r = r, best_n = n;
    }
    double a = std::max(n_lo, best_n - dn), b = std::min(n_hi, best_n + dn);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - phi * (b - a), d = a + phi * (b - a);
    double fc = hb_for_n(g, t, c, tau0, K), fd = hb_for_n(g, t, d, tau0, K);
    for (int it = 0; it < 200 && b - a > 1e-13; ++it) {
        if (fc < fd)
            b = d, d = c, fd = fc, c = b - phi * (b - a), fc = hb_for_n(g, t, c, tau0, K);
        else
            a = c, c = d, fc = fd, d = a + phi * (b - a), fd = hb_for_n(g, t, d, tau0, K);
    }
    HerschelBulkley l;
    l.n = 0.5 * (a + b);
    hb_for_n(g, t, l.n, tau0, K);
    l.tau0 = tau0, l.K = K, l.m = m;
    f.method = ls + " in τ, n by golden section";
    f.fitted = l;
    f.parameters = {{"tau0", "Pa", l.tau0}, {"K", "Pa·s^n", l.K}, {"n", "1", l.n}};
    f.field_units = {{"tau0", "lb/100ft²", l.tau0 / kPaPerLbPer100ft2},
                     {"K", "lb·s^n/100ft²", l.K / kPaPerLbPer100ft2},
                     {"n", "1", l.n}};
}

template <class L>
constexpr bool kFannFitted = requires(const Readings& rd, FannFit& f) {
    fit(std::type_identity<L>{}, rd, f);
};

// "a, b or c".
std::string join_last(const std::vector<std::string>& v, const char* last) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i)
        s += (i == 0 ? "" : i + 1 == v.size() ? last : ", ") + v[i];
    return s;
}

std::string fitted_laws() {
    std::vector<std::string> names;
    for_each_type<Laws>([&]<class L>() {
        if constexpr (kFannFitted<L>) names.push_back(L::name);
    });
    return join_last(names, " or ");
}
}  // namespace

void check_readings(const std::vector<FannReading>& readings, const std::string& where) {
    if (readings.size() < 2)
        throw InputError(fmt::format("{}: {} Fann reading{} given; a law needs at least two readings "
                                     "(e.g. rpm600 and rpm300)",
                                     where, readings.size(), readings.size() == 1 ? "" : "s"));
    auto r = readings;
    std::sort(r.begin(), r.end(), [](auto& a, auto& b) { return a.rpm < b.rpm; });
    for (std::size_t i = 0; i < r.size(); ++i) {
        if (!std::isfinite(r[i].rpm) || r[i].rpm <= 0)
            throw InputError(fmt::format("{}: a Fann speed must be > 0 rpm (got {})", where, r[i].rpm));
        if (!std::isfinite(r[i].dial) || r[i].dial < 0)
            throw InputError(fmt::format("{}: the dial reading at {} rpm must be >= 0 degrees (got {})", where,
                                         rpm_str(r[i].rpm), r[i].dial));
        if (i > 0 && r[i].rpm == r[i - 1].rpm)
            throw InputError(fmt::format("{}: two readings at {} rpm", where, rpm_str(r[i].rpm)));
        if (i > 0 && r[i].dial < r[i - 1].dial)
            throw InputError(fmt::format(
                "{}: Fann readings are not monotone in rpm: {}° at {} rpm is below {}° at {} rpm; the dial "
                "reading (shear stress) cannot fall as the speed (shear rate) rises — check the readings",
                where, r[i].dial, rpm_str(r[i].rpm), r[i - 1].dial, rpm_str(r[i - 1].rpm)));
    }
    if (r.front().dial == r.back().dial)
        throw InputError(fmt::format("{}: every Fann reading is {}°; a mud whose stress does not rise with "
                                     "shear rate cannot be fitted",
                                     where, r.front().dial));
}

std::vector<FannReading> fann_readings(const Law& law, const std::vector<double>& rpms) {
    std::vector<FannReading> out;
    for (double rpm : rpms) out.push_back({rpm, stress(law, rpm * kFannShearRatePerRpm) / kFannPaPerDegree});
    return out;
}

FannFit fit_fann(const std::vector<FannReading>& readings, const std::string& law, double m,
                 const std::string& where) {
    check_readings(readings, where);
    const std::optional<Law> proto = find_law(law);
    if (!proto)
        throw InputError(
            fmt::format("{}: rheology.law = \"{}\" is not a known rheology law; known laws: {}",
                        where, law, known_laws()));
    FannFit f;
    f.law = law;
    f.readings = readings;
    std::sort(f.readings.begin(), f.readings.end(), [](auto& a, auto& b) { return a.rpm < b.rpm; });
    for (auto& r : f.readings) {
        f.gamma_dot.push_back(r.rpm * kFannShearRatePerRpm);
        f.stress_measured.push_back(r.dial * kFannPaPerDegree);
    }
    const auto& g = f.gamma_dot;
    const auto& t = f.stress_measured;
    const std::size_t N = g.size();
    const FannReading* r600 = at(f.readings, 600);
    const FannReading* r300 = at(f.readings, 300);
    const bool api = r600 && r300 && r300->dial > 0;
    const std::string ls = fmt::format("least squares ({} readings)", N);

    const Readings rd{g, t, N, r600, r300, api, ls, m, where};
    std::visit(
        [&](const auto& l) {
            using L = std::decay_t<decltype(l)>;
            if constexpr (kFannFitted<L>) {
                fit(std::type_identity<L>{}, rd, f);
            } else {
                std::vector<std::string> keys;
                for (const auto& p : L::params())
                    if (!p.def) keys.push_back(std::string("rheology.") + p.key);
                std::string why;
                if constexpr (requires { L::no_fann_fit; })
                    why = fmt::format(" ({})", L::no_fann_fit);
                throw InputError(fmt::format(
                    "{}: a {} law cannot be fitted from Fann readings{}; give {}, or choose {}",
                    where, L::name, why, join_last(keys, " and "), fitted_laws()));
            }
        },
        *proto);
    check(f.fitted, where + " (fitted)");

    // Fit quality: the Bingham fit is evaluated as the ideal law the relations assume; the
    // regularisation (m) changes τ by YP·exp(−m γ̇), below 1e-40 at the viscometer's rates.
    double se = 0;
    for (std::size_t i = 0; i < N; ++i) {
        const double s = stress(f.fitted, g[i]);
        f.stress_fitted.push_back(s);
        se += (s - t[i]) * (s - t[i]);
        if (t[i] > 0) f.max_rel_error = std::max(f.max_rel_error, std::abs(s - t[i]) / t[i]);
    }
    f.rms_error_pa = std::sqrt(se / double(N));
    return f;
}

std::string format(const FannFit& f) {
    std::string s = fmt::format("Fann fit: {} ({})\n", f.law, f.method);
    for (auto& p : f.parameters) s += fmt::format("  {:<6} = {:.6g} {}\n", p.name, p.value, p.unit);
    s += "  field units:";
    for (auto& p : f.field_units) s += fmt::format(" {} = {:.4g} {};", p.name, p.value, p.unit);
    s.back() = '\n';
    s += "     rpm   γ̇ [1/s]   dial [°]   τ [Pa]   τ fit [Pa]   error\n";
    for (std::size_t i = 0; i < f.readings.size(); ++i) {
        const double e = f.stress_measured[i] > 0
                             ? (f.stress_fitted[i] - f.stress_measured[i]) / f.stress_measured[i]
                             : 0.0;
        s += fmt::format("  {:>6g}  {:>8.4g}  {:>9.4g}  {:>7.4g}  {:>11.4g}  {:>+6.2f}%\n", f.readings[i].rpm,
                         f.gamma_dot[i], f.readings[i].dial, f.stress_measured[i], f.stress_fitted[i], 100 * e);
    }
    s += fmt::format("  rms error {:.4g} Pa, max relative error {:.3g}%\n", f.rms_error_pa, 100 * f.max_rel_error);
    return s;
}

nlohmann::json to_json(const FannFit& f) {
    nlohmann::json j;
    j["law"] = f.law;
    j["method"] = f.method;
    j["parameters"] = to_json(f.fitted);
    nlohmann::json field = nlohmann::json::object();
    for (auto& p : f.field_units) field[p.name] = {{"value", p.value}, {"unit", p.unit}};
    j["field_units"] = field;
    nlohmann::json rd = nlohmann::json::array();
    for (std::size_t i = 0; i < f.readings.size(); ++i)
        rd.push_back({{"rpm", f.readings[i].rpm},
                      {"dial", f.readings[i].dial},
                      {"shear_rate", f.gamma_dot[i]},
                      {"stress", f.stress_measured[i]},
                      {"stress_fit", f.stress_fitted[i]}});
    j["readings"] = rd;
    j["rms_error_pa"] = f.rms_error_pa;
    j["max_rel_error"] = f.max_rel_error;
    j["conversions"] = {{"shear_rate_per_rpm", kFannShearRatePerRpm}, {"pa_per_dial_degree", kFannPaPerDegree}};
    return j;
}

}  // namespace bridgelb::rheology
