// Writing a volume slab by slab in z order, so that a volume larger than memory can be written
// (`kdswap generate`): a headerless raw file (any extension but .nii, .nii.gz and HDF5's), NIfTI-1
// (.nii, .nii.gz) or HDF5 (.h5[:/dataset], dataset /volume when not named; chunks of 64³
// voxels, shuffled and deflated at level 4, so that ranks decompress only their own). The file is
// written under a temporary name beside it and renamed into place by finish(); a writer that goes
// without finish() removes it, so a failed write leaves nothing.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "src/volume.h"

namespace kdswap {
namespace detail {
class Hdf5Writer;
}

class VolumeWriter {
  public:
    // Stored values: v as is for float types, round(v·max) clamped for the unsigned types
    // (u8: 255, u16: 65535; v in [0, 1]); signed integer types are refused. Throws kdswap::Error.
    VolumeWriter(std::string path, const VolumeInfo& info);
    ~VolumeWriter();
    VolumeWriter(const VolumeWriter&) = delete;
    VolumeWriter& operator=(const VolumeWriter&) = delete;

    // The next slices: `slab` covers whole x-y planes, from the first z not yet written.
    void append(const VolumeRegion& slab);
    // After the last slice. Throws kdswap::Error when the data is incomplete or a write failed.
    void finish();

    // Bytes of voxel data the file holds when finished.
    long long voxelBytes() const;

  private:
    void write(const void* bytes, std::size_t count);
    std::string path_, temporary_;
    VolumeInfo info_;
    bool gzip_ = false;
    double scale_ = 1.0;
    int nextZ_ = 0;
    std::FILE* file_ = nullptr;
    void* gz_ = nullptr;  // gzFile
    std::unique_ptr<detail::Hdf5Writer> hdf5_;
};

}  // namespace kdswap
