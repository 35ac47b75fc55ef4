// KDSWAP_REQUIRE_ALL=1 (set by .ci/run): a skipped test is a failure, because ctest counts a
// GTEST_SKIP as passed and CI would stay green with the check never made. Shared by the two
// GoogleTest mains.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace kdswap::test {

inline bool requireAll() {
    const char* value = std::getenv("KDSWAP_REQUIRE_ALL");
    return value && std::strcmp(value, "1") == 0;
}

// 1 (with one line saying how many were skipped) when tests were skipped and every test is
// required; else 0.
inline int skippedTestsFail(const char* prefix) {
    const int skipped = ::testing::UnitTest::GetInstance()->skipped_test_count();
    if (skipped == 0 || !requireAll()) return 0;
    std::fprintf(stderr,
                 "%serror: %d test(s) skipped with KDSWAP_REQUIRE_ALL=1 (a missing dependency "
                 "is a failure here; the [  SKIPPED ] lines above name them)\n",
                 prefix, skipped);
    return 1;
}

}  // namespace kdswap::test
