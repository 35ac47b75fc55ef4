// `kdswap generate`: a generated volume written to a file renders as the generator itself (the
// values and, in NIfTI and HDF5, the placement travel exactly: sphere:33 has spacing 1/16 and
// origin −1, both exact in the header's floats), and what it cannot do is one line with nothing
// written.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/image.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

TEST(UnitGenerate, AFileRendersAsItsGenerator) {
    const std::string dir = freshDir("generate");
    const RunResult made = runKdswap(1, "generate sphere:33 " + dir + "/s.nii.gz");
    ASSERT_EQ(made.status, 0) << made.output;
    EXPECT_NE(made.output.find("33x33x33 f32"), std::string::npos) << made.output;
    const RunResult raw = runKdswap(1, "generate sphere:33 " + dir + "/s.raw --type u8");
    ASSERT_EQ(raw.status, 0) << raw.output;
    EXPECT_NE(raw.output.find("--raw-dims 33,33,33 --raw-type u8 --raw-spacing 0.0625"),
              std::string::npos)
        << raw.output;
    const RunResult h5 = runKdswap(1, "generate sphere:33 " + dir + "/s.h5:/fields/sphere");
    ASSERT_EQ(h5.status, 0) << h5.output;
    const std::string args = " --size 64x64 --exr-pixel float --quiet --out ";
    const std::vector<std::string> volumes = {"sphere:33", dir + "/s.nii.gz",
                                              dir + "/s.h5:/fields/sphere"};
    for (std::size_t i = 0; i < volumes.size(); ++i) {
        const RunResult r = runKdswap(
            3, "render --volume " + volumes[i] + args + dir + "/" + std::to_string(i) + ".exr");
        ASSERT_EQ(r.status, 0) << r.output;
    }
    const Image generated = readImage(dir + "/0.exr");
    EXPECT_EQ(maxAbsDifference(generated, readImage(dir + "/1.exr")), 0.0);
    EXPECT_EQ(maxAbsDifference(generated, readImage(dir + "/2.exr")), 0.0);
}

TEST(BadInputGenerate, NotAGeneratorOrAnUnwritableTypeIsOneLine) {
    const std::string dir = freshDir("generate_bad");
    ASSERT_EQ(runKdswap(1, "generate sphere:8 " + dir + "/x.nii").status, 0);
    const std::vector<std::string> before = listDir(dir);
    for (const auto& [args, needle] :
         {std::pair<std::string, std::string>{"generate " + dir + "/x.nii " + dir + "/y.raw",
                                              "expected a generator"},
          {"generate sphere:8 " + dir + "/y.raw --type i16", "expected f32, f64, u8 or u16"},
          {"generate sphere:8 " + dir + "/y.raw --type q7", "--type"},
          {"generate sphere:1 " + dir + "/y.raw", "expected at least 2"}}) {
        const RunResult r = runKdswap(2, args, 30);
        SCOPED_TRACE(args + ": " + r.output);
        for (int code : r.rankCodes) EXPECT_EQ(code, 1);
        EXPECT_NE(r.output.find(needle), std::string::npos) << needle;
        EXPECT_EQ(occurrences(r.output, "error: "), 1u);
        EXPECT_EQ(listDir(dir), before) << "nothing written";
    }
}

}  // namespace
}  // namespace kdswap::test
