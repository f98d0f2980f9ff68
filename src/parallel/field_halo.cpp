#include "bridgelb/parallel/field_halo.hpp"

#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

#if BRIDGELB_HAVE_MPI
#include <mpi.h>
#endif

namespace bridgelb::parallel {

FieldHalo::FieldHalo(const Decomposition& d, int rank) : block_(d.block(rank)) {
    const auto me = d.coords(rank);
    for (int f = 0; f < 6; ++f) {
        if (!d.halo_face(rank, f)) continue;
        const int a = f / 2, n = d.grid()[std::size_t(a)];
        auto c = me;
        c[std::size_t(a)] = (c[std::size_t(a)] + (f % 2 ? 1 : -1) + n) % n;  // periodic: wraps
        peer_[std::size_t(f)] = d.rank_at(c);
    }
}

std::size_t FieldHalo::plane_cells(int face) const {
    const int a = face / 2;
    return std::size_t(block_.n[std::size_t((a + 1) % 3)]) *
           std::size_t(block_.n[std::size_t((a + 2) % 3)]);
}

std::array<std::vector<double>, 6> FieldHalo::exchange(std::span<const double> values,
                                                       int per_cell) const {
    const auto& n = block_.n;
    const std::size_t pc = std::size_t(per_cell);
    if (values.size() != std::size_t(n[0]) * n[1] * n[2] * pc)
        throw RunError(fmt::format("FieldHalo: {} values for a block of {}x{}x{} cells x {}",
                                   values.size(), n[0], n[1], n[2], per_cell));
    std::array<std::vector<double>, 6> out, send;
    for (int f = 0; f < 6; ++f) {
        if (!has(f)) continue;
        // the other two axes, the lower one fastest
        const int a = f / 2, u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
        const int at = f % 2 ? n[std::size_t(a)] - 1 : 0;
        auto& s = send[std::size_t(f)];
        s.resize(plane_cells(f) * pc);
        std::size_t k = 0;
        for (int j = 0; j < n[std::size_t(v)]; ++j)
            for (int i = 0; i < n[std::size_t(u)]; ++i, ++k) {
                int c[3];
                c[a] = at, c[u] = i, c[v] = j;
                const std::size_t cell =
                    (std::size_t(c[2]) * n[1] + std::size_t(c[1])) * n[0] + std::size_t(c[0]);
                for (std::size_t q = 0; q < pc; ++q) s[k * pc + q] = values[cell * pc + q];
            }
        out[std::size_t(f)].resize(s.size());
    }
#if BRIDGELB_HAVE_MPI
    // Tag: the sender's face, so that two faces towards one neighbour (a periodic axis over
    // two ranks) stay apart; face f's ghost plane is the plane the neighbour sent through its
    // opposite face (f ^ 1).
    constexpr int kTag = 1900;
    std::vector<MPI_Request> req;
    for (int f = 0; f < 6; ++f)
        if (has(f))
            MPI_Irecv(out[std::size_t(f)].data(), int(out[std::size_t(f)].size()), MPI_DOUBLE,
                      peer_[std::size_t(f)], kTag + (f ^ 1), MPI_COMM_WORLD, &req.emplace_back());
    for (int f = 0; f < 6; ++f)
        if (has(f))
            MPI_Isend(send[std::size_t(f)].data(), int(send[std::size_t(f)].size()), MPI_DOUBLE,
                      peer_[std::size_t(f)], kTag + f, MPI_COMM_WORLD, &req.emplace_back());
    MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
#else
    for (int f = 0; f < 6; ++f)
        if (has(f)) throw RunError("FieldHalo: messages between ranks in a build without MPI");
#endif
    return out;
}

}  // namespace bridgelb::parallel
