#pragma once
// The D3Q19 velocity set (Qian, d'Humières & Lallemand 1992, "Lattice BGK models for
// Navier–Stokes equation", Europhys. Lett. 17:479): directions, weights and opposites,
// defined once for the whole code. Lattice units: dx = dt = 1, c_s² = 1/3.
//
// Ordering: 0 rest; 1–6 the face neighbours (±x, ±y, ±z); 7–18 the edge neighbours.
// Every odd direction i is followed by its opposite, so opp(i) = i+1 for odd i and i−1 for
// even i > 0 — the TRT kernel relies on this pairing to loop over (i, opp i) pairs.
#include <array>

namespace bridgelb::lbm::d3q19 {

inline constexpr int Q = 19;
inline constexpr double cs2 = 1.0 / 3.0;

inline constexpr std::array<int, Q> cx{0, 1, -1, 0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 0, 0, 0, 0};
inline constexpr std::array<int, Q> cy{0, 0, 0, 1, -1, 0, 0, 1, -1, -1, 1, 0, 0, 0, 0, 1, -1, 1, -1};
inline constexpr std::array<int, Q> cz{0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 1, -1, -1, 1, 1, -1, -1, 1};

inline constexpr double w0 = 1.0 / 3.0;
inline constexpr double w1 = 1.0 / 18.0;
inline constexpr double w2 = 1.0 / 36.0;
inline constexpr std::array<double, Q> w{w0, w1, w1, w1, w1, w1, w1, w2, w2, w2,
                                         w2, w2, w2, w2, w2, w2, w2, w2, w2};

inline constexpr std::array<int, Q> opp = [] {
    std::array<int, Q> o{};
    o[0] = 0;
    for (int i = 1; i < Q; ++i) o[i] = (i % 2 == 1) ? i + 1 : i - 1;
    return o;
}();

// Compile-time check that the pairing above really is the opposite direction.
static_assert([] {
    for (int i = 0; i < Q; ++i)
        if (cx[opp[i]] != -cx[i] || cy[opp[i]] != -cy[i] || cz[opp[i]] != -cz[i]) return false;
    return true;
}());

}  // namespace bridgelb::lbm::d3q19
