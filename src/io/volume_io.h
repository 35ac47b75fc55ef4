// Volume readers and generators behind one interface. A source reads its header when opened
// and then any voxel region on demand; uncompressed NIfTI/NRRD and raw files are read by byte
// ranges, so a render rank reads only its brick and ghosts. Compressed files are decoded as a
// stream up to the end of the requested region, keeping only its voxels.
//
// Every failure on user input (missing, unreadable, unknown format, truncated file, sizes
// that disagree, bad dims or type) throws kdswap::Error with one line naming the file and the
// field and what was expected.
#pragma once

#include <memory>
#include <string>

#include "src/volume.h"

namespace kdswap {

// The layout of a headerless raw file, as given on the command line.
struct RawLayout {
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::U8;
    glm::dvec3 spacing{1.0};
    bool bigEndian = false;
    long long skipBytes = 0;
    int components = 1;  // 3: a vector field, a voxel's x y z stored together
};

class VolumeSource {
  public:
    virtual ~VolumeSource() = default;
    virtual const VolumeInfo& info() const = 0;
    // Reads the voxels of `box`, which must lie inside info().indexBox().
    // Non-finite voxels (NaN/Inf) are returned as NaN; the caller decides what they mean.
    virtual VolumeRegion read(const Box3i& box) = 0;
    // The same of time step `step` (0 … info().steps − 1) of a file that holds several.
    virtual VolumeRegion readStep(const Box3i& box, int step);
    // Bytes the source holds beside the regions it returns while it reads: a compressed
    // file's decoder and one slice of decoded voxels; 0 for files read by byte ranges.
    virtual long long bufferBytes() const { return 0; }
    // Whether the voxels are one stream that must be decoded from its start (gzip): reading a
    // region then costs decoding everything before it, so that ranks are better served by one
    // reader (node/brick_read.h). False for files read by byte ranges or by blocks (VTK XML).
    virtual bool sequential() const { return false; }
};

// An HDF5 volume's name, "file.h5:/group/dataset" (.h5, .hdf5 or .he5) or "file.h5" alone (the
// file's one 3D or 4D dataset): false for other names.
struct Hdf5Name {
    std::string file;
    std::string dataset;  // "" when not named; otherwise starting with '/'
};
bool parseHdf5Name(const std::string& spec, Hdf5Name* name);

// Opens `spec`: a generator ("marschner-lobb[:N]", "sphere[:N]"), or a file chosen by
// extension: .nii/.nii.gz (NIfTI-1/2), .nrrd/.nhdr (NRRD), .vtk (legacy VTK structured points),
// .vti (VTK XML image data), .tif/.tiff or a folder of them (a TIFF stack), an HDF5 name;
// any other extension is raw and needs `raw` (throws if raw is null).
std::unique_ptr<VolumeSource> openVolume(const std::string& spec, const RawLayout* raw);

// Value range over the whole volume (finite values only) and the count of non-finite voxels.
struct ValueRange {
    float min = 0.0f;
    float max = 0.0f;
    long long nonFinite = 0;
};
ValueRange valueRange(const VolumeRegion& region);

// The analytic Marschner–Lobb function (f_M = 6, α = 0.25) at p ∈ [−1,1]³, in [0,1].
double marschnerLobb(glm::dvec3 p);
// The "sphere" generator at p ∈ [−1,1]³: 1 − |p| clamped to [0,1] (a cone of radius 1).
double sphereField(glm::dvec3 p);

// Writers used by tests and tools: NIfTI-1 (.nii or .nii.gz), NRRD (raw or gzip, detached
// when the path ends in .nhdr) and headerless raw.
void writeNifti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data);
void writeNrrd(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               bool gzip);
void writeRaw(const std::string& path, const RawLayout& layout, const VolumeRegion& data);
// VTK XML image data, appended raw with a UInt64 header: uncompressed, or in blocks of
// `blockBytes` compressed with "zlib" or "lz4" (little-endian hosts).
struct VtiWriteOptions {
    std::string compressor;  // "", "zlib" or "lz4"
    long long blockBytes = 32768;
};
void writeVti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
              const VtiWriteOptions& options);
// A multi-page TIFF, a page a slice (tests): libtiff's `compression` (COMPRESSION_NONE = 1,
// LZW = 5, ADOBE_DEFLATE = 8), strips of `rowsPerStrip` rows or square tiles of `tileSize`
// (a multiple of 16), spacing in the resolution tags and ImageJ's description.
struct TiffWriteOptions {
    int compression = 1;
    int rowsPerStrip = 3;
    int tileSize = 0;  // > 0: tiled
};
void writeTiff(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const TiffWriteOptions& options);
// HDF5: a dataset of (z, y, x), or (t, z, y, x) when `steps` > 1, with the placement as
// attributes ("spacing" and "origin" in x, y, z, or Fiji's "element_size_um" in z, y, x µm).
struct Hdf5WriteOptions {
    std::string dataset = "/volume";
    glm::ivec3 chunk{0};  // x, y, z voxels a chunk (clipped to the volume); 0: contiguous
    int deflate = 0;      // 1 to 9: gzip level of each chunk (needs chunks)
    bool shuffle = false;
    bool bigEndian = false;  // the stored byte order
    bool elementSizeUm = false;
    int steps = 1;  // data holds `steps` volumes one after another
};
void writeHdf5(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const Hdf5WriteOptions& options);
// Legacy VTK structured points, BINARY (big-endian) or ASCII; the volume must be axis-aligned.
void writeVtk(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
              bool ascii);

// Knobs the tests use to produce the header variants readers must handle.
struct NiftiWriteOptions {
    int version = 1;        // 1 (348-byte header) or 2 (540-byte header)
    double sclSlope = 0.0;  // stored = (value − sclInter)/sclSlope when sclSlope ≠ 0
    double sclInter = 0.0;
    long long voxOffset = 0;  // 0: the smallest valid (352 for NIfTI-1, 544 for NIfTI-2)
    bool bigEndian = false;   // header and data byte order
    bool useSform = false;    // origin in srow_*[3] (sform_code 1) instead of the qform
    int steps = 1;            // a 4D file: data holds `steps` volumes one after another
};
void writeNifti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
                const NiftiWriteOptions& options);

struct NrrdWriteOptions {
    bool gzip = false;
    bool bigEndian = false;
    bool spaceDirections = true;  // "space directions" + "space origin", else "spacings"
    std::string typeName;         // spelling of the type field; empty: the canonical one
};
void writeNrrd(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const NrrdWriteOptions& options);

}  // namespace kdswap
