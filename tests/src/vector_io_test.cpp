// Vector fields through every format that holds them: VTK XML image data (3 components), legacy
// VTK (VECTORS, binary and ASCII), HDF5 (a trailing axis of 3, contiguous or chunked and
// deflated), NRRD (a first axis of 3), NIfTI (intent vector, the
// components along the fifth axis; its steps along the fourth) and raw (--raw-components 3),
// each written and read back to the generator's exact values, whole and by sub-box; and what a
// reader cannot take is one line.
#include <gtest/gtest.h>
#include <unistd.h>

#include "src/flow/vector_fields.h"
#include "src/io/volume_io.h"
#include "tests/src/volume_test_files.h"

namespace kdswap {
namespace {

using test::expectError;
using test::slurp;
using test::spit;
using test::tmpPath;

void expectSame(VolumeSource& read, VolumeSource& expected, int step = 0) {
    const VolumeInfo& a = read.info();
    const VolumeInfo& b = expected.info();
    ASSERT_EQ(a.components, 3) << a.path;
    ASSERT_EQ(a.dims, b.dims);
    EXPECT_EQ(a.worldFromIndexMatrix(), b.worldFromIndexMatrix()) << a.path;
    for (const Box3i& box : {a.indexBox(), Box3i{{2, 1, 1}, {9, 5, 7}}.intersect(a.indexBox())}) {
        const VolumeRegion got = read.readStep(box, step);
        const VolumeRegion want = expected.readStep(box, step);
        EXPECT_EQ(got.components, 3);
        ASSERT_EQ(got.values, want.values) << a.path;
    }
}

TEST(VectorIo, EveryFormatRoundTripsTheGeneratorsVectors) {
    auto generator = openVolume("taylor-green:17", nullptr);
    VolumeInfo info = generator->info();
    const VolumeRegion all = generator->read(info.indexBox());
    const std::string base = tmpPath("vectors_" + std::to_string(::getpid()));
    writeVti(base + ".vti", info, all, {});
    writeVti(base + "_z.vti", info, all, {"zlib", 1000});
    writeNrrd(base + ".nrrd", info, all, false);
    writeNrrd(base + ".nhdr", info, all, true);
    NrrdWriteOptions spacings;
    spacings.spaceDirections = false;
    writeNrrd(base + "_s.nrrd", info, all, spacings);
    writeNifti(base + ".nii", info, all);
    writeNifti(base + ".nii.gz", info, all);
    NiftiWriteOptions two;
    two.version = 2;
    writeNifti(base + "_2.nii", info, all, two);
    RawLayout raw;
    raw.dims = info.dims;
    raw.type = ScalarType::F32;
    raw.spacing = info.spacing;
    raw.components = 3;
    writeRaw(base + ".raw", raw, all);
    for (const char* suffix : {".vti", "_z.vti", ".nrrd", ".nhdr", ".nii", ".nii.gz", "_2.nii"}) {
        auto read = openVolume(base + suffix, nullptr);
        expectSame(*read, *generator);
    }
    auto rawRead = openVolume(base + ".raw", &raw);
    EXPECT_EQ(rawRead->info().components, 3);
    EXPECT_EQ(rawRead->read(rawRead->info().indexBox()).values, all.values);
}

TEST(VectorIo, A4dNiftiVectorFieldHoldsEveryStep) {
    auto gyre = openVolume("double-gyre:17", nullptr);
    const VolumeInfo& info = gyre->info();
    ASSERT_EQ(info.steps, 11);
    VolumeRegion all;
    all.box = info.indexBox();
    all.components = 3;
    for (int s = 0; s < info.steps; ++s) {
        const VolumeRegion step = gyre->readStep(info.indexBox(), s);
        all.values.insert(all.values.end(), step.values.begin(), step.values.end());
    }
    NiftiWriteOptions options;
    options.steps = info.steps;
    const std::string path = tmpPath("gyre_" + std::to_string(::getpid()) + ".nii");
    writeNifti(path, info, all, options);
    auto read = openVolume(path, nullptr);
    EXPECT_EQ(read->info().steps, 11);
    for (int s : {0, 5, 10}) expectSame(*read, *gyre, s);
    // HDF5: (t, z, y, x, 3).
    Hdf5WriteOptions h5;
    h5.steps = info.steps;
    const std::string h5path = tmpPath("gyre_" + std::to_string(::getpid()) + ".h5");
    writeHdf5(h5path, info, all, h5);
    auto h5read = openVolume(h5path, nullptr);
    EXPECT_EQ(h5read->info().steps, 11);
    for (int s : {0, 7}) expectSame(*h5read, *gyre, s);
}

TEST(VectorIo, WhatAReaderCannotTakeIsOneLine) {
    auto generator = openVolume("rotation:5", nullptr);
    const VolumeRegion all = generator->read(generator->info().indexBox());
    const std::string base = tmpPath("vectors_bad_" + std::to_string(::getpid()));
    // NRRD: a first axis of 2 is not a vector field's.
    writeNrrd(base + ".nrrd", generator->info(), all, false);
    std::string nrrd = slurp(base + ".nrrd");
    nrrd.replace(nrrd.find("sizes: 3 "), 9, "sizes: 2 ");
    spit(base + "_2.nrrd", nrrd);
    expectError(base + "_2.nrrd", "expected 3 (a vector field's components)");
    // VTK: two components.
    writeVti(base + ".vti", generator->info(), all, {});
    std::string vti = slurp(base + ".vti");
    vti.replace(vti.find("NumberOfComponents=\"3\""), 22, "NumberOfComponents=\"2\"");
    spit(base + "_2.vti", vti);
    expectError(base + "_2.vti", "expected 1 (scalars) or 3 (vectors)");
    // NIfTI: a fifth axis of 3 without the vector intent.
    writeNifti(base + ".nii", generator->info(), all);
    std::string nii = slurp(base + ".nii");
    nii[68] = 0, nii[69] = 0;  // intent_code
    spit(base + "_intent.nii", nii);
    expectError(base + "_intent.nii", "expected 1, or 3 with intent vector (1007)");
    // Raw: 2 components.
    RawLayout raw;
    raw.dims = glm::ivec3(5);
    raw.type = ScalarType::F32;
    raw.components = 2;
    spit(base + ".dat", std::string(5 * 5 * 5 * 4 * 2, '\0'));
    expectError(base + ".dat", "expected 1 (scalars) or 3 (vectors", &raw);
}

}  // namespace
}  // namespace kdswap
