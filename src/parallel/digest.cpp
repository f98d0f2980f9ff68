#include "bridgelb/parallel/digest.hpp"

#include <cstring>
#include <type_traits>

namespace bridgelb::parallel {
namespace {
// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// Σ over the fluid cells of the block and the Q directions of the lattice L (lbm::Fluid or
// lbm::Thermal) of mix(global cell, direction, the stored bits).
template <int Q, class L>
std::uint64_t digest_of(const L& fl, const Block& b, const std::array<int, 3>& G) {
    const lbm::Grid& g = fl.grid();
    const auto pop = fl.raw_populations();
    using Stored = std::remove_cvref_t<decltype(pop[0])>;
    const auto flags = fl.flags();
    std::uint64_t sum = 0;
    for (int z = 0; z < g.nz; ++z)
        for (int y = 0; y < g.ny; ++y)
            for (int x = 0; x < g.nx; ++x) {
                if (flags[std::size_t(g.linear(x, y, z))] != lbm::kFluid) continue;
                const std::uint64_t cell =
                    std::uint64_t(b.lo[0] + x) +
                    std::uint64_t(G[0]) * (std::uint64_t(b.lo[1] + y) +
                                           std::uint64_t(G[1]) * std::uint64_t(b.lo[2] + z));
                const std::int64_t idx = g.index(x, y, z);
                for (int q = 0; q < Q; ++q) {
                    std::uint64_t bits = 0;
                    std::memcpy(&bits, &pop[std::size_t(fl.slot(q, idx))], sizeof(Stored));
                    sum += mix(mix(cell * Q + std::uint64_t(q)) ^ bits);
                }
            }
    return sum;
}
}  // namespace

template <class Real>
std::uint64_t populations_digest(const lbm::Fluid<Real>& fl, const Block& b,
                                 const std::array<int, 3>& G) {
    return digest_of<lbm::d3q19::Q>(fl, b, G);
}
std::uint64_t populations_digest(const lbm::Thermal& th, const Block& b,
                                 const std::array<int, 3>& G) {
    return digest_of<lbm::d3q7::Q>(th, b, G);
}
std::uint64_t grains_digest(const dem::System& s) {
    const auto& P = s.particles();
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < P.size(); ++i) {
        if (P.ghost[i]) continue;
        std::uint64_t h = mix(std::uint64_t(P.id[i]));
        for (const auto* a : {&P.x, &P.v, &P.w})
            for (int k = 0; k < 3; ++k) {
                std::uint64_t bits = 0;
                const double v = (*a)[i][k];
                std::memcpy(&bits, &v, sizeof bits);
                h = mix(h ^ bits);
            }
        sum += h;
    }
    return sum;
}

template std::uint64_t populations_digest(const lbm::Fluid<double>&, const Block&,
                                          const std::array<int, 3>&);
template std::uint64_t populations_digest(const lbm::Fluid<float>&, const Block&,
                                          const std::array<int, 3>&);

}  // namespace bridgelb::parallel
