#pragma once
// The ranks of a run (MPI_COMM_WORLD) and the few collectives the drivers need, with no MPI
// type in the interface: a build without MPI (-DBRIDGELB_MPI=OFF) has one rank and the same
// calls. MPI is started only when the process was launched by an MPI launcher (mpirun sets
// OMPI_COMM_WORLD_SIZE / PMIX_RANK / PMI_SIZE), so a plain `bridgelb run` stays a plain process.
//
// Reductions are deterministic for a fixed rank count: every rank gathers the values of all
// ranks and sums them in rank order, so all ranks hold the same bits and a rerun repeats them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace bridgelb::parallel {

/// Starts MPI (when launched by mpirun) for the process's lifetime; finish() ends it.
class Session {
  public:
    Session(int& argc, char**& argv);
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;
    ~Session();
    /// The process's exit code: a failed rank of a multi-rank run aborts the others (they could
    /// wait for it in a collective forever); otherwise MPI is finalised.
    int finish(int exit_code);

  private:
    bool started_ = false;
};

/// Built with MPI support.
bool mpi_built();
int rank();
int size();
void barrier();

/// Every rank's value, in rank order.
std::vector<double> all_gather(double v);
std::vector<double> all_gather(const std::vector<double>& v);  ///< same length on every rank
std::vector<std::int64_t> all_gather(std::int64_t v);
/// Σ over ranks in rank order (the same bits on every rank).
double sum(double v);
std::int64_t sum(std::int64_t v);
/// Element-wise bitwise or over the ranks, in place (MPI_Allreduce, MPI_BOR: exact).
void or_each(std::span<std::uint8_t> bits);
/// Element-wise sum over the ranks, in place (MPI_Allreduce, MPI_SUM), for arrays in which
/// each element is nonzero on one rank at most: x + 0 = x, so the result is that rank's value
/// bit for bit, whatever order MPI adds in (a −0 comes back +0). The unresolved coupling's
/// samples of the fields at the kernel cells, each cell held by one rank.
void sum_disjoint(std::span<double> values);
/// Σ modulo 2⁶⁴ (exact, order-free).
std::uint64_t sum_wrapping(std::uint64_t v);
/// Every rank's bytes gathered on rank 0, by rank (MPI_Gatherv); the other ranks get an empty
/// list. RunError when a rank's share exceeds MPI's int count (2 GiB).
std::vector<std::vector<std::byte>> gather_to_root(std::span<const std::byte> mine);
/// Rank 0's values on every rank, in place (the same length on every rank).
void broadcast(std::span<double> values);
/// Counts and int32 lists exchanged between every pair (MPI_Alltoall(v)): send[r] goes to rank
/// r; returns what each rank sent here, by rank.
std::vector<std::vector<std::int32_t>> all_to_all(
    const std::vector<std::vector<std::int32_t>>& send);
/// Byte lists exchanged with a few ranks only, point to point (MPI_Isend/MPI_Irecv; each
/// rank's packed grains to its neighbour blocks, parallel/dem_exchange.hpp): send[k] goes to
/// peers[k], and the k-th list returned is what peers[k] sent here. The relation must be
/// symmetric (r lists s exactly when s lists r). recv_sizes[k]: the bytes peers[k] sends, when
/// known (a repeated pattern: no count message); empty: exchanged first.
std::vector<std::vector<std::byte>> exchange_with(std::span<const int> peers,
                                                  const std::vector<std::vector<std::byte>>& send,
                                                  std::span<const std::size_t> recv_sizes = {});
/// Minimum and maximum over the ranks (exact: the same value on every rank).
double min(double v);
double max(double v);

}  // namespace bridgelb::parallel
