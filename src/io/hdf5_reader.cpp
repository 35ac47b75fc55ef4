// HDF5 volumes ("file.h5:/group/dataset", or "file.h5" when it holds one volume-shaped dataset)
// through Debian's libhdf5. A dataset of rank 3 is (z, y, x), x fastest, as C-order arrays from
// h5py, MATLAB's h5write of a permuted array and Fiji write it; rank 4 is (t, z, y, x), a time
// step each; a trailing axis of 3, (z, y, x, 3) or (t, z, y, x, 3), is a vector field's. Integers
// of 8, 16 or 32 bits and IEEE floats of 32 or 64, in either byte order, contiguous or chunked with
// any filter the library has (deflate, shuffle, szip, ...). Placement from the dataset's attributes
// when present: "spacing" and "origin", 3 numbers each in x, y, z order, or "element_size_um", 3
// numbers in z, y, x order in micrometres (Fiji's and ilastik's convention; read as millimetres, as
// the TIFF reader reads resolution units).
//
// A region is read as hyperslabs of whole slabs of z: each rank opens the file itself and asks
// the library for its own box only, so of a chunked, compressed dataset each rank decompresses
// only the chunks its box touches (every chunk once: a slab spans a chunk's z range).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "src/io/hdf5_file.h"
#include "src/io/volume_io_detail.h"
#include "src/isolated.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

// A decompressed chunk is one buffer: more than this from a header is refused before it is made.
constexpr long long kMaxChunkBytes = 256LL << 20;
// The stored bytes a slab holds while it converts: of an uncompressed dataset, and at most of a
// chunked one (a chunk's depth of the region's slices).
constexpr long long kSlabBytes = 8LL << 20;
constexpr long long kChunkSlabBytes = 64LL << 20;

ScalarType scalarTypeOf(hid_t type, const std::string& where) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    if (cls == H5T_INTEGER) {
        const bool isSigned = H5Tget_sign(type) == H5T_SGN_2;
        if (size == 1) return isSigned ? ScalarType::I8 : ScalarType::U8;
        if (size == 2) return isSigned ? ScalarType::I16 : ScalarType::U16;
        if (size == 4) return isSigned ? ScalarType::I32 : ScalarType::U32;
        throw Error(fmt(where, ": ", 8 * size, "-bit integers: expected 8, 16 or 32 bits"));
    }
    if (cls == H5T_FLOAT) {
        if (size == 4 && H5Tget_precision(type) == 32) return ScalarType::F32;
        if (size == 8 && H5Tget_precision(type) == 64) return ScalarType::F64;
        throw Error(fmt(where, ": ", 8 * size, "-bit floats: expected 32 or 64 bits"));
    }
    const char* name = cls == H5T_COMPOUND ? "a compound type"
                       : cls == H5T_STRING ? "strings"
                       : cls == H5T_ENUM   ? "an enumeration"
                       : cls == H5T_ARRAY  ? "an array type"
                                           : "a non-numeric type";
    throw Error(fmt(where, ": ", name, ": expected integers or floats"));
}

constexpr int kMaxLinks = 10000;

struct Candidates {
    std::vector<std::string> volumes;  // datasets of rank 3 to 5
    int visited = 0;                   // links seen; the walk stops after kMaxLinks
};

herr_t collect(hid_t group, const char* name, const H5L_info_t* info, void* data) {
    auto* c = static_cast<Candidates*>(data);
    if (++c->visited > kMaxLinks) return 1;  // a file of more links is not listed further
    if (info->type != H5L_TYPE_HARD) return 0;
    H5Id object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
    if (!object.valid() || H5Iget_type(object.get()) != H5I_DATASET) return 0;
    H5Id space(H5Dget_space(object.get()), H5Sclose);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank >= 3 && rank <= 5) c->volumes.push_back(fmt("/", name));
    return 0;
}

std::string listed(const std::vector<std::string>& names) {
    std::string s;
    for (std::size_t i = 0; i < names.size() && i < 8; ++i) s += (i ? ", " : "") + names[i];
    if (names.size() > 8) s += fmt(", ... (", names.size(), " in all)");
    return s;
}

// The dataset to read: the one named, or the only volume-shaped one.
std::string chooseDataset(hid_t file, const Hdf5Name& name) {
    Candidates c;
    H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect, &c);
    hdf5Error();
    const std::string volumes = c.volumes.empty() ? "none of rank 3 to 5" : listed(c.volumes);
    if (name.dataset.empty()) {
        if (c.volumes.size() == 1) return c.volumes[0];
        throw Error(fmt(name.file, ": ", c.volumes.empty() ? "no" : "more than one",
                        " 3D or 4D dataset: name one as ", name.file,
                        ":/group/dataset (datasets: ", volumes, ")"));
    }
    // H5Lexists fails on a missing parent: walk the path one link at a time.
    for (std::size_t at = 1; at <= name.dataset.size(); ++at) {
        if (at < name.dataset.size() && name.dataset[at] != '/') continue;
        const std::string prefix = name.dataset.substr(0, at);
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
            hdf5Error();
            throw Error(fmt(name.file, ":", name.dataset, ": no such dataset (", prefix,
                            " does not exist; datasets: ", volumes, ")"));
        }
    }
    return name.dataset;
}

// Reads an attribute of `count` numbers into `values`; false when the object has none.
bool numbers(hid_t object, const char* attribute, std::size_t count, double* values,
             const std::string& where) {
    if (H5Aexists(object, attribute) <= 0) {
        hdf5Error();
        return false;
    }
    const std::string what = fmt(where, ": attribute '", attribute, "'");
    H5Id a(H5Aopen(object, attribute, H5P_DEFAULT), H5Aclose);
    if (!a.valid()) throw Error(withHdf5Error(fmt(what, " does not open")));
    H5Id type(H5Aget_type(a.get()), H5Tclose);
    const H5T_class_t cls = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    H5Id space(H5Aget_space(a.get()), H5Sclose);
    const hssize_t n = space.valid() ? H5Sget_simple_extent_npoints(space.get()) : -1;
    if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || n != static_cast<hssize_t>(count))
        throw Error(
            fmt(what, ": ", n,
                (cls == H5T_INTEGER || cls == H5T_FLOAT) ? " numbers" : " values of another type",
                ": expected ", count, " numbers"));
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, values) < 0)
        throw Error(withHdf5Error(fmt(what, " does not read")));
    for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(values[i])) throw Error(fmt(what, ": expected finite numbers"));
    return true;
}

class Hdf5Source final : public VolumeSource {
  public:
    Hdf5Source(VolumeInfo info, std::string where, H5Id file, H5Id dataset, int rank,
               int chunkDepth, long long chunkBytes)
        : info_(std::move(info)),
          where_(std::move(where)),
          file_(std::move(file)),
          dataset_(std::move(dataset)),
          rank_(rank),
          chunkDepth_(chunkDepth),
          chunkBytes_(chunkBytes) {}
    const VolumeInfo& info() const override { return info_; }
    long long bufferBytes() const override {
        // The slab, one decoded chunk and the library's chunk cache.
        const long long slice =
            static_cast<long long>(info_.dims.x) * info_.dims.y * info_.voxelBytes();
        return std::min<long long>(slice * slabDepth(slice), std::max(slice, kChunkSlabBytes)) +
               chunkBytes_ + (1LL << 20);
    }
    VolumeRegion read(const Box3i& box) override { return readStep(box, 0); }

    VolumeRegion readStep(const Box3i& box, int step) override {
        checkRegion(info_, box);
        KDSWAP_CHECK(step >= 0 && step < info_.steps);
        const glm::ivec3 e = box.extent();
        const int c = info_.components;
        const std::size_t size = static_cast<std::size_t>(info_.voxelBytes());
        VolumeRegion region;
        region.box = box;
        region.components = c;
        region.values.resize(static_cast<std::size_t>(box.voxelCount() * c));
        const int depth =
            slabDepth(static_cast<long long>(e.x) * e.y * static_cast<long long>(size));
        std::vector<unsigned char> bytes(static_cast<std::size_t>(std::min(depth, e.z)) * e.x *
                                         e.y * size);
        H5Id fileSpace(H5Dget_space(dataset_.get()), H5Sclose);
        for (int z0 = box.lo.z; z0 < box.hi.z;) {
            // Slabs end on multiples of the depth, so that a chunk is not split between two.
            const int z1 = std::min(box.hi.z, (z0 / depth + 1) * depth);
            H5Id memory;
            if (!selectSlab(fileSpace.get(), rank_, c, step, z0, z1, box, &memory) ||
                H5Dread(dataset_.get(), hdf5NativeType(info_.type), memory.get(), fileSpace.get(),
                        H5P_DEFAULT, bytes.data()) < 0)
                throw Error(withHdf5Error(fmt(where_, ": slices ", z0, " to ", z1 - 1,
                                              info_.steps > 1 ? fmt(" of step ", step) : "",
                                              " do not read")));
            const std::size_t n = static_cast<std::size_t>(z1 - z0) * e.x * e.y * c;
            decodeValues(
                bytes.data(), n, info_.type, hostIsBigEndian(), 0.0, 0.0,
                region.values.data() + static_cast<std::size_t>(z0 - box.lo.z) * e.x * e.y * c);
            z0 = z1;
        }
        return region;
    }

  private:
    // Slices a slab holds, for slices of `sliceBytes`: a chunk's depth (so that each chunk is
    // decoded once) while that stays within kChunkSlabBytes, otherwise a part of it (the chunk
    // cache keeps what it can); uncompressed, kSlabBytes of slices.
    int slabDepth(long long sliceBytes) const {
        const long long cap = chunkDepth_ > 0 ? kChunkSlabBytes : kSlabBytes;
        const int fit = static_cast<int>(std::clamp<long long>(cap / sliceBytes, 1, 65536));
        return chunkDepth_ > 0 ? std::min(chunkDepth_, fit) : fit;
    }
    VolumeInfo info_;
    std::string where_;
    H5Id file_, dataset_;
    int rank_ = 3;
    int chunkDepth_ = 0;
    long long chunkBytes_ = 0;
};

std::atomic<bool> isolated{true};

// A corrupt file's metadata can crash libhdf5, or loop in it, for as long as it likes; a real
// one's reads in well under a second.
constexpr double kMetadataSeconds = 60;

std::unique_ptr<VolumeSource> openInProcess(const std::string& spec) {
    Hdf5Name name;
    KDSWAP_CHECK(parseHdf5Name(spec, &name));
    const long long size = fileSize(name.file);  // missing or unreadable: one line
    quietHdf5();
    H5Id file(H5Fopen(name.file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) {
        // Which failure: no signature at all, or a damaged HDF5 file (the library's reason).
        const std::string reason = hdf5Error();
        if (H5Fis_hdf5(name.file.c_str()) <= 0) {
            hdf5Error();
            throw Error(fmt(name.file, ": not an HDF5 file (no HDF5 signature)"));
        }
        throw Error(
            fmt(name.file, ": not a readable HDF5 file", reason.empty() ? "" : ": " + reason));
    }
    const std::string path = chooseDataset(file.get(), name);
    const std::string where = fmt(name.file, ":", path);
    H5Id dataset(H5Oopen(file.get(), path.c_str(), H5P_DEFAULT), H5Oclose);
    if (!dataset.valid()) throw Error(withHdf5Error(fmt(where, " does not open")));
    if (H5Iget_type(dataset.get()) != H5I_DATASET)
        throw Error(fmt(where, ": a group, not a dataset"));

    VolumeInfo info;
    info.path = spec;
    info.format = "hdf5";
    H5Id type(H5Dget_type(dataset.get()), H5Tclose);
    if (!type.valid()) throw Error(withHdf5Error(fmt(where, ": no type")));
    info.type = scalarTypeOf(type.get(), where);
    H5Id space(H5Dget_space(dataset.get()), H5Sclose);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank < 3 || rank > 5)
        throw Error(fmt(where, ": rank ", rank,
                        ": expected 3 (z, y, x) or 4 (t, z, y, x) dimensions, or a vector "
                        "field's (z, y, x, 3) or (t, z, y, x, 3)"));
    hsize_t dims[5] = {0, 0, 0, 0, 0};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    // A trailing axis of 3 at rank 4 or 5 holds a vector field's components (so a rank-4 series
    // only 3 voxels wide reads as vectors).
    if (rank == 5 && dims[4] != 3)
        throw Error(fmt(where, ": rank 5 with a last dimension of ", dims[4],
                        ": expected (t, z, y, x, 3), a vector field's series"));
    info.components = rank >= 4 && dims[rank - 1] == 3 ? 3 : 1;
    const int t = rank - 3 - (info.components == 3 ? 1 : 0);
    for (int i = 0; i < rank; ++i)
        if (dims[i] > 65536)
            throw Error(fmt(where, ": dimension ", i, " is ", dims[i], ": expected 1 to 65536"));
    checkDims(where, "dims", static_cast<long long>(dims[t + 2]),
              static_cast<long long>(dims[t + 1]), static_cast<long long>(dims[t]));
    info.dims = {static_cast<int>(dims[t + 2]), static_cast<int>(dims[t + 1]),
                 static_cast<int>(dims[t])};
    if (t) {
        if (dims[0] < 1) throw Error(fmt(where, ": 0 time steps: expected at least 1"));
        info.steps = static_cast<int>(dims[0]);
    }

    // Layout: a chunk's depth in z sets the slabs; every filter must be one the library has.
    int chunkDepth = 0;
    long long chunkBytes = 0;
    H5Id create(H5Dget_create_plist(dataset.get()), H5Pclose);
    const H5D_layout_t layout = create.valid() ? H5Pget_layout(create.get()) : H5D_LAYOUT_ERROR;
    if (layout == H5D_VIRTUAL)
        throw Error(fmt(where,
                        ": a virtual dataset (its data in other datasets): expected "
                        "contiguous, chunked or compact storage"));
    if (layout == H5D_CHUNKED) {
        hsize_t chunk[5] = {1, 1, 1, 1, 1};
        if (H5Pget_chunk(create.get(), rank, chunk) != rank)
            throw Error(withHdf5Error(fmt(where, ": chunk sizes do not read")));
        chunkBytes = static_cast<long long>(scalarTypeSize(info.type));
        for (int i = 0; i < rank; ++i) {
            chunkBytes *= static_cast<long long>(std::min<hsize_t>(chunk[i], 1u << 20));
            if (chunkBytes > kMaxChunkBytes)
                throw Error(fmt(where, ": chunks of more than ", kMaxChunkBytes >> 20,
                                " MiB: expected smaller chunks (h5repack -l CHUNK=... rechunks)"));
        }
        chunkDepth = static_cast<int>(chunk[t]);
        const int filters = H5Pget_nfilters(create.get());
        for (int i = 0; i < filters; ++i) {
            unsigned flags = 0, config = 0;
            std::size_t values = 0;
            char filterName[64] = "";
            const H5Z_filter_t id =
                H5Pget_filter2(create.get(), static_cast<unsigned>(i), &flags, &values, nullptr,
                               sizeof filterName, filterName, &config);
            if (id < 0 || H5Zfilter_avail(id) <= 0) {
                hdf5Error();
                throw Error(fmt(where, ": compressed with filter ", id, " '", filterName,
                                "', which this HDF5 library does not have: expected deflate, "
                                "shuffle, szip, nbit, scaleoffset or fletcher32 (h5repack -f NONE "
                                "writes it uncompressed)"));
            }
        }
    }
    hdf5Error();
    // The bytes the dataset's storage claims (its chunks as stored, or the contiguous block)
    // must be in the file: a truncated or corrupt file is refused here, before the library
    // allocates what a chunk claims.
    const long long stored = static_cast<long long>(H5Dget_storage_size(dataset.get()));
    if (stored > size)
        throw Error(fmt(where, ": truncated or corrupt: its data claims ", stored,
                        " bytes, the file holds ", size));
    // Unchunked data is stored whole, or not at all: exactly the dataset's bytes. (libhdf5 1.10.8
    // reads past a buffer for a contiguous dataset with no storage: found by fuzz_hdf5.)
    const long long needed = info.voxelBytes() * info.steps * info.voxelCount();
    if (layout != H5D_CHUNKED && stored != needed)
        throw Error(fmt(where, ": truncated or corrupt: its ",
                        layout == H5D_COMPACT ? "compact" : "contiguous", " data holds ", stored,
                        " bytes, its ", info.steps > 1 ? fmt(info.steps, " steps of ") : "",
                        info.dims.x, "x", info.dims.y, "x", info.dims.z, " voxels need ", needed));

    double v[3];
    if (numbers(dataset.get(), "spacing", 3, v, where)) {
        info.spacing = {v[0], v[1], v[2]};
    } else if (numbers(dataset.get(), "element_size_um", 3, v, where)) {
        info.spacing = glm::dvec3(v[2], v[1], v[0]) * 1e-3;  // z, y, x in µm → x, y, z in mm
    }
    if (!(info.spacing.x > 0.0 && info.spacing.y > 0.0 && info.spacing.z > 0.0))
        throw Error(fmt(where, ": spacing ", info.spacing.x, " ", info.spacing.y, " ",
                        info.spacing.z, ": expected positive numbers"));
    if (numbers(dataset.get(), "origin", 3, v, where)) info.origin = {v[0], v[1], v[2]};
    return std::make_unique<Hdf5Source>(info, where, std::move(file), std::move(dataset), rank,
                                        chunkDepth, chunkBytes);
}

}  // namespace

void setHdf5Isolation(bool on) { isolated = on; }

std::unique_ptr<VolumeSource> openHdf5(const std::string& spec) {
    if (isolated) {
        // The whole open (superblock, links, object headers, attributes, the checks) first in
        // a child: where libhdf5 crashes or hangs on the file there, this process says so in
        // one line; where the child refused it, the same refusal is repeated here for its
        // message. The voxels are read in process only (docs/RELIABILITY.md).
        const IsolatedOutcome probe = runIsolated([&] { openInProcess(spec); }, kMetadataSeconds);
        if (probe.kind == IsolatedOutcome::Kind::Crashed)
            throw Error(fmt(spec, ": libhdf5 crashed reading the file's metadata (", probe.how,
                            "): the file is corrupt"));
        if (probe.kind == IsolatedOutcome::Kind::TimedOut)
            throw Error(fmt(spec, ": libhdf5 did not finish reading the file's metadata (",
                            probe.how, "): the file is corrupt"));
    }
    return openInProcess(spec);
}

}  // namespace kdswap::detail
