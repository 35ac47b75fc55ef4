// HDF5 identifiers, errors and names (see hdf5_file.h and volume_io.h).
#include "src/io/hdf5_file.h"

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {

bool parseHdf5Name(const std::string& spec, Hdf5Name* name) {
    for (const char* extension : {".h5", ".hdf5", ".he5", ".H5", ".HDF5"}) {
        const std::string e = extension;
        std::string file, dataset;
        if (detail::endsWith(spec, e)) {
            file = spec;
        } else {
            const auto at = spec.find(e + ":");
            if (at == std::string::npos) continue;
            file = spec.substr(0, at + e.size());
            dataset = spec.substr(at + e.size() + 1);
            if (dataset.empty()) continue;
            if (dataset[0] != '/') dataset = "/" + dataset;
        }
        if (name) *name = {file, dataset};
        return true;
    }
    return false;
}

}  // namespace kdswap

namespace kdswap::detail {
namespace {

herr_t innermost(unsigned, const H5E_error2_t* e, void* data) {
    if (e && e->desc && *e->desc) *static_cast<std::string*>(data) = e->desc;
    return 0;
}

}  // namespace

void quietHdf5() {
    static const bool quiet = [] {
        H5open();
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        return true;
    }();
    (void)quiet;
    H5Eclear2(H5E_DEFAULT);
}

std::string hdf5Error() {
    std::string text;
    // Downward: from the API call to where it failed; the last message is the most specific.
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, innermost, &text);
    H5Eclear2(H5E_DEFAULT);
    return text;
}

std::string withHdf5Error(const std::string& what) {
    const std::string error = hdf5Error();
    return error.empty() ? what : fmt(what, ": ", error);
}

hid_t hdf5NativeType(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
            return H5T_NATIVE_UINT8;
        case ScalarType::I8:
            return H5T_NATIVE_INT8;
        case ScalarType::U16:
            return H5T_NATIVE_UINT16;
        case ScalarType::I16:
            return H5T_NATIVE_INT16;
        case ScalarType::U32:
            return H5T_NATIVE_UINT32;
        case ScalarType::I32:
            return H5T_NATIVE_INT32;
        case ScalarType::F32:
            return H5T_NATIVE_FLOAT;
        case ScalarType::F64:
            return H5T_NATIVE_DOUBLE;
    }
    return H5T_NATIVE_FLOAT;
}

bool selectSlab(hid_t fileSpace, int rank, int components, int step, int z0, int z1,
                const Box3i& box, H5Id* memory) {
    hsize_t start[5], count[5];
    const int t = rank - 3 - (components == 3 ? 1 : 0);  // 1: a time axis first
    if (components == 3) start[rank - 1] = 0, count[rank - 1] = 3;
    if (t) start[0] = static_cast<hsize_t>(step), count[0] = 1;
    start[t] = static_cast<hsize_t>(z0), count[t] = static_cast<hsize_t>(z1 - z0);
    start[t + 1] = static_cast<hsize_t>(box.lo.y);
    count[t + 1] = static_cast<hsize_t>(box.hi.y - box.lo.y);
    start[t + 2] = static_cast<hsize_t>(box.lo.x);
    count[t + 2] = static_cast<hsize_t>(box.hi.x - box.lo.x);
    *memory = H5Id(H5Screate_simple(rank, count, nullptr), H5Sclose);
    return fileSpace >= 0 && memory->valid() &&
           H5Sselect_hyperslab(fileSpace, H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0;
}

}  // namespace kdswap::detail
