// difelice-chi: χ(Re) and the voidage factor ε^(−χ) of Di Felice (1994) against the table of
// docs/references.md §4.1 (values copied below with that citation).
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "bridgelb/unresolved/drag_di_felice.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;

validation::Result run() {
    // docs/references.md §4.1 [DER from Di Felice 1994, IJMF 20:153]: Re_p, chi, eps^-chi at ε =
    // 0.4, 0.5, 0.6, 0.8, 0.9.
    const double t[][7] = {
        {0.01, 3.6986, 29.635, 12.983, 6.615, 2.283, 1.477}, {0.1, 3.6714, 28.908, 12.741, 6.524, 2.269, 1.472},
        {1, 3.4890, 24.457, 11.228, 5.943, 2.178, 1.444},     {10, 3.1264, 17.543, 8.732, 4.938, 2.009, 1.390},
        {31.6, 3.0500, 16.358, 8.282, 4.749, 1.975, 1.379},   {100, 3.1264, 17.543, 8.732, 4.938, 2.009, 1.390},
        {1000, 3.4890, 24.457, 11.228, 5.943, 2.178, 1.444},  {10000, 3.6714, 28.908, 12.741, 6.524, 2.269, 1.472}};
    const double eps[5] = {0.4, 0.5, 0.6, 0.8, 0.9};
    // The table is printed with 4 decimals for χ and 3 for ε^-χ: an entry agrees when the
    // computed value rounds to it, i.e. |computed − table| ≤ half a unit of the last digit.
    double worst = 0, worst_rel = 0;
    nlohmann::json rows = nlohmann::json::array();
    for (auto& r : t) {
        const double chi = unresolved::di_felice::chi(r[0]);
        worst = std::max(worst, std::abs(chi - r[1]) / 0.5e-4);
        worst_rel = std::max(worst_rel, std::abs(chi - r[1]) / r[1]);
        for (int k = 0; k < 5; ++k) {
            const double f = unresolved::di_felice::voidage_factor(eps[k], r[0]);
            worst = std::max(worst, std::abs(f - r[2 + k]) / 0.5e-3);
            worst_rel = std::max(worst_rel, std::abs(f - r[2 + k]) / r[2 + k]);
        }
        rows.push_back({r[0], chi, r[1]});
    }
    const std::string dir = validation::output_dir();
    if (!dir.empty()) {
        std::ofstream o(dir + "/unresolved-difelice-chi.csv");
        o << "re,chi,eps_0.4,eps_0.6,eps_0.9\n";
        for (double lr = -2; lr <= 4.0001; lr += 0.05) {
            const double re = std::pow(10.0, lr);
            o << fmt::format("{:.6g},{:.6f},{:.6f},{:.6f},{:.6f}\n", re, unresolved::di_felice::chi(re),
                             unresolved::di_felice::voidage_factor(0.4, re),
                             unresolved::di_felice::voidage_factor(0.6, re),
                             unresolved::di_felice::voidage_factor(0.9, re));
        }
        std::ofstream tab(dir + "/unresolved-difelice-chi-table.csv");
        tab << "re,chi_ref,eps_0.4,eps_0.6,eps_0.9\n";
        for (auto& r : t) tab << fmt::format("{},{},{},{},{}\n", r[0], r[1], r[2], r[4], r[6]);
    }
    validation::Result res;
    res.name = "difelice-chi";
    res.quantity = "largest |computed - table| of chi(Re) and eps^-chi (48 entries), in half units of the "
                   "table's last printed digit";
    res.value = worst;
    res.reference = 0;
    res.rel_error = worst;
    res.tolerance = 1.0;  // every entry rounds to the printed value
    res.pass = worst <= res.tolerance;
    res.source = "Di Felice (1994) IJMF 20:153, Eq. 9; table docs/references.md §4.1";
    res.extra["rows"] = rows;
    res.extra["max_relative_deviation"] = worst_rel;
    return res;
}

BRIDGELB_VALIDATION("difelice-chi", "Di Felice chi(Re) and voidage factor against docs/references.md §4.1", run);
}  // namespace
