// The slab-by-slab writer behind `kdswap generate`: raw, .nii, .nii.gz and HDF5 files written in
// slabs read back through the readers as the values written (floats exactly; u8 and u16 as
// round(v·255), round(v·65535)); an unfinished or incomplete write leaves no file behind; types
// and names it cannot write are refused with one line.
#include "src/io/volume_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

using test::tmpPath;

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// sphere:17 written in slabs of 5 slices (the last one short).
void writeSphere(const std::string& path, ScalarType type, VolumeRegion* all) {
    const auto source = openVolume("sphere:17", nullptr);
    VolumeInfo info = source->info();
    info.type = type;
    *all = source->read(info.indexBox());
    VolumeWriter writer(path, info);
    for (int z = 0; z < 17; z += 5)
        writer.append(source->read({{0, 0, z}, {17, 17, std::min(z + 5, 17)}}));
    writer.finish();
}

TEST(VolumeWriter, SlabsReadBackAsWritten) {
    struct Case {
        const char* name;
        ScalarType type;
        double scale;
    };
    for (const Case& c :
         {Case{"w_f32.raw", ScalarType::F32, 1.0}, Case{"w_u8.raw", ScalarType::U8, 255.0},
          Case{"w_f32.nii", ScalarType::F32, 1.0}, Case{"w_u16.nii.gz", ScalarType::U16, 65535.0},
          Case{"w_f64.nii.gz", ScalarType::F64, 1.0}, Case{"w_u16.h5", ScalarType::U16, 65535.0},
          Case{"w_f32.h5:/a/b", ScalarType::F32, 1.0}}) {
        SCOPED_TRACE(c.name);
        const std::string path = tmpPath(c.name);
        VolumeRegion expected;
        writeSphere(path, c.type, &expected);
        RawLayout raw;
        raw.dims = glm::ivec3(17);
        raw.type = c.type;
        const auto back = openVolume(path, &raw);
        EXPECT_EQ(back->info().dims, glm::ivec3(17));
        EXPECT_EQ(back->info().type, c.type);
        const VolumeRegion got = back->read(back->info().indexBox());
        ASSERT_EQ(got.values.size(), expected.values.size());
        int wrong = 0;
        for (std::size_t i = 0; i < got.values.size(); ++i) {
            const double want =
                c.scale == 1.0 ? expected.values[i] : std::round(expected.values[i] * c.scale);
            wrong += got.values[i] != static_cast<float>(want);
        }
        EXPECT_EQ(wrong, 0);
        if (std::string(c.name).find(".nii") != std::string::npos ||
            std::string(c.name).find(".h5") != std::string::npos) {
            // The generator's placement travels in the header: origin −1, spacing 2/16.
            EXPECT_NEAR(back->info().origin.x, -1.0, 1e-6);
            EXPECT_NEAR(back->info().spacing.z, 0.125, 1e-7);
        }
    }
}

TEST(VolumeWriter, AnUnfinishedOrIncompleteWriteLeavesNothing) {
    for (const char* name : {"w_partial.nii", "w_partial.h5"}) {
        SCOPED_TRACE(name);
        const std::string path = tmpPath(name);
        std::remove(path.c_str());
        const auto source = openVolume("sphere:8", nullptr);
        {
            VolumeWriter writer(path, source->info());
            writer.append(source->read({{0, 0, 0}, {8, 8, 3}}));
            EXPECT_THROW(
                {
                    try {
                        writer.finish();
                    } catch (const Error& e) {
                        EXPECT_NE(std::string(e.what()).find("3 of 8 slices written"),
                                  std::string::npos)
                            << e.what();
                        throw;
                    }
                },
                Error);
        }
        EXPECT_FALSE(exists(path));
        EXPECT_FALSE(exists(fmt(path, ".tmp.", getpid())));
    }
}

TEST(VolumeWriter, RefusesWhatItCannotWrite) {
    VolumeInfo info;
    info.dims = glm::ivec3(4);
    info.type = ScalarType::I16;
    EXPECT_THROW(VolumeWriter(tmpPath("w.raw"), info), Error);
    info.type = ScalarType::F32;
    EXPECT_THROW(VolumeWriter(tmpPath("w.raw.gz"), info), Error);
    EXPECT_THROW(VolumeWriter(tmpPath("no/such/folder/w.raw"), info), Error);
}

}  // namespace
}  // namespace kdswap
