#include "bridgelb/parallel/comm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "bridgelb/core/error.hpp"

#if BRIDGELB_HAVE_MPI
#include <mpi.h>
#endif

namespace bridgelb::parallel {
namespace {
#if BRIDGELB_HAVE_MPI
bool g_mpi = false;  // MPI_Init was called (launched by an MPI launcher)

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
        if (std::getenv(v)) return true;
    return false;
}
#endif
}  // namespace

Session::Session(int& argc, char**& argv) {
#if BRIDGELB_HAVE_MPI
    if (launched_by_mpi()) {
        // OpenMP threads run inside each rank; only the main thread calls MPI.
        int provided = 0;
        MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
        g_mpi = started_ = true;
    }
#else
    (void)argc, (void)argv;
    // Several copies of a build without MPI would each run the whole case into the same files.
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* n = std::getenv(v); n && std::atoi(n) > 1) {
            std::fprintf(stderr,
                         "error: launched on %s ranks, but this build has no MPI (configured with "
                         "-DBRIDGELB_MPI=OFF or without libopenmpi-dev): run it without mpirun, or "
                         "rebuild with MPI\n",
                         n);
            std::exit(2);
        }
#endif
}

int Session::finish(int exit_code) {
#if BRIDGELB_HAVE_MPI
    if (started_) {
        started_ = false;
        if (exit_code != 0 && size() > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
        MPI_Finalize();
        g_mpi = false;
    }
#endif
    return exit_code;
}

Session::~Session() {
    finish(0);
}

bool mpi_built() {
    return BRIDGELB_HAVE_MPI;
}

int rank() {
#if BRIDGELB_HAVE_MPI
    if (g_mpi) {
        int r = 0;
        MPI_Comm_rank(MPI_COMM_WORLD, &r);
        return r;
    }
#endif
    return 0;
}

int size() {
#if BRIDGELB_HAVE_MPI
    if (g_mpi) {
        int s = 1;
        MPI_Comm_size(MPI_COMM_WORLD, &s);
        return s;
    }
#endif
    return 1;
}

void barrier() {
#if BRIDGELB_HAVE_MPI
    if (g_mpi) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

std::vector<double> all_gather(const std::vector<double>& v) {
#if BRIDGELB_HAVE_MPI
    if (g_mpi && size() > 1) {
        std::vector<double> out(v.size() * static_cast<std::size_t>(size()));
        MPI_Allgather(v.data(), int(v.size()), MPI_DOUBLE, out.data(), int(v.size()), MPI_DOUBLE,
                      MPI_COMM_WORLD);
        return out;
    }
#endif
    return v;
}

std::vector<double> all_gather(double v) {
    return all_gather(std::vector<double>{v});
}

std::vector<std::int64_t> all_gather(std::int64_t v) {
#if BRIDGELB_HAVE_MPI
    if (g_mpi && size() > 1) {
        std::vector<std::int64_t> out(static_cast<std::size_t>(size()));
        MPI_Allgather(&v, 1, MPI_INT64_T, out.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
        return out;
    }
#endif
    return {v};
}

double sum(double v) {
    double s = 0;
    for (double x : all_gather(v)) s += x;
    return s;
}

std::int64_t sum(std::int64_t v) {
    std::int64_t s = 0;
    for (std::int64_t x : all_gather(v)) s += x;
    return s;
}

std::uint64_t sum_wrapping(std::uint64_t v) {
    std::uint64_t s = 0;
    for (std::int64_t x : all_gather(std::int64_t(v))) s += std::uint64_t(x);
    return s;
}

std::vector<std::vector<std::byte>> gather_to_root(std::span<const std::byte> mine) {
#if BRIDGELB_HAVE_MPI
    const int n = size();
    if (g_mpi && n > 1) {
        if (mine.size() > std::size_t(std::numeric_limits<int>::max()))
            throw RunError(fmt::format(
                "gather_to_root: {} bytes on rank {} exceed MPI's int count; use more ranks",
                mine.size(), rank()));
        const int count = int(mine.size());
        std::vector<int> counts(static_cast<std::size_t>(n)), disp(static_cast<std::size_t>(n));
        MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
        std::vector<std::byte> flat;
        const bool root = rank() == 0;
        if (root) {
            std::size_t total = 0;
            for (int r = 0; r < n; ++r) {
                if (total > std::size_t(std::numeric_limits<int>::max()))
                    throw RunError(
                        "gather_to_root: the gathered data exceed MPI's int displacement (2 GiB)");
                disp[std::size_t(r)] = int(total), total += std::size_t(counts[std::size_t(r)]);
            }
            flat.resize(total);
        }
        MPI_Gatherv(mine.data(), count, MPI_BYTE, flat.data(), counts.data(), disp.data(), MPI_BYTE,
                    0, MPI_COMM_WORLD);
        std::vector<std::vector<std::byte>> out;
        if (root)
            for (int r = 0; r < n; ++r)
                out.emplace_back(flat.begin() + disp[std::size_t(r)],
                                 flat.begin() + disp[std::size_t(r)] + counts[std::size_t(r)]);
        return out;
    }
#endif
    return {std::vector<std::byte>(mine.begin(), mine.end())};
}

void broadcast(std::span<double> values) {
#if BRIDGELB_HAVE_MPI
    if (g_mpi && size() > 1 && !values.empty()) {
        if (values.size() > std::size_t(std::numeric_limits<int>::max()))
            throw RunError("broadcast: more values than MPI's int count");
        MPI_Bcast(values.data(), int(values.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    }
#endif
    (void)values;
}

namespace {
// The one all-to-all of both element types: counts first (MPI_Alltoall), then the lists.
// recv_sizes: what each rank sends here when the caller knows it (a repeated pattern); empty:
// exchanged first.
template <class T>
std::vector<std::vector<T>> exchange_lists(const std::vector<std::vector<T>>& send,
                                           std::span<const std::size_t> recv_sizes
#if BRIDGELB_HAVE_MPI
                                           ,
                                           MPI_Datatype type
#endif
) {
#if BRIDGELB_HAVE_MPI
    const int n = size();
    if (g_mpi && n > 1) {
        std::vector<int> scount(n), rcount(n), sdisp(n), rdisp(n);
        for (int r = 0; r < n; ++r) {
            if (send[std::size_t(r)].size() > std::size_t(std::numeric_limits<int>::max()))
                throw RunError("all_to_all: a list exceeds MPI's int count; use more ranks");
            scount[r] = int(send[std::size_t(r)].size());
        }
        if (recv_sizes.size() == std::size_t(n))
            for (int r = 0; r < n; ++r) rcount[r] = int(recv_sizes[std::size_t(r)]);
        else
            MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD);
        std::vector<T> sflat, rflat;
        for (int r = 0; r < n; ++r) {
            sdisp[r] = int(sflat.size());
            sflat.insert(sflat.end(), send[std::size_t(r)].begin(), send[std::size_t(r)].end());
        }
        int total = 0;
        for (int r = 0; r < n; ++r) rdisp[r] = total, total += rcount[r];
        rflat.resize(std::size_t(total));
        MPI_Alltoallv(sflat.data(), scount.data(), sdisp.data(), type, rflat.data(), rcount.data(),
                      rdisp.data(), type, MPI_COMM_WORLD);
        std::vector<std::vector<T>> out(static_cast<std::size_t>(n));
        for (int r = 0; r < n; ++r)
            out[std::size_t(r)].assign(rflat.begin() + rdisp[r],
                                       rflat.begin() + rdisp[r] + rcount[r]);
        return out;
    }
#endif
    (void)recv_sizes;
    return {send.empty() ? std::vector<T>{} : send[0]};
}
}  // namespace

std::vector<std::vector<std::int32_t>> all_to_all(
    const std::vector<std::vector<std::int32_t>>& send) {
#if BRIDGELB_HAVE_MPI
    return exchange_lists(send, {}, MPI_INT32_T);
#else
    return exchange_lists(send, {});
#endif
}

std::vector<std::vector<std::byte>> exchange_with(std::span<const int> peers,
                                                  const std::vector<std::vector<std::byte>>& send,
                                                  std::span<const std::size_t> recv_sizes) {
    const std::size_t n = peers.size();
    if (send.size() != n || (!recv_sizes.empty() && recv_sizes.size() != n))
        throw RunError(fmt::format("exchange_with: {} peers, {} lists to send, {} sizes", n,
                                   send.size(), recv_sizes.size()));
    std::vector<std::vector<std::byte>> in(n);
    if (n == 0) return in;
#if BRIDGELB_HAVE_MPI
    constexpr int kCountTag = 1801, kDataTag = 1802;  // apart from the fluid halo's
    for (const auto& b : send)
        if (b.size() > std::size_t(std::numeric_limits<int>::max()))
            throw RunError("exchange_with: a list exceeds MPI's int count; use more ranks");
    std::vector<MPI_Request> req;
    req.reserve(2 * n);
    std::vector<std::uint64_t> count(n);
    if (recv_sizes.empty()) {
        std::vector<std::uint64_t> mine(n);
        for (std::size_t k = 0; k < n; ++k) {
            mine[k] = send[k].size();
            MPI_Irecv(&count[k], 1, MPI_UINT64_T, peers[k], kCountTag, MPI_COMM_WORLD,
                      &req.emplace_back());
        }
        for (std::size_t k = 0; k < n; ++k)
            MPI_Isend(&mine[k], 1, MPI_UINT64_T, peers[k], kCountTag, MPI_COMM_WORLD,
                      &req.emplace_back());
        MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
        req.clear();
    } else {
        for (std::size_t k = 0; k < n; ++k) count[k] = recv_sizes[k];
    }
    for (std::size_t k = 0; k < n; ++k) {
        in[k].resize(count[k]);
        MPI_Irecv(in[k].data(), int(count[k]), MPI_BYTE, peers[k], kDataTag, MPI_COMM_WORLD,
                  &req.emplace_back());
    }
    for (std::size_t k = 0; k < n; ++k)
        MPI_Isend(send[k].data(), int(send[k].size()), MPI_BYTE, peers[k], kDataTag, MPI_COMM_WORLD,
                  &req.emplace_back());
    MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
    return in;
#else
    throw RunError("exchange_with: messages between ranks in a build without MPI");
#endif
}

void or_each(std::span<std::uint8_t> bits) {
#if BRIDGELB_HAVE_MPI
    if (g_mpi && size() > 1 && !bits.empty()) {
        if (bits.size() > std::size_t(std::numeric_limits<int>::max()))
            throw RunError("or_each: the list exceeds MPI's int count");
        MPI_Allreduce(MPI_IN_PLACE, bits.data(), int(bits.size()), MPI_UINT8_T, MPI_BOR,
                      MPI_COMM_WORLD);
    }
#else
    (void)bits;
#endif
}

void sum_disjoint(std::span<double> values) {
#if BRIDGELB_HAVE_MPI
    if (g_mpi && size() > 1 && !values.empty()) {
        if (values.size() > std::size_t(std::numeric_limits<int>::max()))
            throw RunError("sum_disjoint: the list exceeds MPI's int count");
        MPI_Allreduce(MPI_IN_PLACE, values.data(), int(values.size()), MPI_DOUBLE, MPI_SUM,
                      MPI_COMM_WORLD);
    }
#else
    (void)values;
#endif
}

double min(double v) {
    double m = v;
    for (double x : all_gather(v)) m = std::min(m, x);
    return m;
}

double max(double v) {
    double m = v;
    for (double x : all_gather(v)) m = std::max(m, x);
    return m;
}

}  // namespace bridgelb::parallel
