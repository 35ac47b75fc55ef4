// What the HDF5 reader and writer share (internal): identifiers closed by their owner, the
// library's error stack turned into one line, and the memory type of each scalar type. HDF5 is
// Debian's openmpi build (libhdf5-openmpi-dev); its header includes mpi.h, but nothing here
// calls MPI: every rank opens the file on its own and reads its own hyperslab.
#pragma once

#include <hdf5.h>

#include <string>

#include "src/io/volume_io.h"

namespace kdswap::detail {

// An HDF5 identifier and the function that releases it; negative means "none".
class H5Id {
  public:
    H5Id() = default;
    H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    ~H5Id() { reset(); }
    H5Id(H5Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
    H5Id& operator=(H5Id&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = o.id_;
            close_ = o.close_;
            o.id_ = -1;
        }
        return *this;
    }
    H5Id(const H5Id&) = delete;
    H5Id& operator=(const H5Id&) = delete;
    hid_t get() const { return id_; }
    // Gives up ownership (for a close whose result matters).
    hid_t release() {
        const hid_t id = id_;
        id_ = -1;
        return id;
    }
    bool valid() const { return id_ >= 0; }
    void reset() {
        if (id_ >= 0 && close_) close_(id_);
        id_ = -1;
    }

  private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

// Turns off the library's printing of its error stack (once a process), so that a failure is
// our one line, and clears the stack.
void quietHdf5();
// The innermost message on the library's error stack ("" when empty), then clears the stack.
std::string hdf5Error();
// `what` followed by ": " and the library's message, when it has one.
std::string withHdf5Error(const std::string& what);

// The native memory type that holds `type`'s values in host byte order.
hid_t hdf5NativeType(ScalarType type);

// Selects in `fileSpace` (of a dataset of `rank` 3, (z, y, x), or 4, (t, z, y, x); with
// `components` 3, a vector field's, a trailing axis of 3 besides: rank 4 (z, y, x, 3) or 5) slices
// [z0, z1) of time step `step` over the rows and columns of `box` (its z range unused), and
// makes `memory` the matching dense space. False when the library refuses either.
bool selectSlab(hid_t fileSpace, int rank, int components, int step, int z0, int z1,
                const Box3i& box, H5Id* memory);

// Writes a dataset of whole slices (writeHdf5 and VolumeWriter): created with the placement
// attributes when opened, filled by write(), flushed and closed by close(), which throws when
// any of it failed. The dataset path's groups are created as needed.
class Hdf5Writer {
  public:
    // `file`: the path written (VolumeWriter's temporary name); `where`: the name for messages.
    Hdf5Writer(const std::string& file, const std::string& where, const VolumeInfo& info,
               const Hdf5WriteOptions& options);
    // Slices [z0, z1) of time step `step`, stored values in host byte order.
    void write(int step, int z0, int z1, const unsigned char* bytes);
    void close();

  private:
    std::string where_;
    VolumeInfo info_;
    int rank_ = 3;
    H5Id file_, dataset_;
};

}  // namespace kdswap::detail
