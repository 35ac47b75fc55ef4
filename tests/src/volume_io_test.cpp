// Volume readers and writers: every format round-trips every scalar type exactly (full box
// and sub-box, anisotropic spacing, non-zero origin, both byte orders); NIfTI scaling,
// vox_offset and qform/sform origins; NRRD type spellings, skips and detached data; NaN/Inf;
// generators against their analytic functions; and one-line errors for corrupt input.
#include "src/io/volume_io.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

const ScalarType kTypes[] = {ScalarType::U8,  ScalarType::I8,  ScalarType::U16, ScalarType::I16,
                             ScalarType::U32, ScalarType::I32, ScalarType::F32, ScalarType::F64};

using test::expectError;
using test::slurp;
using test::spit;
using test::tmpPath;

void spitGzip(const std::string& path, const std::string& bytes) {
    gzFile gz = gzopen(path.c_str(), "wb");
    gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size()));
    gzclose(gz);
}

// Random values exactly representable in `type` and in float (integers below 2^24).
VolumeRegion randomVolume(glm::ivec3 dims, ScalarType type, unsigned seed) {
    std::mt19937 rng(seed);
    double lo = 0, hi = 0;
    switch (type) {
        case ScalarType::U8:
            lo = 0, hi = 255;
            break;
        case ScalarType::I8:
            lo = -128, hi = 127;
            break;
        case ScalarType::U16:
            lo = 0, hi = 65535;
            break;
        case ScalarType::I16:
            lo = -32768, hi = 32767;
            break;
        case ScalarType::U32:
            lo = 0, hi = 16777215;
            break;
        case ScalarType::I32:
            lo = -16777215, hi = 16777215;
            break;
        default:
            break;
    }
    VolumeRegion r;
    r.box = {glm::ivec3(0), dims};
    r.values.resize(static_cast<std::size_t>(r.box.voxelCount()));
    const bool isFloat = type == ScalarType::F32 || type == ScalarType::F64;
    std::uniform_real_distribution<double> real(-1e3, 1e3);
    std::uniform_int_distribution<long long> integer(static_cast<long long>(lo),
                                                     static_cast<long long>(hi));
    for (float& v : r.values)
        v = isFloat ? static_cast<float>(real(rng)) : static_cast<float>(integer(rng));
    if (!isFloat) {  // the extremes too
        r.values[0] = static_cast<float>(lo);
        r.values[1] = static_cast<float>(hi);
    }
    return r;
}

VolumeInfo makeInfo(glm::ivec3 dims, ScalarType type) {
    VolumeInfo info;
    info.dims = dims;
    info.type = type;
    info.spacing = {0.5, 1.25, 2.0};
    info.origin = {-3.0, 4.5, 10.25};
    return info;
}

void expectSameVoxels(VolumeSource& source, const VolumeRegion& data, const std::string& what) {
    const VolumeRegion all = source.read(data.box);
    ASSERT_EQ(all.values.size(), data.values.size()) << what;
    for (std::size_t i = 0; i < data.values.size(); ++i)
        ASSERT_EQ(all.values[i], data.values[i]) << what << " voxel " << i;
    const glm::ivec3 d = data.box.hi;
    const Box3i sub{{1, d.y > 2 ? 2 : 1, d.z > 2 ? 1 : 0}, {d.x - 1, d.y, d.z > 2 ? d.z - 1 : d.z}};
    const VolumeRegion part = source.read(sub);
    ASSERT_EQ(part.box, sub);
    for (int z = sub.lo.z; z < sub.hi.z; ++z)
        for (int y = sub.lo.y; y < sub.hi.y; ++y)
            for (int x = sub.lo.x; x < sub.hi.x; ++x)
                ASSERT_EQ(part.at({x, y, z}), data.at({x, y, z}))
                    << what << " sub-box voxel " << x << "," << y << "," << z;
}

TEST(VolumeIo, ScalarTypeNames) {
    for (ScalarType t : kTypes) EXPECT_EQ(parseScalarType(scalarTypeName(t), "--type"), t);
    EXPECT_EQ(scalarTypeSize(ScalarType::F64), 8u);
    EXPECT_EQ(scalarTypeSize(ScalarType::I16), 2u);
    EXPECT_THROW(parseScalarType("u64", "--type"), Error);
}

TEST(VolumeIo, EveryFormatRoundTripsEveryType) {
    const glm::ivec3 dims{7, 5, 4};
    struct Format {
        const char* suffix;
        int kind;  // 0 nifti, 1 nrrd, 2 raw, 3 legacy VTK binary, 4 legacy VTK ASCII
        NiftiWriteOptions nifti;
        NrrdWriteOptions nrrd;
        bool bigEndian;
    };
    std::vector<Format> formats;
    formats.push_back({".nii", 0, {}, {}, false});
    formats.push_back({".nii.gz", 0, {}, {}, false});
    NiftiWriteOptions v2;
    v2.version = 2;
    formats.push_back({"_v2.nii", 0, v2, {}, false});
    formats.push_back({"_v2.nii.gz", 0, v2, {}, false});
    NiftiWriteOptions be;
    be.bigEndian = true;
    formats.push_back({"_be.nii", 0, be, {}, true});
    NiftiWriteOptions v2be = v2;
    v2be.bigEndian = true;
    formats.push_back({"_v2be.nii", 0, v2be, {}, true});
    NrrdWriteOptions gz;
    gz.gzip = true;
    NrrdWriteOptions nbe;
    nbe.bigEndian = true;
    NrrdWriteOptions nbegz = nbe;
    nbegz.gzip = true;
    formats.push_back({".nrrd", 1, {}, {}, false});
    formats.push_back({"_gz.nrrd", 1, {}, gz, false});
    formats.push_back({"_be.nrrd", 1, {}, nbe, true});
    formats.push_back({"_begz.nrrd", 1, {}, nbegz, true});
    formats.push_back({".nhdr", 1, {}, {}, false});
    formats.push_back({"_gz.nhdr", 1, {}, gz, false});
    formats.push_back({".raw", 2, {}, {}, false});
    formats.push_back({"_be.raw", 2, {}, {}, true});
    formats.push_back({".vtk", 3, {}, {}, true});
    formats.push_back({"_ascii.vtk", 4, {}, {}, false});
    unsigned seed = 1;
    for (ScalarType type : kTypes) {
        for (const Format& f : formats) {
            const VolumeInfo info = makeInfo(dims, type);
            const VolumeRegion data = randomVolume(dims, type, seed++);
            const std::string path =
                tmpPath(std::string("roundtrip_") + scalarTypeName(type) + f.suffix);
            RawLayout layout;
            layout.dims = dims;
            layout.type = type;
            layout.spacing = info.spacing;
            layout.bigEndian = f.bigEndian;
            layout.skipBytes = 17;
            if (f.kind == 0) writeNifti(path, info, data, f.nifti);
            if (f.kind == 1) writeNrrd(path, info, data, f.nrrd);
            if (f.kind == 2) writeRaw(path, layout, data);
            if (f.kind >= 3) writeVtk(path, info, data, f.kind == 4);
            auto source = openVolume(path, f.kind == 2 ? &layout : nullptr);
            const VolumeInfo& got = source->info();
            EXPECT_EQ(got.path, path);
            const char* format[] = {"nifti", "nrrd", "raw", "vtk", "vtk"};
            EXPECT_EQ(got.format, format[f.kind]);
            EXPECT_EQ(got.dims, dims) << path;
            EXPECT_EQ(got.type, type) << path;
            EXPECT_EQ(got.spacing, info.spacing) << path;  // exact in float too
            EXPECT_EQ(got.origin, f.kind == 2 ? glm::dvec3(0.0) : info.origin) << path;
            expectSameVoxels(*source, data, path);
        }
    }
}

TEST(VolumeIo, NiftiSlopeAndIntercept) {
    const glm::ivec3 dims{6, 4, 3};
    VolumeRegion raw = randomVolume(dims, ScalarType::I16, 7);
    for (bool v2 : {false, true}) {
        NiftiWriteOptions options;
        options.version = v2 ? 2 : 1;
        options.sclSlope = 2.5;
        options.sclInter = -7.0;
        VolumeRegion data = raw;  // data = slope·raw + inter, exact in float
        for (float& v : data.values) v = static_cast<float>(2.5 * v - 7.0);
        const std::string path = tmpPath(v2 ? "scaled_v2.nii" : "scaled.nii");
        writeNifti(path, makeInfo(dims, ScalarType::I16), data, options);
        auto source = openVolume(path, nullptr);
        expectSameVoxels(*source, data, path);
        // The stored integers really are the unscaled ones.
        const std::string bytes = slurp(path);
        const int offset = v2 ? 544 : 352;
        std::int16_t first;
        std::memcpy(&first, bytes.data() + offset, 2);
        EXPECT_EQ(first, static_cast<std::int16_t>(raw.values[0]));
    }
    // scl_slope 0 means no scaling, whatever scl_inter says.
    NiftiWriteOptions unscaled;
    unscaled.sclInter = 100.0;
    const std::string path = tmpPath("unscaled.nii");
    writeNifti(path, makeInfo(dims, ScalarType::I16), raw, unscaled);
    auto source = openVolume(path, nullptr);
    expectSameVoxels(*source, raw, path);
}

TEST(VolumeIo, NiftiVoxOffsetAndSformOrigin) {
    const glm::ivec3 dims{5, 6, 7};
    const VolumeRegion data = randomVolume(dims, ScalarType::U16, 9);
    for (int version : {1, 2}) {
        for (bool gz : {false, true}) {
            NiftiWriteOptions options;
            options.version = version;
            options.voxOffset = 1952;  // as in HarvardOxford-cort-maxprob-thr0-1mm.nii.gz
            options.useSform = true;
            const std::string path = tmpPath(fmt("offset_v", version, gz ? ".nii.gz" : ".nii"));
            writeNifti(path, makeInfo(dims, ScalarType::U16), data, options);
            auto source = openVolume(path, nullptr);
            EXPECT_EQ(source->info().origin, makeInfo(dims, ScalarType::U16).origin) << path;
            expectSameVoxels(*source, data, path);
        }
    }
}

// A rotated, mirrored grid: tilted about x, then 30° about z with x flipped (det < 0).
VolumeInfo rotatedInfo(glm::ivec3 dims, ScalarType type) {
    VolumeInfo info = makeInfo(dims, type);
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    const double ct = std::cos(0.2), st = std::sin(0.2);
    info.direction =
        glm::dmat3(glm::dvec3(-c, -s, 0.0), glm::dvec3(-s, c, 0.0), glm::dvec3(0.0, 0.0, 1.0)) *
        glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, ct, st), glm::dvec3(0, -st, ct));
    return info;
}

void expectSamePlacement(const VolumeInfo& got, const VolumeInfo& want, double tolerance,
                         const std::string& what) {
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 corner(c & 1 ? want.dims.x - 1 : 0, c & 2 ? want.dims.y - 1 : 0,
                                c & 4 ? want.dims.z - 1 : 0);
        const glm::dvec3 d = got.worldFromIndex(corner) - want.worldFromIndex(corner);
        EXPECT_LT(glm::length(d), tolerance) << what << " corner " << c;
    }
}

// The placement survives every writer: the NIfTI sform (any affine) and qform (quaternion and
// qfac, through libnifti2), NRRD space directions; float headers round to ~1e-6 of a voxel.
TEST(VolumeIo, RotatedAndMirroredGridsRoundTrip) {
    const glm::ivec3 dims{5, 6, 7};
    const VolumeRegion data = randomVolume(dims, ScalarType::I16, 3);
    const VolumeInfo want = rotatedInfo(dims, ScalarType::I16);
    for (int version : {1, 2})
        for (bool sform : {false, true}) {
            NiftiWriteOptions options;
            options.version = version;
            options.useSform = sform;
            const std::string path =
                tmpPath(fmt("rotated_v", version, sform ? "_sform" : "_qform", ".nii"));
            writeNifti(path, want, data, options);
            auto source = openVolume(path, nullptr);
            expectSamePlacement(source->info(), want, version == 1 ? 1e-4 : 1e-9, path);
            EXPECT_FALSE(source->info().axisAligned()) << path;
            expectSameVoxels(*source, data, path);
        }
    const std::string nrrd = tmpPath("rotated.nrrd");
    writeNrrd(nrrd, want, data, false);
    expectSamePlacement(openVolume(nrrd, nullptr)->info(), want, 1e-9, nrrd);
}

// An axis-aligned qform stays axis-aligned (no rounding into a tiny rotation), and the sform
// wins over the qform when both are set, as NIfTI says (jhu189: qform identity, sform mirrored).
TEST(VolumeIo, NiftiSformWinsAndAxisAlignedStaysExact) {
    const glm::ivec3 dims{4, 5, 6};
    const VolumeRegion data = randomVolume(dims, ScalarType::U8, 5);
    const std::string path = tmpPath("aligned.nii");
    writeNifti(path, makeInfo(dims, ScalarType::U8), data);
    const VolumeInfo got = openVolume(path, nullptr)->info();
    EXPECT_TRUE(got.axisAligned());
    EXPECT_EQ(got.origin, makeInfo(dims, ScalarType::U8).origin);
    EXPECT_EQ(got.spacing, makeInfo(dims, ScalarType::U8).spacing);
    // Both codes set: patch sform_code to 2 beside the qform the writer set.
    std::string bytes = slurp(path);
    const std::int16_t two = 2;
    std::memcpy(&bytes[254], &two, 2);
    const float srow[3][4] = {{-2, 0, 0, 7}, {0, 1, 0, 8}, {0, 0, 3, 9}};
    std::memcpy(&bytes[280], srow, sizeof srow);
    const std::string both = tmpPath("both.nii");
    spit(both, bytes);
    const VolumeInfo b = openVolume(both, nullptr)->info();
    EXPECT_EQ(b.origin, glm::dvec3(7, 8, 9));
    EXPECT_EQ(b.spacing, glm::dvec3(2, 1, 3));
    EXPECT_EQ(b.direction[0], glm::dvec3(-1, 0, 0));
}

// NRRD's LPS space (ITK, Slicer) comes into NIfTI's RAS world: x and y negated.
TEST(VolumeIo, NrrdLpsSpaceBecomesRas) {
    const std::string path = tmpPath("lps.nrrd");
    spit(path,
         "NRRD0004\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\nsizes: 2 2 2\n"
         "space directions: (1,0,0) (0,2,0) (0,0,3)\nspace origin: (10,20,30)\nencoding: raw\n\n" +
             std::string(8, '\x01'));
    const VolumeInfo info = openVolume(path, nullptr)->info();
    EXPECT_EQ(info.origin, glm::dvec3(-10, -20, 30));
    EXPECT_EQ(info.worldFromIndex({1, 1, 1}), glm::dvec3(-11, -22, 33));
}

// A singular placement is one line naming the file and the matrix.
TEST(VolumeIo, SingularPlacementFailsWithOneLine) {
    const std::string path = tmpPath("singular.nrrd");
    spit(path,
         "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
         "space directions: (1,0,0) (2,0,0) (0,0,3)\nencoding: raw\n\n" +
             std::string(8, '\x01'));
    try {
        openVolume(path, nullptr);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("singular index-to-world matrix"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    VolumeInfo info;
    EXPECT_THROW(applyTransform(info, glm::dmat4(0.0), "transform"), Error);
}

TEST(VolumeIo, BigEndianBytesByHand) {
    // u16 0x0102 stored big-endian is 258; little-endian it would be 513.
    const std::string bytes("\x01\x02\x00\x05", 4);
    spit(tmpPath("be.u16"), bytes);
    RawLayout layout;
    layout.dims = {2, 1, 1};
    layout.type = ScalarType::U16;
    layout.bigEndian = true;
    auto raw = openVolume(tmpPath("be.u16"), &layout);
    const VolumeRegion r = raw->read(raw->info().indexBox());
    EXPECT_EQ(r.values[0], 258.0f);
    EXPECT_EQ(r.values[1], 5.0f);
    spit(tmpPath("be_hand.nrrd"),
         "NRRD0004\ntype: unsigned short\ndimension: 3\nsizes: 2 1 1\n"
         "endian: big\nencoding: raw\n\n" +
             bytes);
    auto nrrd = openVolume(tmpPath("be_hand.nrrd"), nullptr);
    EXPECT_EQ(nrrd->read(nrrd->info().indexBox()).values, r.values);
}

TEST(VolumeIo, NrrdTypeSpellings) {
    const std::vector<std::pair<std::string, ScalarType>> spellings = {
        {"signed char", ScalarType::I8},
        {"int8", ScalarType::I8},
        {"int8_t", ScalarType::I8},
        {"uchar", ScalarType::U8},
        {"unsigned char", ScalarType::U8},
        {"uint8", ScalarType::U8},
        {"uint8_t", ScalarType::U8},
        {"short", ScalarType::I16},
        {"short int", ScalarType::I16},
        {"signed short", ScalarType::I16},
        {"signed short int", ScalarType::I16},
        {"int16", ScalarType::I16},
        {"int16_t", ScalarType::I16},
        {"ushort", ScalarType::U16},
        {"unsigned short", ScalarType::U16},
        {"unsigned short int", ScalarType::U16},
        {"uint16", ScalarType::U16},
        {"uint16_t", ScalarType::U16},
        {"int", ScalarType::I32},
        {"signed int", ScalarType::I32},
        {"int32", ScalarType::I32},
        {"int32_t", ScalarType::I32},
        {"uint", ScalarType::U32},
        {"unsigned int", ScalarType::U32},
        {"uint32", ScalarType::U32},
        {"uint32_t", ScalarType::U32},
        {"float", ScalarType::F32},
        {"double", ScalarType::F64}};
    const glm::ivec3 dims{3, 4, 2};
    for (const auto& [name, type] : spellings) {
        const VolumeRegion data = randomVolume(dims, type, 3);
        NrrdWriteOptions options;
        options.typeName = name;
        options.spaceDirections = false;
        const std::string path = tmpPath("spelling.nrrd");
        VolumeInfo info = makeInfo(dims, type);
        writeNrrd(path, info, data, options);
        auto source = openVolume(path, nullptr);
        EXPECT_EQ(source->info().type, type) << name;
        EXPECT_EQ(source->info().spacing, info.spacing) << name;
        EXPECT_EQ(source->info().origin, glm::dvec3(0.0)) << name;
        expectSameVoxels(*source, data, name);
    }
}

TEST(VolumeIo, NrrdSkipsAndDetachedData) {
    const glm::ivec3 dims{4, 3, 3};
    const VolumeRegion data = randomVolume(dims, ScalarType::I16, 11);
    RawLayout layout;
    layout.dims = dims;
    layout.type = ScalarType::I16;
    writeRaw(tmpPath("skips.raw"), layout, data);
    const std::string voxels = slurp(tmpPath("skips.raw"));
    const std::string common =
        "type: short\ndimension: 3\nsizes: 4 3 3\nendian: little\n"
        "space directions: (0.5,0,0) (0,-1.25,0) (0,0,2)\n"
        "space origin: (1,2,3)\n# a comment\nkey:=value\n";
    // Detached, two text lines then 5 junk bytes before the data.
    spit(tmpPath("skips_data.bin"), "line one\nline two\nJUNK!" + voxels);
    spit(tmpPath("skips.nhdr"), "NRRD0005\n" + common +
                                    "encoding: raw\nline skip: 2\nbyte skip: 5\n"
                                    "data file: skips_data.bin\n");
    // Attached with byte skip -1: the data are the last bytes of the file.
    spit(tmpPath("skips_end.nrrd"),
         "NRRD0004\n" + common + "encoding: raw\nbyte skip: -1\n\nsome padding" + voxels);
    // Gzip with a byte skip inside the decompressed stream.
    spitGzip(tmpPath("skips_gz.raw.gz"), "0123456" + voxels);
    spit(tmpPath("skips_gz.nhdr"),
         "NRRD0004\n" + common + "encoding: gz\nbyte skip: 7\ndata file: skips_gz.raw.gz\n");
    for (const char* name : {"skips.nhdr", "skips_end.nrrd", "skips_gz.nhdr"}) {
        auto source = openVolume(tmpPath(name), nullptr);
        EXPECT_EQ(source->info().spacing, glm::dvec3(0.5, 1.25, 2.0)) << name;
        EXPECT_EQ(source->info().origin, glm::dvec3(1.0, 2.0, 3.0)) << name;
        expectSameVoxels(*source, data, name);
    }
}

TEST(VolumeIo, NonFiniteVoxelsReadAsNaN) {
    const glm::ivec3 dims{4, 4, 4};
    VolumeRegion data = randomVolume(dims, ScalarType::F32, 5);
    const float inf = std::numeric_limits<float>::infinity();
    data.values[3] = std::numeric_limits<float>::quiet_NaN();
    data.values[10] = inf;
    data.values[20] = -inf;
    float lo = inf, hi = -inf;
    for (std::size_t i = 0; i < data.values.size(); ++i)
        if (std::isfinite(data.values[i]))
            lo = std::min(lo, data.values[i]), hi = std::max(hi, data.values[i]);
    for (const char* name : {"nonfinite.nii", "nonfinite.nrrd"}) {
        const std::string path = tmpPath(name);
        if (std::string(name).find(".nii") != std::string::npos)
            writeNifti(path, makeInfo(dims, ScalarType::F32), data);
        else
            writeNrrd(path, makeInfo(dims, ScalarType::F32), data, false);
        auto source = openVolume(path, nullptr);
        const VolumeRegion r = source->read(source->info().indexBox());
        for (std::size_t i = 0; i < r.values.size(); ++i) {
            if (std::isfinite(data.values[i]))
                EXPECT_EQ(r.values[i], data.values[i]);
            else
                EXPECT_TRUE(std::isnan(r.values[i])) << name << " voxel " << i;
        }
        const ValueRange range = valueRange(r);
        EXPECT_EQ(range.nonFinite, 3);
        EXPECT_EQ(range.min, lo);
        EXPECT_EQ(range.max, hi);
    }
}

TEST(VolumeIo, Generators) {
    // ρ(0,0,0) = (1 + α·2)/(2(1+α)) = 0.6; ρ(0,0,1) = (0 + α·2)/(2(1+α)) = 0.2.
    EXPECT_NEAR(marschnerLobb({0, 0, 0}), 0.6, 1e-12);
    EXPECT_NEAR(marschnerLobb({0, 0, 1}), 0.2, 1e-12);
    auto ml = openVolume("marschner-lobb", nullptr);
    const VolumeInfo& info = ml->info();
    EXPECT_EQ(info.dims, glm::ivec3(41));
    EXPECT_EQ(info.format, "generator");
    EXPECT_EQ(info.path, "marschner-lobb:41");
    EXPECT_EQ(info.origin, glm::dvec3(-1.0));
    EXPECT_DOUBLE_EQ(info.spacing.x, 2.0 / 40.0);
    EXPECT_NEAR(info.worldBox().hi.x, 1.0, 1e-12);
    const Box3i sub{{3, 5, 7}, {9, 8, 12}};
    const VolumeRegion r = ml->read(sub);
    for (int z = sub.lo.z; z < sub.hi.z; ++z)
        for (int y = sub.lo.y; y < sub.hi.y; ++y)
            for (int x = sub.lo.x; x < sub.hi.x; ++x)
                EXPECT_EQ(r.at({x, y, z}),
                          static_cast<float>(marschnerLobb(info.worldFromIndex({x, y, z}))));
    auto sphere = openVolume("sphere:33", nullptr);
    EXPECT_EQ(sphere->info().dims, glm::ivec3(33));
    EXPECT_EQ(openVolume("sphere", nullptr)->info().dims, glm::ivec3(128));
    EXPECT_EQ(sphere->read({{16, 16, 16}, {17, 17, 17}}).values[0], 1.0f);        // the centre
    EXPECT_EQ(sphere->read({{0, 0, 0}, {1, 1, 1}}).values[0], 0.0f);              // a corner
    EXPECT_FLOAT_EQ(sphere->read({{24, 16, 16}, {25, 17, 17}}).values[0], 0.5f);  // r = 1/2
    for (const char* bad : {"sphere:0", "sphere:1", "sphere:abc", "sphere:", "sphere:12x",
                            "marschner-lobb:100000", "marschner-lobb:-3"}) {
        try {
            openVolume(bad, nullptr);
            ADD_FAILURE() << bad << ": expected an error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
}

// Patches `count` bytes at `offset` of a copy of `from`.
std::string patched(const std::string& from, std::size_t offset, const std::string& bytes) {
    std::string s = from;
    s.replace(offset, bytes.size(), bytes);
    return s;
}

template <typename T>
std::string le(T v) {
    return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}

TEST(VolumeIo, CorruptFilesFailWithOneLine) {
    const glm::ivec3 dims{6, 5, 4};
    const VolumeRegion data = randomVolume(dims, ScalarType::I16, 13);
    const VolumeInfo info = makeInfo(dims, ScalarType::I16);
    writeNifti(tmpPath("good.nii"), info, data);
    writeNrrd(tmpPath("good.nrrd"), info, data, false);
    const std::string nii = slurp(tmpPath("good.nii"));
    const std::string nrrd = slurp(tmpPath("good.nrrd"));
    const std::size_t nrrdHeader = nrrd.size() - data.values.size() * 2;

    expectError(tmpPath("missing.nii"), "cannot open");
    expectError(tmpPath("missing.nrrd"), "cannot open");
    spit(tmpPath("whatever.dat"), "xx");
    expectError(tmpPath("whatever.dat"), "unknown volume format");

    spit(tmpPath("truncated.nii"), nii.substr(0, nii.size() - 3));
    expectError(tmpPath("truncated.nii"), "truncated");
    spit(tmpPath("short_header.nii"), nii.substr(0, 200));
    expectError(tmpPath("short_header.nii"), "truncated NIfTI-1 header");
    spitGzip(tmpPath("truncated.nii.gz"), nii.substr(0, nii.size() - 3));
    expectError(tmpPath("truncated.nii.gz"), "truncated");
    spitGzip(tmpPath("long.nii.gz"), nii + "extra");
    expectError(tmpPath("long.nii.gz"), "disagree");
    spit(tmpPath("plain.nii.gz"), nii);
    expectError(tmpPath("plain.nii.gz"), "gzip");
    spit(tmpPath("magic.nii"), patched(nii, 344, std::string("n+3\0", 4)));
    expectError(tmpPath("magic.nii"), "magic");
    spit(tmpPath("pair.nii"), patched(nii, 344, std::string("ni1\0", 4)));
    expectError(tmpPath("pair.nii"), "magic 'ni1'");
    spit(tmpPath("sizeof.nii"), patched(nii, 0, le<std::int32_t>(100)));
    expectError(tmpPath("sizeof.nii"), "sizeof_hdr 100");
    spit(tmpPath("datatype.nii"), patched(nii, 70, le<std::int16_t>(128)));  // RGB24
    expectError(tmpPath("datatype.nii"), "datatype 128");
    spit(tmpPath("bitpix.nii"), patched(nii, 72, le<std::int16_t>(32)));
    expectError(tmpPath("bitpix.nii"), "bitpix 32 disagrees");
    spit(tmpPath("zerodim.nii"), patched(nii, 42, le<std::int16_t>(0)));
    expectError(tmpPath("zerodim.nii"), "expected every axis in [1, 65536]");
    spit(tmpPath("negdim.nii"), patched(nii, 44, le<std::int16_t>(-5)));
    expectError(tmpPath("negdim.nii"), "expected every axis");
    // A 4D series that claims a second step its file does not hold; a fifth dimension.
    spit(tmpPath("4d.nii"),
         patched(patched(nii, 40, le<std::int16_t>(4)), 48, le<std::int16_t>(2)));
    expectError(tmpPath("4d.nii"), "truncated");
    spit(tmpPath("5d.nii"),
         patched(patched(nii, 40, le<std::int16_t>(5)), 50, le<std::int16_t>(2)));
    expectError(tmpPath("5d.nii"), "dim[5] 2");
    spit(tmpPath("2d.nii"), patched(nii, 40, le<std::int16_t>(2)));
    expectError(tmpPath("2d.nii"), "dim[0] 2");
    spit(tmpPath("voxoffset.nii"), patched(nii, 108, le<float>(100.0f)));
    expectError(tmpPath("voxoffset.nii"), "vox_offset 100");
    spit(tmpPath("pixdim.nii"), patched(nii, 80, le<float>(0.0f)));
    expectError(tmpPath("pixdim.nii"), "pixdim[1]");

    auto nrrdWith = [&](const std::string& from, const std::string& to) {
        std::string header = nrrd.substr(0, nrrdHeader);
        const std::size_t at = header.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return header.replace(at, from.size(), to) + nrrd.substr(nrrdHeader);
    };
    spit(tmpPath("truncated.nrrd"), nrrd.substr(0, nrrd.size() - 1));
    expectError(tmpPath("truncated.nrrd"), "truncated");
    spit(tmpPath("magic.nrrd"), "NRRX0004" + nrrd.substr(8));
    expectError(tmpPath("magic.nrrd"), "bad NRRD magic");
    spit(tmpPath("type.nrrd"), nrrdWith("type: int16", "type: complex"));
    expectError(tmpPath("type.nrrd"), "'complex'");
    spit(tmpPath("sizes.nrrd"), nrrdWith("sizes: 6 5 4", "sizes: 6 5"));
    expectError(tmpPath("sizes.nrrd"), "disagreeing with dimension 3");
    spit(tmpPath("zero.nrrd"), nrrdWith("sizes: 6 5 4", "sizes: 6 0 4"));
    expectError(tmpPath("zero.nrrd"), "expected every axis");
    spit(tmpPath("absurd.nrrd"), nrrdWith("sizes: 6 5 4", "sizes: 60000 60000 60000"));
    expectError(tmpPath("absurd.nrrd"), "2^40");
    spit(tmpPath("dim4.nrrd"), nrrdWith("dimension: 3", "dimension: 4"));
    expectError(tmpPath("dim4.nrrd"), "dimension");
    spit(tmpPath("encoding.nrrd"), nrrdWith("encoding: raw", "encoding: bzip2"));
    expectError(tmpPath("encoding.nrrd"), "'bzip2' is not supported");
    spit(tmpPath("field.nrrd"), nrrdWith("encoding: raw", "encoding: raw\nfrobnicate: 3"));
    expectError(tmpPath("field.nrrd"), "unknown NRRD field");
    spit(tmpPath("endian.nrrd"), nrrdWith("endian: little\n", ""));
    expectError(tmpPath("endian.nrrd"), "missing NRRD field 'endian'");
    spit(tmpPath("nodata.nhdr"), nrrd.substr(0, nrrdHeader - 1) + "data file: nowhere.raw\n");
    expectError(tmpPath("nodata.nhdr"), "nowhere.raw: cannot open");
    spit(tmpPath("direction.nrrd"),
         nrrdWith("space directions: (0.5,0,0)", "space directions: (0.5,0)"));
    expectError(tmpPath("direction.nrrd"), "expected a vector");
    NrrdWriteOptions gz;
    gz.gzip = true;
    writeNrrd(tmpPath("good_gz.nrrd"), info, data, gz);
    const std::string gzNrrd = slurp(tmpPath("good_gz.nrrd"));
    spit(tmpPath("truncated_gz.nrrd"), gzNrrd.substr(0, gzNrrd.size() - 20));
    expectError(tmpPath("truncated_gz.nrrd"), "truncated");

    RawLayout layout;
    layout.dims = dims;
    layout.type = ScalarType::I16;
    writeRaw(tmpPath("good.raw"), layout, data);
    const std::string raw = slurp(tmpPath("good.raw"));
    spit(tmpPath("short.raw"), raw.substr(0, raw.size() - 2));
    expectError(tmpPath("short.raw"), "truncated", &layout);
    spit(tmpPath("long.raw"), raw + "xx");
    expectError(tmpPath("long.raw"), "expected exactly", &layout);
    RawLayout zero = layout;
    zero.dims.y = 0;
    expectError(tmpPath("good.raw"), "expected every axis", &zero);
}

// Legacy VTK headers as VTK and ParaView write them (the 5.1 header, the sized type names, no
// LOOKUP_TABLE line, blank lines, CRLF) read; what kdswap cannot render is one line naming the
// file and the line.
TEST(VolumeIo, LegacyVtkVariantsAndCorruptFiles) {
    const std::string bytes = std::string("\x00\x01\x00\x02\x00\x03\x00\x04", 8);  // 4 be u16
    const auto header = [](const std::string& encoding, const std::string& body) {
        return "# vtk DataFile Version 5.1\r\nvtk output\r\n" + encoding +
               "\r\n\r\nDATASET STRUCTURED_POINTS\r\n" + body;
    };
    const std::string dims = "DIMENSIONS 2 2 1\nSPACING 1 2 3\nORIGIN 4 5 6\nPOINT_DATA 4\n";
    spit(tmpPath("v51.vtk"), header("BINARY", dims + "SCALARS s vtktypeuint16\n") + bytes);
    auto source = openVolume(tmpPath("v51.vtk"), nullptr);
    EXPECT_EQ(source->info().type, ScalarType::U16);
    EXPECT_EQ(source->info().spacing, glm::dvec3(1, 2, 3));
    EXPECT_EQ(source->info().origin, glm::dvec3(4, 5, 6));
    const VolumeRegion all = source->read(source->info().indexBox());
    EXPECT_EQ(all.values, (std::vector<float>{1, 2, 3, 4}));
    spit(tmpPath("ascii_nolut.vtk"),
         header("ASCII", dims + "SCALARS s float 1\n1.5 -2\n\n 3e2\t4\n"));
    source = openVolume(tmpPath("ascii_nolut.vtk"), nullptr);
    EXPECT_EQ(source->read(source->info().indexBox()).values,
              (std::vector<float>{1.5f, -2.0f, 300.0f, 4.0f}));
    EXPECT_EQ(source->read({{1, 1, 0}, {2, 2, 1}}).values, (std::vector<float>{4.0f}));

    const std::string scalars = "SCALARS s unsigned_short\nLOOKUP_TABLE default\n";
    struct Bad {
        const char* name;
        std::string text;
        const char* what;
    };
    for (const Bad& b : std::vector<Bad>{
             {"magic.vtk", "# vtk file\n", "bad legacy VTK magic"},
             {"encoding.vtk", "# vtk DataFile Version 3.0\nt\nHEX\n", "expected ASCII or BINARY"},
             {"polydata.vtk",
              header("BINARY", "")
                  .replace(header("BINARY", "").find("STRUCTURED_POINTS"), 17, "POLYDATA"),
              "DATASET POLYDATA: expected STRUCTURED_POINTS"},
             {"nodims.vtk", header("BINARY", "SPACING 1 1 1\nPOINT_DATA 4\n" + scalars),
              "no DIMENSIONS before POINT_DATA"},
             {"halfdim.vtk", header("BINARY", "DIMENSIONS 2 2.5 1\n"), "expected three integers"},
             {"zerodim.vtk", header("BINARY", "DIMENSIONS 2 0 1\n"), "expected every axis in"},
             {"spacing.vtk", header("BINARY", "DIMENSIONS 2 2 1\nSPACING 1 -1 1\n"),
              "expected positive values"},
             {"keyword.vtk", header("BINARY", "DIMENSIONS 2 2 1\nEXTENT 0 1\n"),
              "EXTENT: unknown keyword"},
             {"count.vtk", header("BINARY", "DIMENSIONS 2 2 1\nPOINT_DATA 5\n" + scalars),
              "POINT_DATA 5: expected the 4 points of DIMENSIONS"},
             {"celldata.vtk", header("BINARY", "DIMENSIONS 2 2 1\nCELL_DATA 1\n"),
              "CELL_DATA: expected POINT_DATA"},
             {"vectors.vtk", header("BINARY", dims + "VECTORS v float\n"),
              "truncated: file has 150 bytes, expected at least 198"},
             {"tensors.vtk", header("BINARY", dims + "TENSORS t float\n"),
              "TENSORS: expected SCALARS or VECTORS"},
             {"components.vtk", header("BINARY", dims + "SCALARS s float 3\n"),
              "SCALARS with 3 components: expected 1"},
             {"type.vtk", header("BINARY", dims + "SCALARS s bit\n"), "SCALARS type 'bit'"},
             {"truncated.vtk", header("BINARY", dims + scalars) + bytes.substr(0, 5), "truncated"},
             {"noscalars.vtk", header("BINARY", dims), "truncated: expected SCALARS"},
             {"ascii_short.vtk", header("ASCII", dims + scalars + "1 2 3\n"),
              "truncated: expected 4 ASCII values, found 3"},
             {"ascii_word.vtk", header("ASCII", dims + scalars + "1 2 x 4\n"),
              "value 2 'x' is not a number"},
         }) {
        SCOPED_TRACE(b.name);
        spit(tmpPath(b.name), b.text);
        expectError(tmpPath(b.name), b.what);
    }
}

// mricron-data is one of kdswap's dependencies (scripts/setup.sh installs it): missing, this
// fails rather than skips.
TEST(VolumeIo, MricronColin27) {
    const std::string path = "/usr/share/mricron/templates/ch2.nii.gz";
    ASSERT_TRUE(std::ifstream(path))
        << path << " is missing: scripts/setup.sh installs mricron-data";
    auto source = openVolume(path, nullptr);
    const VolumeInfo& info = source->info();
    // ch2: 181×217×181 uint8 (datatype 2), 1 mm voxels, qform_code 0 and sform_code 4 with the
    // translation (−90, −125, −71).
    EXPECT_EQ(info.dims, glm::ivec3(181, 217, 181));
    EXPECT_EQ(info.type, ScalarType::U8);
    EXPECT_EQ(info.spacing, glm::dvec3(1.0));
    EXPECT_EQ(info.origin, glm::dvec3(-90.0, -125.0, -71.0));
    const VolumeRegion centre = source->read({{80, 100, 80}, {100, 120, 100}});
    const ValueRange range = valueRange(centre);
    EXPECT_EQ(range.nonFinite, 0);
    EXPECT_GE(range.min, 0.0f);
    EXPECT_LE(range.max, 255.0f);
    EXPECT_GT(range.max, 0.0f);  // the middle of the head is not empty
    std::printf("ch2.nii.gz: %dx%dx%d %s, centre values [%g, %g]\n", info.dims.x, info.dims.y,
                info.dims.z, scalarTypeName(info.type), range.min, range.max);
}

}  // namespace
}  // namespace kdswap
