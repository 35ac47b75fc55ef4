// GoogleTest main for MPI test binaries: every rank runs every test, only rank 0 prints, and
// all ranks agree on the verdict (a failure on any rank fails the run on every rank).
#include <gtest/gtest.h>
#include <mpi.h>

#include "src/log.h"

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    kdswap::setLogRank(rank, rank == 0);
    ::testing::InitGoogleTest(&argc, argv);
    if (rank != 0) {
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
    }
    int failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
    int anyFailed = 0;
    MPI_Allreduce(&failed, &anyFailed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (rank == 0 && anyFailed && !failed)
        std::fprintf(stderr, "kdswap[0] error: a test failed on another rank\n");
    MPI_Finalize();
    return anyFailed;
}
