// GoogleTest main for the serial test binaries. A filter that selects no test is a failure
// (a typo in a ctest entry's --gtest_filter would otherwise pass with nothing run), and so is a
// skipped test where KDSWAP_REQUIRE_ALL=1 (tests/require_all.h).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/require_all.h"

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    const int failed = RUN_ALL_TESTS();
    if (::testing::UnitTest::GetInstance()->test_to_run_count() == 0) {
        std::fprintf(stderr, "error: no test matches --gtest_filter=%s\n",
                     ::testing::GTEST_FLAG(filter).c_str());
        return 1;
    }
    return failed != 0 ? failed : kdswap::test::skippedTestsFail("");
}
