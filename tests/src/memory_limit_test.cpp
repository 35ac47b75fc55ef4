// Sizes for --max-memory: units are powers of 1024, bad text and non-positive sizes are one
// error line naming the flag; the check passes at the limit and refuses one byte over it.
#include "src/memory_limit.h"

#include <gtest/gtest.h>

#include "src/log.h"

namespace kdswap {
namespace {

TEST(MemoryLimit, ParsesSizes) {
    EXPECT_EQ(parseByteSize("1048576", "--max-memory"), 1048576);
    EXPECT_EQ(parseByteSize("64K", "--max-memory"), 64 * 1024);
    EXPECT_EQ(parseByteSize("512M", "--max-memory"), 512LL << 20);
    EXPECT_EQ(parseByteSize("4G", "--max-memory"), 4LL << 30);
    EXPECT_EQ(parseByteSize("4GiB", "--max-memory"), 4LL << 30);
    EXPECT_EQ(parseByteSize("1.5g", "--max-memory"), 3LL << 29);
    EXPECT_EQ(parseByteSize("2T", "--max-memory"), 2LL << 40);
    for (const char* bad : {"", "lots", "4X", "4GB2", "-1G", "0", "0.1", "1e30G", "nan"}) {
        try {
            parseByteSize(bad, "--max-memory");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("--max-memory '"), std::string::npos) << e.what();
        }
    }
}

TEST(MemoryLimit, ChecksAtTheLimit) {
    EXPECT_NO_THROW(checkMemory(1000, 1000, "v.nii", "a brick"));
    try {
        checkMemory(3LL << 30, 1LL << 30, "v.nii", "a render rank's brick");
        ADD_FAILURE() << "accepted 3 GiB under a limit of 1 GiB";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "v.nii: needs 3.00 GiB for a render rank's brick, more than the limit of "
                  "1.00 GiB per rank (--max-memory)");
    }
    EXPECT_EQ(formatBytes(512), "512 bytes");
    EXPECT_EQ(formatBytes(3LL << 20), "3.0 MiB");
}

TEST(MemoryLimit, DefaultIsAShareOfPhysicalMemory) {
    const long long physical = physicalMemoryBytes();
    ASSERT_GT(physical, 0);
    EXPECT_EQ(defaultMemoryLimit(1), std::max(1LL << 30, physical / 4 * 3));
    EXPECT_LE(defaultMemoryLimit(8), defaultMemoryLimit(1));
    EXPECT_GE(defaultMemoryLimit(100000), 1LL << 30);
    EXPECT_GE(ranksOnThisNode(), 1);
}

}  // namespace
}  // namespace kdswap
