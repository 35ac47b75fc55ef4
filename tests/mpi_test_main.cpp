// GoogleTest main for MPI test binaries: every rank runs every test, rank 0 prints the usual
// report, other ranks print only their failed assertions (prefixed with the rank), and all
// ranks agree on the verdict (a failure on any rank fails the run on every rank); a skipped
// test fails where KDSWAP_REQUIRE_ALL=1 (tests/require_all.h).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdio>
#include <string>

#include "src/log.h"
#include "tests/require_all.h"

namespace {

class FailurePrinter : public ::testing::EmptyTestEventListener {
  public:
    explicit FailurePrinter(int rank) : rank_(rank) {}
    // The name is kept here: asking UnitTest for it inside OnTestPartResult would take the
    // lock that AddTestPartResult already holds.
    void OnTestStart(const ::testing::TestInfo& test) override {
        name_ = std::string(test.test_suite_name()) + "." + test.name();
    }
    void OnTestPartResult(const ::testing::TestPartResult& result) override {
        if (!result.failed()) return;
        std::fprintf(stderr, "kdswap[%d] test failure in %s at %s:%d:\n%s\n", rank_, name_.c_str(),
                     result.file_name() ? result.file_name() : "?", result.line_number(),
                     result.message());
    }

  private:
    int rank_;
    std::string name_;
};

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    kdswap::setLogRank(rank, rank == 0);
    ::testing::InitGoogleTest(&argc, argv);
    if (rank != 0) {
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
        listeners.Append(new FailurePrinter(rank));
    }
    int failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
    // A filter that selects no test is a failure, not a pass.
    if (::testing::UnitTest::GetInstance()->test_to_run_count() == 0) {
        if (rank == 0)
            std::fprintf(stderr, "kdswap[0] error: no test matches --gtest_filter=%s\n",
                         ::testing::GTEST_FLAG(filter).c_str());
        failed = 1;
    }
    if (rank == 0 && kdswap::test::skippedTestsFail("kdswap[0] ")) failed = 1;
    int anyFailed = 0;
    MPI_Allreduce(&failed, &anyFailed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (rank == 0 && anyFailed && !failed)
        std::fprintf(stderr, "kdswap[0] error: a test failed on another rank\n");
    MPI_Finalize();
    return anyFailed;
}
