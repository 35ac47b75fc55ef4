// Internals shared by the volume readers and writers (not part of the public interface): the
// byte decoding of every scalar type, the checks every header goes through, and the one
// source class behind NIfTI, NRRD and raw files, which reads a region row by row with pread
// from uncompressed files and from a decoded-once buffer for gzip-compressed ones.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/io/volume_io.h"
#include "src/parse.h"

namespace kdswap::detail {

bool hostIsBigEndian();
void swapBytes(unsigned char* bytes, std::size_t count, std::size_t elementSize);

// Converts `count` stored values to floats in data units: v = slope·raw + inter when slope is
// non-zero and finite (NIfTI scl_*), otherwise v = raw; non-finite results become NaN.
void decodeValues(const unsigned char* bytes, std::size_t count, ScalarType type, bool bigEndian,
                  double slope, double inter, float* out);
// The inverse for writers: raw = (v − inter)/slope when slope ≠ 0, rounded to nearest and
// clamped to the range of integer types (NaN stores as 0 there).
std::vector<unsigned char> encodeValues(const std::vector<float>& values, ScalarType type,
                                        bool bigEndian, double slope = 0.0, double inter = 0.0);

// Throws unless every axis is in [1, 65536] and the total is at most 2^40 voxels.
void checkDims(const std::string& path, const std::string& field, long long x, long long y,
               long long z);
// Throws when `region` is not inside the index box of `info`.
void checkRegion(const VolumeInfo& info, const Box3i& region);

// Reads `box` of time step `step` slice by slice, for sources whose bytes come in spans:
// for each z, `bytes(first, dst, count)` fills dst with the stored bytes [first, first + count)
// (offsets from the first voxel of the file's data) that run from voxel (lo.x, lo.y, z) to the
// end of row hi.y − 1, the bytes between the rows included; the box's voxels are decoded.
VolumeRegion readBySlices(const VolumeInfo& info, const Box3i& box, int step, bool bigEndian,
                          double slope, double inter,
                          const std::function<void(long long, unsigned char*, long long)>& bytes);

// Size in bytes of a regular file; throws naming `path` when it is missing or not readable.
long long fileSize(const std::string& path);
// The whole content of a file (headers, small text files).
std::string readPrefix(const std::string& path, std::size_t maxBytes);

// Where and how the voxels of a file are stored.
struct StoredLayout {
    std::string dataPath;  // file holding the voxels
    long long offset = 0;  // byte offset of the data (compressed: of the gzip stream)
    bool gzip = false;
    long long skipAfterDecode = 0;  // bytes dropped from the decoded stream (NRRD byte skip)
    bool bigEndian = false;
    double slope = 0.0;  // NIfTI scl_slope; 0 means no scaling
    double inter = 0.0;
    bool exactSize = false;  // uncompressed: the file must end exactly at the data end
};

// Checks the file size against the layout (uncompressed) and returns a source.
std::unique_ptr<VolumeSource> makeStoredSource(const VolumeInfo& info, const StoredLayout& layout);

std::unique_ptr<VolumeSource> openNifti(const std::string& path);
std::unique_ptr<VolumeSource> openNrrd(const std::string& path);
std::unique_ptr<VolumeSource> openVtk(const std::string& path);
std::unique_ptr<VolumeSource> openVti(const std::string& path);
std::unique_ptr<VolumeSource> openTiff(const std::string& path);
// Opens the file's metadata in a child process first (runIsolated), unless isolation is off:
// libhdf5 trusts a file's metadata and can crash on a corrupt one (docs/RELIABILITY.md), which
// then becomes one line instead of a signal. The HDF5 fuzz target turns it off, to see those
// crashes itself and to run at its speed.
std::unique_ptr<VolumeSource> openHdf5(const std::string& spec);
void setHdf5Isolation(bool on);
// A .tif/.tiff name, or a folder (a stack of single-page TIFFs).
bool isTiffPath(const std::string& path);
std::unique_ptr<VolumeSource> openRaw(const std::string& path, const RawLayout& layout);
// Null when `spec` is not a generator name (scalar or vector, src/flow/vector_fields.h); throws
// on a malformed generator spec.
std::unique_ptr<VolumeSource> openGenerator(const std::string& spec);
// Whether `spec` is `name` or `name:N`; then *n is N (or `defaultN`). Throws kdswap::Error on
// a malformed or too small N.
bool generatorSize(const std::string& spec, const std::string& name, long long defaultN,
                   long long* n);

// The header readers' text: a suffix, the whitespace-separated words of a line, and `name`'s
// type in a format's table of type names (false when the table has none).
bool endsWith(const std::string& s, const std::string& suffix);
std::vector<std::string> headerWords(const std::string& s);
bool typeOfName(const std::map<std::string, ScalarType>& names, const std::string& name,
                ScalarType* type);

// Deflate's largest expansion: a 258-byte match coded in about 2 bits (lz4's is 255:1).
constexpr long long kDeflateMaxRatio = 1032;

// Byte offset of voxel (x, y, z) of time step `step` in a file's voxel data (x fastest).
long long storedOffset(const VolumeInfo& info, int step, int x, int y, int z);

// A NIfTI-1/2 header for `info` up to the voxel offset (the bytes before the voxel data).
std::vector<unsigned char> niftiHeader(const VolumeInfo& info, const NiftiWriteOptions& options);

}  // namespace kdswap::detail
