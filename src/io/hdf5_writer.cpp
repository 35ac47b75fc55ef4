// Writing HDF5 volumes (see hdf5_file.h, volume_io.h): tests' fixtures and `kdswap generate`.
#include <algorithm>
#include <cstdio>

#include "src/io/hdf5_file.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

hid_t storedType(ScalarType type, bool bigEndian) {
    switch (type) {
        case ScalarType::U8:
            return bigEndian ? H5T_STD_U8BE : H5T_STD_U8LE;
        case ScalarType::I8:
            return bigEndian ? H5T_STD_I8BE : H5T_STD_I8LE;
        case ScalarType::U16:
            return bigEndian ? H5T_STD_U16BE : H5T_STD_U16LE;
        case ScalarType::I16:
            return bigEndian ? H5T_STD_I16BE : H5T_STD_I16LE;
        case ScalarType::U32:
            return bigEndian ? H5T_STD_U32BE : H5T_STD_U32LE;
        case ScalarType::I32:
            return bigEndian ? H5T_STD_I32BE : H5T_STD_I32LE;
        case ScalarType::F32:
            return bigEndian ? H5T_IEEE_F32BE : H5T_IEEE_F32LE;
        case ScalarType::F64:
            return bigEndian ? H5T_IEEE_F64BE : H5T_IEEE_F64LE;
    }
    return H5T_IEEE_F32LE;
}

void writeNumbers(hid_t object, const char* name, const double* values, const std::string& where) {
    const hsize_t three = 3;
    H5Id space(H5Screate_simple(1, &three, nullptr), H5Sclose);
    H5Id a(H5Acreate2(object, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
    if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, values) < 0)
        throw Error(withHdf5Error(fmt(where, ": attribute '", name, "' does not write")));
}

}  // namespace

Hdf5Writer::Hdf5Writer(const std::string& file, const std::string& where, const VolumeInfo& info,
                       const Hdf5WriteOptions& options)
    : where_(where),
      info_(info),
      rank_((options.steps > 1 ? 4 : 3) + (info.components == 3 ? 1 : 0)) {
    quietHdf5();
    file_ = H5Id(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file_.valid()) throw Error(withHdf5Error(fmt(where, ": cannot write")));
    const glm::ivec3 d = info.dims;
    const int t = options.steps > 1 ? 1 : 0;
    hsize_t dims[5], chunk[5];
    // A vector field's components: a trailing axis of 3, whole in every chunk.
    if (info.components == 3) dims[rank_ - 1] = 3, chunk[rank_ - 1] = 3;
    if (t) dims[0] = static_cast<hsize_t>(options.steps), chunk[0] = 1;
    dims[t] = static_cast<hsize_t>(d.z), dims[t + 1] = static_cast<hsize_t>(d.y),
    dims[t + 2] = static_cast<hsize_t>(d.x);
    H5Id space(H5Screate_simple(rank_, dims, nullptr), H5Sclose);
    H5Id create(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (options.chunk != glm::ivec3(0)) {
        const glm::ivec3 c = glm::clamp(options.chunk, glm::ivec3(1), d);
        chunk[t] = static_cast<hsize_t>(c.z), chunk[t + 1] = static_cast<hsize_t>(c.y),
        chunk[t + 2] = static_cast<hsize_t>(c.x);
        H5Pset_chunk(create.get(), rank_, chunk);
        if (options.shuffle) H5Pset_shuffle(create.get());
        if (options.deflate > 0)
            H5Pset_deflate(create.get(), static_cast<unsigned>(options.deflate));
    }
    H5Id links(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(links.get(), 1);
    dataset_ = H5Id(
        H5Dcreate2(file_.get(), options.dataset.c_str(), storedType(info.type, options.bigEndian),
                   space.get(), links.get(), create.get(), H5P_DEFAULT),
        H5Dclose);
    if (!dataset_.valid()) throw Error(withHdf5Error(fmt(where, ": dataset does not create")));
    if (options.elementSizeUm) {
        const double um[3] = {info.spacing.z * 1e3, info.spacing.y * 1e3, info.spacing.x * 1e3};
        writeNumbers(dataset_.get(), "element_size_um", um, where);
    } else {
        const double spacing[3] = {info.spacing.x, info.spacing.y, info.spacing.z};
        const double origin[3] = {info.origin.x, info.origin.y, info.origin.z};
        writeNumbers(dataset_.get(), "spacing", spacing, where);
        writeNumbers(dataset_.get(), "origin", origin, where);
    }
}

void Hdf5Writer::write(int step, int z0, int z1, const unsigned char* bytes) {
    H5Id fileSpace(H5Dget_space(dataset_.get()), H5Sclose);
    H5Id memory;
    if (!selectSlab(fileSpace.get(), rank_, info_.components, step, z0, z1, info_.indexBox(),
                    &memory) ||
        H5Dwrite(dataset_.get(), hdf5NativeType(info_.type), memory.get(), fileSpace.get(),
                 H5P_DEFAULT, bytes) < 0)
        throw Error(withHdf5Error(fmt(where_, ": slices ", z0, " to ", z1 - 1, " do not write")));
}

void Hdf5Writer::close() {
    const bool ok = H5Dclose(dataset_.release()) >= 0;
    const bool flushed = H5Fclose(file_.release()) >= 0;
    if (!ok || !flushed) throw Error(withHdf5Error(fmt(where_, ": write failed")));
}

}  // namespace kdswap::detail

namespace kdswap {

void writeHdf5(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const Hdf5WriteOptions& options) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    const long long volume = info.voxelCount();
    KDSWAP_CHECK_EQ(data.components, info.components);
    KDSWAP_CHECK(static_cast<long long>(data.values.size()) ==
                 volume * info.components * std::max(options.steps, 1));
    Hdf5Writer writer(path, path, info, options);
    const std::vector<unsigned char> bytes =
        encodeValues(data.values, info.type, hostIsBigEndian());
    const std::size_t stepBytes = static_cast<std::size_t>(volume * info.voxelBytes());
    for (int s = 0; s < std::max(options.steps, 1); ++s)
        writer.write(s, 0, info.dims.z, bytes.data() + static_cast<std::size_t>(s) * stepBytes);
    writer.close();
}

}  // namespace kdswap
