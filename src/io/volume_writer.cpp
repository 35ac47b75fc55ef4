// The slab-by-slab volume writer (see volume_writer.h).
#include "src/io/volume_writer.h"

#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

#include "src/io/hdf5_file.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {

VolumeWriter::VolumeWriter(std::string path, const VolumeInfo& info)
    : path_(std::move(path)), info_(info) {
    using namespace detail;
    checkDims(path_, "dims", info.dims.x, info.dims.y, info.dims.z);
    switch (info.type) {
        case ScalarType::F32:
        case ScalarType::F64:
            break;
        case ScalarType::U8:
            scale_ = 255.0;
            break;
        case ScalarType::U16:
            scale_ = 65535.0;
            break;
        default:
            throw Error(
                fmt(path_, ": type ", scalarTypeName(info.type), ": expected f32, f64, u8 or u16"));
    }
    Hdf5Name hdf5;
    if (parseHdf5Name(path_, &hdf5)) {
        path_ = hdf5.file;
        temporary_ = fmt(path_, ".tmp.", getpid());
        Hdf5WriteOptions options;
        if (!hdf5.dataset.empty()) options.dataset = hdf5.dataset;
        options.chunk = glm::ivec3(64);
        options.shuffle = true;
        options.deflate = 4;
        hdf5_ = std::make_unique<Hdf5Writer>(temporary_, fmt(path_, ":", options.dataset), info,
                                             options);
        return;
    }
    const bool nifti = endsWith(path_, ".nii") || endsWith(path_, ".nii.gz");
    gzip_ = endsWith(path_, ".gz");
    if (gzip_ && !nifti)
        throw Error(fmt(path_, ": expected .nii, .nii.gz or a raw file name (not .gz)"));
    temporary_ = fmt(path_, ".tmp.", getpid());
    if (gzip_) {
        gz_ = ::gzopen(temporary_.c_str(), "wb6");
        if (!gz_) throw Error(fmt(path_, ": cannot write: ", std::strerror(errno)));
    } else {
        file_ = std::fopen(temporary_.c_str(), "wb");
        if (!file_) throw Error(fmt(path_, ": cannot write: ", std::strerror(errno)));
    }
    if (nifti) {
        const std::vector<unsigned char> header = niftiHeader(info_, NiftiWriteOptions{});
        write(header.data(), header.size());
    }
}

VolumeWriter::~VolumeWriter() {
    if (file_) std::fclose(file_);
    if (gz_) ::gzclose(static_cast<gzFile>(gz_));
    const bool open = file_ || gz_ || hdf5_;
    hdf5_.reset();
    if (open) std::remove(temporary_.c_str());
}

long long VolumeWriter::voxelBytes() const {
    return info_.voxelCount() * static_cast<long long>(scalarTypeSize(info_.type));
}

void VolumeWriter::write(const void* bytes, std::size_t count) {
    bool ok = true;
    if (gz_) {
        const auto* p = static_cast<const unsigned char*>(bytes);
        while (ok && count > 0) {
            const unsigned chunk = static_cast<unsigned>(std::min<std::size_t>(count, 1u << 30));
            ok = ::gzwrite(static_cast<gzFile>(gz_), p, chunk) == static_cast<int>(chunk);
            p += chunk;
            count -= chunk;
        }
    } else {
        ok = std::fwrite(bytes, 1, count, file_) == count;
    }
    if (!ok) throw Error(fmt(path_, ": write failed: ", std::strerror(errno)));
}

void VolumeWriter::append(const VolumeRegion& slab) {
    const glm::ivec3 d = info_.dims;
    KDSWAP_CHECK(slab.box.lo == glm::ivec3(0, 0, nextZ_));
    KDSWAP_CHECK(slab.box.hi.x == d.x && slab.box.hi.y == d.y && slab.box.hi.z <= d.z);
    std::vector<float> scaled;
    if (scale_ != 1.0) {
        scaled.reserve(slab.values.size());
        for (float v : slab.values) scaled.push_back(static_cast<float>(v * scale_));
    }
    const std::vector<unsigned char> bytes =
        detail::encodeValues(scale_ != 1.0 ? scaled : slab.values, info_.type,
                             hdf5_ ? detail::hostIsBigEndian()  // the library converts
                                   : false);                    // little-endian, as the header says
    if (hdf5_)
        hdf5_->write(0, slab.box.lo.z, slab.box.hi.z, bytes.data());
    else
        write(bytes.data(), bytes.size());
    nextZ_ = slab.box.hi.z;
}

void VolumeWriter::finish() {
    if (nextZ_ != info_.dims.z)
        throw Error(fmt(path_, ": ", nextZ_, " of ", info_.dims.z, " slices written"));
    bool ok = true;
    if (hdf5_) {
        try {
            hdf5_->close();
        } catch (...) {
            hdf5_.reset();
            std::remove(temporary_.c_str());
            throw;
        }
        hdf5_.reset();
    } else if (gz_) {
        ok = ::gzclose(static_cast<gzFile>(gz_)) == Z_OK;
        gz_ = nullptr;
    } else {
        ok = std::fclose(file_) == 0;
        file_ = nullptr;
    }
    if (!ok || std::rename(temporary_.c_str(), path_.c_str()) != 0) {
        std::remove(temporary_.c_str());
        throw Error(fmt(path_, ": write failed: ", std::strerror(errno)));
    }
}

}  // namespace kdswap
