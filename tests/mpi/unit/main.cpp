// GoogleTest on MPI ranks (tests/mpi/mpi.cmake runs it under mpiexec with 2 and 4 ranks): every
// rank runs every test, the collectives inside them in the same order, and the process fails
// when any rank's test failed (each rank prints its own results). Assertions inside a test that
// makes collectives must be non-fatal (EXPECT_*), so a failing rank still takes part in them.
#include <gtest/gtest.h>

#include <cstdint>

#include "bridgelb/parallel/comm.hpp"

int main(int argc, char** argv) {
    bridgelb::parallel::Session mpi(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    const int failed = RUN_ALL_TESTS();
    const auto failing_ranks = bridgelb::parallel::sum(std::int64_t(failed != 0));
    return mpi.finish(failing_ranks > 0 ? 1 : 0);
}
