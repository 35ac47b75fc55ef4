// VTK XML image data (.vti) against files VTK 9.1 wrote (tests/data/vti, made with
// vtkXMLImageDataWriter; the values are v(x, y, z) = x + 10y + 100z − 150, as Int16, or a
// quarter of it as Float32): every encoding (appended raw and base64, inline base64, ASCII),
// uncompressed and zlib or lz4 in one or several blocks, UInt32 and UInt64 headers, big-endian,
// an extent that does not start at 0 and a Direction. Each file's every voxel, a sub-box, the
// spacing and the world position of voxels as VTK's TransformIndexToPhysicalPoint gave them.
// Corrupt and unsupported files (made from those by editing bytes) are one line naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

using test::slurp;
using test::tmpPath;

std::string fixture(const std::string& name) { return test::dataPath("vti/" + name); }

float expected(int x, int y, int z, bool quarter) {
    const float v = static_cast<float>(x + 10 * y + 100 * z - 150);
    return quarter ? 0.25f * v : v;
}

TEST(VtiReader, EveryEncodingVtkWritesReadsEveryVoxel) {
    struct Case {
        const char* file;
        ScalarType type;
    };
    for (const Case& c :
         {Case{"appended_base64_zlib.vti", ScalarType::I16},
          Case{"appended_raw_zlib_blocks.vti", ScalarType::I16},
          Case{"appended_raw_none.vti", ScalarType::F32},
          Case{"appended_base64_none_u64.vti", ScalarType::F32},
          Case{"appended_raw_lz4_u64.vti", ScalarType::I16},
          Case{"inline_binary_zlib.vti", ScalarType::F32},
          Case{"inline_binary_none.vti", ScalarType::I16}, Case{"ascii.vti", ScalarType::I16},
          Case{"bigendian_extent_direction.vti", ScalarType::I16}}) {
        SCOPED_TRACE(c.file);
        auto source = openVolume(fixture(c.file), nullptr);
        const VolumeInfo& info = source->info();
        EXPECT_EQ(info.format, "vti");
        EXPECT_EQ(info.dims, glm::ivec3(6, 5, 4));
        EXPECT_EQ(info.type, c.type);
        EXPECT_EQ(info.spacing, glm::dvec3(0.5, 1.25, 2.0));
        const bool quarter = c.type == ScalarType::F32;
        const VolumeRegion all = source->read(info.indexBox());
        int wrong = 0;
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 6; ++x)
                    wrong += all.at({x, y, z}) != expected(x, y, z, quarter);
        EXPECT_EQ(wrong, 0);
        // A sub-box that starts inside a block and ends in another (blocks of 48-96 bytes).
        test::expectSubBox(*source, {{1, 2, 1}, {5, 5, 4}},
                           [&](int x, int y, int z) { return expected(x, y, z, quarter); });
        // World positions, as VTK's TransformIndexToPhysicalPoint gave them.
        const bool placed = std::string(c.file) == "bigendian_extent_direction.vti";
        const glm::dvec3 p0 = info.worldFromIndex(glm::dvec3(0.0));
        const glm::dvec3 px = info.worldFromIndex(glm::dvec3(1, 0, 0));
        const glm::dvec3 py = info.worldFromIndex(glm::dvec3(0, 1, 0));
        const glm::dvec3 w0 = placed ? glm::dvec3(-2.25, 3.0, 3.5) : glm::dvec3(-1.0, 2.0, 3.5);
        const glm::dvec3 wx = placed ? glm::dvec3(-2.25, 3.5, 3.5) : glm::dvec3(-0.5, 2.0, 3.5);
        const glm::dvec3 wy = placed ? glm::dvec3(-3.5, 3.0, 3.5) : glm::dvec3(-1.0, 3.25, 3.5);
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(p0[a], w0[a], 1e-12);
            EXPECT_NEAR(px[a], wx[a], 1e-12);
            EXPECT_NEAR(py[a], wy[a], 1e-12);
        }
    }
}

// kdswap's writer (the tests' and the fuzz seeds'), every type, compressor and a block size
// that cuts rows, read back exactly; VTK reads its files too (checked by hand with VTK 9.1's
// vtkXMLImageDataReader: the same extent, spacing and values).
TEST(VtiReader, WriterRoundTripsEveryTypeAndCompressor) {
    const glm::ivec3 dims{7, 5, 4};
    for (ScalarType type : {ScalarType::U8, ScalarType::I8, ScalarType::U16, ScalarType::I16,
                            ScalarType::U32, ScalarType::I32, ScalarType::F32, ScalarType::F64})
        for (const char* compressor : {"", "zlib", "lz4"}) {
            SCOPED_TRACE(fmt(scalarTypeName(type), " ", compressor));
            VolumeInfo info;
            info.dims = dims;
            info.type = type;
            info.spacing = {0.5, 1.25, 2.0};
            info.origin = {-3.0, 4.5, 10.25};
            VolumeRegion data;
            data.box = info.indexBox();
            for (long long i = 0; i < data.box.voxelCount(); ++i)
                data.values.push_back(static_cast<float>((i * 37) % 120));
            VtiWriteOptions options;
            options.compressor = compressor;
            options.blockBytes = 24;  // blocks end inside rows
            const std::string path = tmpPath(fmt("w_", scalarTypeName(type), compressor, ".vti"));
            writeVti(path, info, data, options);
            auto source = openVolume(path, nullptr);
            EXPECT_EQ(source->info().dims, dims);
            EXPECT_EQ(source->info().spacing, info.spacing);
            EXPECT_EQ(source->info().origin, info.origin);
            EXPECT_EQ(source->read(info.indexBox()).values, data.values);
            test::expectSubBox(*source, {{2, 1, 1}, {6, 4, 3}}, [&](int x, int y, int z) {
                return data.at({x, y, z});
            });
        }
}

// Writes `text` as tmp/`name` and expects test::expectError's one line saying `what`.
void expectError(const std::string& name, const std::string& text, const std::string& what) {
    SCOPED_TRACE(name);
    test::spit(tmpPath(name), text);
    test::expectError(tmpPath(name), what);
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

TEST(VtiReader, CorruptAndUnsupportedFilesAreOneLine) {
    const std::string zlib = slurp(fixture("appended_raw_zlib_blocks.vti"));
    const std::string b64 = slurp(fixture("appended_base64_zlib.vti"));
    const std::string plain = slurp(fixture("appended_raw_none.vti"));
    const std::string inlined = slurp(fixture("inline_binary_none.vti"));
    const std::size_t data = zlib.find('_', zlib.find("<AppendedData")) + 1;
    expectError("truncated.vti", zlib.substr(0, zlib.size() - 40), "truncated");
    expectError("plain_truncated.vti", plain.substr(0, plain.size() - 60), "truncated");
    std::string flipped = zlib;
    flipped[data + 40] = static_cast<char>(flipped[data + 40] ^ 0x5a);  // inside block 0's bytes
    expectError("corrupt_block.vti", flipped, "corrupt zlib block");
    std::string header = zlib;
    header[data + 4] = '\x7f';  // block size 64 -> 127 + ...: blocks no longer add up
    expectError("block_header.vti", header, "corrupt zlib block 0: expected 127 bytes");
    std::string badChar = b64;
    badChar[b64.find('_', b64.find("<AppendedData")) + 3] = '*';
    expectError("base64.vti", badChar, "corrupt base64 data");
    expectError("compressor.vti", replaced(zlib, "vtkZLibDataCompressor", "vtkLZMADataCompressor"),
                "compressor 'vtkLZMADataCompressor': expected vtkZLibDataCompressor");
    expectError("type.vti", replaced(zlib, "type=\"ImageData\"", "type=\"PolyData\""),
                "VTKFile type 'PolyData': expected ImageData");
    expectError("int64.vti", replaced(zlib, "type=\"Int16\"", "type=\"Int64\""),
                "DataArray type 'Int64'");
    expectError(
        "components.vti",
        replaced(zlib, "format=\"appended\"", "NumberOfComponents=\"2\" format=\"appended\""),
        "DataArray with 2 components: expected 1 (scalars) or 3 (vectors)");
    // Three components are a vector field: the scalar array's bytes are a third of one.
    expectError(
        "vectors.vti",
        replaced(zlib, "format=\"appended\"", "NumberOfComponents=\"3\" format=\"appended\""),
        "the compressed array holds 240 bytes, expected 720");
    expectError("extent.vti", replaced(zlib, "WholeExtent=\"0 5", "WholeExtent=\"0 6"),
                "the piece's Extent differs from WholeExtent");
    expectError(
        "pieces.vti",
        replaced(zlib, "</ImageData>", "<Piece Extent=\"0 5 0 4 0 3\"></Piece></ImageData>"),
        "2 <Piece> elements: expected one");
    expectError("celldata.vti", replaced(zlib, "PointData", "CellData"), "no point-data array");
    expectError("noxml.vti", "not xml at all", "expected a <VTKFile> element");
    expectError("attribute.vti", replaced(zlib, "Origin=\"-1 2 3.5\"", "Origin=-1"),
                "malformed XML attribute");
    expectError("spacing.vti", replaced(zlib, "Spacing=\"0.5 1.25 2\"", "Spacing=\"0.5 0 2\""),
                "Spacing: expected positive values");
    expectError("offset.vti", replaced(zlib, "offset=\"0\"", "offset=\"99999\""), "truncated");
    expectError("underscore.vti", replaced(zlib, "   _", "   #"), "expected '_' before the data");
    expectError("inline_short.vti", replaced(inlined, "AAAA", ""), "truncated");
}

}  // namespace
}  // namespace kdswap
