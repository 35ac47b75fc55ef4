// TIFF stacks through libtiff, against files other writers made (tests/data/tiff: Pillow 9.4's
// multi-page u16 with deflate and f32 with LZW, a folder of single-page u8 files, VTK 9.1's
// vtkTIFFWriter u16 with PackBits; values v = x + 10y + 100z + 150, a quarter of it for f32,
// x + 10y + 50z for the folder; row r of a page is y = r), kdswap's writer in strips and tiles with
// each compression and type, and one-line errors for what is not a grey stack.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

using test::expectError;
using test::tmpPath;

std::string fixture(const std::string& name) { return test::dataPath("tiff/" + name); }

TEST(TiffReader, StacksOtherWritersMadeReadEveryVoxel) {
    struct Case {
        const char* file;
        ScalarType type;
        double scale;
        int zStep, offset;  // v = scale·(x + 10y + zStep·z + offset)
        glm::dvec3 spacing;
    };
    for (const Case& c :
         {Case{"pil_u16_deflate.tif", ScalarType::U16, 1.0, 100, 150, {1, 1, 1}},
          Case{"pil_f32_lzw.tif", ScalarType::F32, 0.25, 100, 150, {1, 1, 1}},
          Case{"folder", ScalarType::U8, 1.0, 50, 0, {1, 1, 1}},
          Case{"vtk_u16_packbits.tif", ScalarType::U16, 1.0, 100, 150, {0.5, 1.25, 1}}}) {
        SCOPED_TRACE(c.file);
        auto source = openVolume(fixture(c.file), nullptr);
        const VolumeInfo& info = source->info();
        EXPECT_EQ(info.format, "tiff");
        EXPECT_EQ(info.dims, glm::ivec3(6, 5, 4));
        EXPECT_EQ(info.type, c.type);
        EXPECT_EQ(info.spacing, c.spacing);
        const auto expected = [&](int x, int y, int z) {
            return static_cast<float>(c.scale * (x + 10 * y + c.zStep * z + c.offset));
        };
        const VolumeRegion all = source->read(info.indexBox());
        int wrong = 0;
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 6; ++x) wrong += all.at({x, y, z}) != expected(x, y, z);
        EXPECT_EQ(wrong, 0);
        test::expectSubBox(*source, {{1, 2, 1}, {5, 5, 3}}, expected);
    }
}

TEST(TiffReader, WriterRoundTripsStripsAndTilesOfEveryType) {
    const glm::ivec3 dims{37, 21, 3};  // tiles of 16 overhang both axes
    for (ScalarType type : {ScalarType::U8, ScalarType::I8, ScalarType::U16, ScalarType::I16,
                            ScalarType::U32, ScalarType::I32, ScalarType::F32, ScalarType::F64})
        for (int compression : {1, 5, 8})
            for (int tile : {0, 16}) {
                SCOPED_TRACE(
                    fmt(scalarTypeName(type), " compression ", compression, " tile ", tile));
                VolumeInfo info;
                info.dims = dims;
                info.type = type;
                info.spacing = {0.5, 0.25, 2.0};
                VolumeRegion data;
                data.box = info.indexBox();
                for (long long i = 0; i < data.box.voxelCount(); ++i)
                    data.values.push_back(static_cast<float>((i * 37) % 120));
                TiffWriteOptions options;
                options.compression = compression;
                options.tileSize = tile;
                const std::string path =
                    tmpPath(fmt("w_", scalarTypeName(type), "_", compression, "_", tile, ".tif"));
                writeTiff(path, info, data, options);
                auto source = openVolume(path, nullptr);
                EXPECT_EQ(source->info().dims, dims);
                EXPECT_EQ(source->info().type, type);
                EXPECT_EQ(source->info().spacing, info.spacing);
                EXPECT_EQ(source->read(info.indexBox()).values, data.values);
                test::expectSubBox(*source, {{17, 5, 1}, {35, 19, 3}}, [&](int x, int y, int z) {
                    return data.at({x, y, z});
                });
            }
}

TEST(TiffReader, WhatIsNotAGreyStackIsOneLine) {
    expectError(fixture("rgb.tif"), "photometric interpretation 2: expected grey pixels");
    VolumeInfo info;
    info.dims = {37, 21, 3};
    info.type = ScalarType::U16;
    VolumeRegion ramp;
    ramp.box = info.indexBox();
    for (long long i = 0; i < ramp.box.voxelCount(); ++i)
        ramp.values.push_back(static_cast<float>(i % 1000));
    TiffWriteOptions deflate;
    deflate.compression = 8;
    writeTiff(tmpPath("e_plain.tif"), info, ramp, TiffWriteOptions{});
    writeTiff(tmpPath("e_deflate.tif"), info, ramp, deflate);
    const std::string good = tmpPath("e_plain.tif");
    std::ifstream in(good, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string text = bytes.str();
    ASSERT_GT(text.size(), 200u);
    std::ofstream(tmpPath("short.tif"), std::ios::binary) << text.substr(0, 8);
    expectError(tmpPath("short.tif"), "short.tif");
    // Deflate data overwritten (libtiff writes the strips first, from byte 8).
    std::ifstream deflated(tmpPath("e_deflate.tif"), std::ios::binary);
    std::ostringstream z;
    z << deflated.rdbuf();
    std::string corrupt = z.str();
    for (std::size_t i = 8; i < 40; ++i) corrupt[i] = static_cast<char>(0xA5);
    std::ofstream(tmpPath("corrupt.tif"), std::ios::binary) << corrupt;
    expectError(tmpPath("corrupt.tif"), "strip 0 does not decode");
    std::ofstream(tmpPath("plain.tif"), std::ios::binary) << "not a tiff at all";
    expectError(tmpPath("plain.tif"), "not a readable TIFF");
    // A folder whose slices differ, and one with no TIFF in it.
    const std::string mixed = tmpPath("mixed_stack");
    ::mkdir(mixed.c_str(), 0755);
    VolumeInfo a;
    a.dims = {6, 5, 1};
    a.type = ScalarType::U8;
    VolumeRegion da;
    da.box = a.indexBox();
    da.values.assign(30, 1.0f);
    writeTiff(mixed + "/a.tif", a, da, TiffWriteOptions{});
    VolumeInfo b = a;
    b.dims = {6, 4, 1};
    VolumeRegion db;
    db.box = b.indexBox();
    db.values.assign(24, 1.0f);
    writeTiff(mixed + "/b.tif", b, db, TiffWriteOptions{});
    expectError(mixed, "6x4 u8, expected 6x5 u8");
    const std::string empty = tmpPath("empty_stack");
    ::mkdir(empty.c_str(), 0755);
    expectError(empty, "a folder with no .tif or .tiff file");
}

}  // namespace
}  // namespace kdswap
