// HDF5 volumes through libhdf5, against files another writer made (tests/data/hdf5, h5py 3.7:
// make_fixtures.py; values v = x + 10y + 100z (+ 1000t), arrays shaped (z, y, x)): contiguous,
// chunked with gzip and shuffle (chunks overhanging every axis), big-endian with Fiji's
// element_size_um, a 4D time series, and fuzz_hdf5's findings); every voxel, sub-boxes that cut
// chunks, the placement; kdswap's writer round-trips every type and layout; names; and one-line
// errors for what is not a volume or not readable.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

using test::expectError;
using test::slurp;
using test::spit;
using test::tmpPath;

std::string fixture(const std::string& name) { return test::dataPath("hdf5/" + name); }

// Every file, dataset, dataspace, type, attribute and property list the reader and the writer
// open must be closed when they are done: the library's count of open identifiers (its files,
// and within them every object) is back to zero. A source that leaked one would keep the file
// open in every render rank for the session.
class Hdf5Reader : public ::testing::Test {
  protected:
    void TearDown() override {
        EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "open HDF5 objects remain";
    }
};

TEST_F(Hdf5Reader, NamesSplitIntoFileAndDataset) {
    Hdf5Name n;
    ASSERT_TRUE(parseHdf5Name("a/b.h5:/g/d", &n));
    EXPECT_EQ(n.file, "a/b.h5");
    EXPECT_EQ(n.dataset, "/g/d");
    ASSERT_TRUE(parseHdf5Name("b.hdf5:d", &n));
    EXPECT_EQ(n.file, "b.hdf5");
    EXPECT_EQ(n.dataset, "/d");
    ASSERT_TRUE(parseHdf5Name("/x/c.h5", &n));
    EXPECT_EQ(n.file, "/x/c.h5");
    EXPECT_EQ(n.dataset, "");
    EXPECT_FALSE(parseHdf5Name("c.h5x", nullptr));
    EXPECT_FALSE(parseHdf5Name("c.nii.gz", nullptr));
    EXPECT_FALSE(parseHdf5Name("sphere:32", nullptr));
    EXPECT_FALSE(parseHdf5Name("c.h5:", nullptr));
}

TEST_F(Hdf5Reader, FilesH5pyWroteReadEveryVoxel) {
    struct Case {
        const char* spec;
        ScalarType type;
        glm::ivec3 dims;
        double scale, offset;  // v = scale·(x + 10y + 100z) + offset
        glm::dvec3 spacing, origin;
    };
    for (const Case& c : {
             Case{"plain.h5", ScalarType::U16, {3, 4, 5}, 1.0, 0.0, {0.5, 0.75, 2.0}, {1, -2, 3}},
             Case{"chunked_gzip.h5", ScalarType::F32, {11, 10, 9}, 0.25, 0.0, {1, 1, 1}, {0, 0, 0}},
             Case{"chunked_gzip.h5:/group/sub/data",
                  ScalarType::F32,
                  {11, 10, 9},
                  0.25,
                  0.0,
                  {1, 1, 1},
                  {0, 0, 0}},
             // element_size_um (2, 0.5, 0.25) µm in z, y, x order: x, y, z in mm.
             Case{"fiji_bigendian.h5",
                  ScalarType::I16,
                  {8, 7, 6},
                  1.0,
                  -300.0,
                  {0.00025, 0.0005, 0.002},
                  {0, 0, 0}},
         }) {
        SCOPED_TRACE(c.spec);
        auto source = openVolume(fixture(c.spec), nullptr);
        const VolumeInfo& info = source->info();
        EXPECT_EQ(info.format, "hdf5");
        // The count the fixture checks sees an open source: its file and its dataset.
        EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 2);
        EXPECT_EQ(info.dims, c.dims);
        EXPECT_EQ(info.type, c.type);
        EXPECT_EQ(info.steps, 1);
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(info.spacing[a], c.spacing[a], 1e-9 * c.spacing[a]);
            EXPECT_EQ(info.origin[a], c.origin[a]);
        }
        // The centre of voxel (2, 1, 3) in world space: origin + index·spacing.
        const glm::dvec3 p = info.worldFromIndex({2, 1, 3});
        EXPECT_NEAR(p.x, c.origin.x + 2 * c.spacing.x, 1e-12);
        EXPECT_NEAR(p.z, c.origin.z + 3 * c.spacing.z, 1e-12);
        const auto expected = [&](int x, int y, int z) {
            return static_cast<float>(c.scale * (x + 10 * y + 100 * z) + c.offset);
        };
        const VolumeRegion all = source->read(info.indexBox());
        int wrong = 0;
        for (int z = 0; z < c.dims.z; ++z)
            for (int y = 0; y < c.dims.y; ++y)
                for (int x = 0; x < c.dims.x; ++x) wrong += all.at({x, y, z}) != expected(x, y, z);
        EXPECT_EQ(wrong, 0);
        test::expectSubBox(*source, {{1, 2, 1}, {3, 4, 4}}, expected);
        test::expectSubBox(*source, {{0, 1, 3}, c.dims}, expected);
    }
}

TEST_F(Hdf5Reader, AFourDimensionalDatasetIsATimeSeries) {
    auto source = openVolume(fixture("timeseries.h5"), nullptr);
    const VolumeInfo& info = source->info();
    EXPECT_EQ(info.dims, glm::ivec3(6, 5, 4));
    EXPECT_EQ(info.steps, 3);
    EXPECT_EQ(info.type, ScalarType::F64);
    for (int t : {2, 0, 1}) {
        SCOPED_TRACE(t);
        const Box3i box{{1, 0, 2}, {6, 4, 4}};
        const VolumeRegion r = source->readStep(box, t);
        int wrong = 0;
        for (int z = box.lo.z; z < box.hi.z; ++z)
            for (int y = box.lo.y; y < box.hi.y; ++y)
                for (int x = box.lo.x; x < box.hi.x; ++x)
                    wrong += r.at({x, y, z}) != static_cast<float>(x + 10 * y + 100 * z + 1000 * t);
        EXPECT_EQ(wrong, 0);
    }
}

TEST_F(Hdf5Reader, WriterRoundTripsEveryTypeAndLayout) {
    const glm::ivec3 dims{13, 7, 9};
    for (ScalarType type : {ScalarType::U8, ScalarType::I8, ScalarType::U16, ScalarType::I16,
                            ScalarType::U32, ScalarType::I32, ScalarType::F32, ScalarType::F64}) {
        struct Layout {
            const char* name;
            Hdf5WriteOptions options;
        };
        Hdf5WriteOptions chunked;
        chunked.dataset = "/deep/group/vol";
        chunked.chunk = {5, 4, 4};
        chunked.deflate = 5;
        chunked.shuffle = true;
        Hdf5WriteOptions bigEndian;
        bigEndian.bigEndian = true;
        bigEndian.elementSizeUm = true;
        Hdf5WriteOptions series = chunked;
        series.steps = 2;
        for (const Layout& l : {Layout{"contiguous", {}}, Layout{"chunked", chunked},
                                Layout{"bigendian", bigEndian}, Layout{"series", series}}) {
            SCOPED_TRACE(fmt(scalarTypeName(type), " ", l.name));
            VolumeInfo info;
            info.dims = dims;
            info.type = type;
            info.spacing = {0.5, 2.0, 1.25};
            info.origin = l.options.elementSizeUm ? glm::dvec3(0.0) : glm::dvec3(-1.0, 4.0, 0.5);
            const int steps = l.options.steps;
            VolumeRegion data;
            data.box = info.indexBox();
            const long long n = info.voxelCount();
            for (long long i = 0; i < n * steps; ++i)
                data.values.push_back(static_cast<float>(
                    (i * 37) % 113 -
                    (type == ScalarType::U8 || type == ScalarType::U16 || type == ScalarType::U32
                         ? 0
                         : 50)));
            const std::string path = tmpPath(fmt("rt_", l.name, "_", scalarTypeName(type), ".h5"));
            writeHdf5(path, info, data, l.options);
            const std::string spec =
                l.options.dataset == "/volume" ? path : fmt(path, ":", l.options.dataset);
            auto back = openVolume(spec, nullptr);
            EXPECT_EQ(back->info().dims, dims);
            EXPECT_EQ(back->info().type, type);
            EXPECT_EQ(back->info().steps, steps);
            for (int a = 0; a < 3; ++a) {
                EXPECT_NEAR(back->info().spacing[a], info.spacing[a], 1e-12);
                EXPECT_EQ(back->info().origin[a], info.origin[a]);
            }
            for (int t = 0; t < steps; ++t) {
                const VolumeRegion got = back->readStep(info.indexBox(), t);
                int wrong = 0;
                for (long long i = 0; i < n; ++i)
                    wrong += got.values[static_cast<std::size_t>(i)] !=
                             data.values[static_cast<std::size_t>(t * n + i)];
                EXPECT_EQ(wrong, 0) << "step " << t;
            }
        }
    }
}

TEST_F(Hdf5Reader, WhatIsNotAReadableVolumeIsOneLine) {
    const std::string several = fixture("several.h5");
    expectError(several, "more than one 3D or 4D dataset: name one as");
    expectError(several + ":/g", "a group, not a dataset");
    expectError(several + ":/nope/x", "no such dataset (/nope does not exist; datasets: /a,");
    expectError(several + ":/image", "rank 2: expected 3 (z, y, x) or 4 (t, z, y, x)");
    expectError(several + ":/bad_spacing", "attribute 'spacing': 2 numbers: expected 3 numbers");
    expectError(several + ":/negative_spacing", "spacing 1 -2 1: expected positive numbers");
    expectError(several + ":/int64", "64-bit integers: expected 8, 16 or 32 bits");
    expectError(several + ":/compound", "a compound type: expected integers or floats");
    expectError(several + ":/lzf",
                "compressed with filter 32000 'lzf', which this HDF5 library "
                "does not have");
    expectError(tmpPath("no_such_file.h5"), "cannot open");

    const std::string notHdf5 = tmpPath("not_hdf5.h5");
    spit(notHdf5, "this is text, not HDF5\n");
    expectError(notHdf5, "not an HDF5 file (no HDF5 signature)");

    const std::string gzip = slurp(fixture("chunked_gzip.h5"));
    const std::string truncated = tmpPath("truncated.h5");
    spit(truncated, gzip.substr(0, gzip.size() / 2));
    expectError(truncated, "not a readable HDF5 file: truncated file");
    // A chunk's deflate stream damaged (the last zlib header, 0x78 0x9c, and bytes after it):
    // the header opens, the read fails with one line.
    std::string damaged = gzip;
    const std::size_t zlib = damaged.rfind("\x78\x9c");
    ASSERT_NE(zlib, std::string::npos);
    for (std::size_t i = zlib + 2; i < zlib + 12 && i < damaged.size(); ++i) damaged[i] ^= 0x5a;
    const std::string corrupt = tmpPath("corrupt_chunk.h5");
    spit(corrupt, damaged);
    expectError(corrupt, "do not read");
    // fuzz_hdf5's first finding: a chunk index mutated to claim 4 GiB in a file of
    // 8 KiB reached the library, which allocated it before failing. Refused from the header now.
    expectError(fixture("chunk_claims_4gib.h5"),
                "truncated or corrupt: its data claims 4244637706 bytes, the file holds 8798");
}

// A contiguous dataset whose data was never written (late allocation: no storage at all), as
// libhdf5's own writer leaves it. Reading it made libhdf5 1.10.8 read past a buffer
// (H5VM_memcpyvv under H5D__contig_read; fuzz_hdf5 found it, its input is a regression seed):
// refused from the header, as is unchunked storage of any size but the dataset's.
TEST_F(Hdf5Reader, UnchunkedStorageMustHoldTheWholeDataset) {
    const std::string path = tmpPath("never_written.h5");
    {
        const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        const hsize_t dims[3] = {4, 5, 6};
        const hid_t space = H5Screate_simple(3, dims, nullptr);
        const hid_t create = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_layout(create, H5D_CONTIGUOUS);
        H5Pset_alloc_time(create, H5D_ALLOC_TIME_LATE);
        const hid_t set =
            H5Dcreate2(file, "/volume", H5T_NATIVE_UINT16, space, H5P_DEFAULT, create, H5P_DEFAULT);
        ASSERT_GE(set, 0);
        H5Dclose(set);
        H5Pclose(create);
        H5Sclose(space);
        H5Fclose(file);
    }
    expectError(path,
                "/volume: truncated or corrupt: its contiguous data holds 0 bytes, its "
                "6x5x4 voxels need 240");
}

// A file on which libhdf5 itself crashes (a null pointer followed while it lists the links;
// fuzz_hdf5 found it): the open runs in a child first, whose signal becomes one line here, and
// this process is left as it was (no HDF5 object open: the fixture's check).
TEST_F(Hdf5Reader, AFileThatCrashesTheLibraryIsOneLine) {
    const std::string crash = fixture("crashes_libhdf5.h5");
    expectError(crash, "crashes_libhdf5.h5: libhdf5 crashed reading the file's metadata (");
    expectError(crash + ":/volume", "libhdf5 crashed reading the file's metadata (");
    // A readable file still opens, every time (the child's open left nothing behind).
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(openVolume(fixture("plain.h5"), nullptr)->info().dims.x, 3);
}

}  // namespace
}  // namespace kdswap
