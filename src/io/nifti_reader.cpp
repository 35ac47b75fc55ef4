// NIfTI-1 and NIfTI-2 single-file volumes (.nii, .nii.gz): our own strict parser of the 348-
// and 540-byte headers (either byte order), so every failure is one kdswap::Error line and
// nothing chatters on stderr, and so that compressed files decode once and uncompressed ones
// read by byte ranges. The placement (qform quaternion ↔ matrix) comes from the reference
// NIfTI library, Debian's libnifti2. Also the NIfTI-1/2 writer the tests round-trip through.
#include <nifti/nifti2_io.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

constexpr int kHeader1 = 348;
constexpr int kHeader2 = 540;
constexpr int kIntentVector = 1007;

// A vector field's components along the fifth axis (each a whole volume), as kdswap's vectors
// (a voxel's x y z together): the stored source reads them as 3 × steps scalar steps, component
// u of step t being stored step u·steps + t.
class PlanarVectorSource final : public VolumeSource {
  public:
    explicit PlanarVectorSource(std::unique_ptr<VolumeSource> planes) : planes_(std::move(planes)) {
        info_ = planes_->info();
        info_.components = 3;
        info_.steps /= 3;
    }
    const VolumeInfo& info() const override { return info_; }
    long long bufferBytes() const override { return planes_->bufferBytes(); }
    bool sequential() const override { return planes_->sequential(); }
    VolumeRegion read(const Box3i& box) override { return readStep(box, 0); }
    VolumeRegion readStep(const Box3i& box, int step) override {
        KDSWAP_CHECK(step >= 0 && step < info_.steps);
        VolumeRegion region;
        region.box = box;
        region.components = 3;
        region.values.resize(static_cast<std::size_t>(box.voxelCount() * 3));
        for (int u = 0; u < 3; ++u) {
            const VolumeRegion plane = planes_->readStep(box, u * info_.steps + step);
            for (std::size_t i = 0; i < plane.values.size(); ++i)
                region.values[3 * i + static_cast<std::size_t>(u)] = plane.values[i];
        }
        return region;
    }

  private:
    std::unique_ptr<VolumeSource> planes_;
    VolumeInfo info_;
};

// Little readers over the header bytes that honour its byte order.
struct HeaderBytes {
    const unsigned char* p;
    bool swap;
    template <typename T>
    T get(int offset) const {
        unsigned char b[sizeof(T)];
        std::memcpy(b, p + offset, sizeof(T));
        if (swap) swapBytes(b, 1, sizeof(T));
        T v;
        std::memcpy(&v, b, sizeof(T));
        return v;
    }
};

bool niftiType(int datatype, ScalarType* type) {
    switch (datatype) {
        case 2:
            *type = ScalarType::U8;
            return true;
        case 4:
            *type = ScalarType::I16;
            return true;
        case 8:
            *type = ScalarType::I32;
            return true;
        case 16:
            *type = ScalarType::F32;
            return true;
        case 64:
            *type = ScalarType::F64;
            return true;
        case 256:
            *type = ScalarType::I8;
            return true;
        case 512:
            *type = ScalarType::U16;
            return true;
        case 768:
            *type = ScalarType::U32;
            return true;
        default:
            return false;
    }
}

int niftiDatatype(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
            return 2;
        case ScalarType::I16:
            return 4;
        case ScalarType::I32:
            return 8;
        case ScalarType::F32:
            return 16;
        case ScalarType::F64:
            return 64;
        case ScalarType::I8:
            return 256;
        case ScalarType::U16:
            return 512;
        case ScalarType::U32:
            return 768;
    }
    return 0;
}

// The first `count` bytes of the file, through zlib for .nii.gz.
std::string readHeaderBytes(const std::string& path, bool gzip, int count) {
    if (!gzip) return readPrefix(path, static_cast<std::size_t>(count));
    fileSize(path);
    gzFile gz = ::gzopen(path.c_str(), "rb");
    if (!gz) throw Error(fmt(path, ": cannot read"));
    std::string s(static_cast<std::size_t>(count), '\0');
    const int n = ::gzread(gz, &s[0], static_cast<unsigned>(count));
    const bool direct = ::gzdirect(gz) != 0;
    ::gzclose(gz);
    if (direct) throw Error(fmt(path, ": expected gzip-compressed data for a .nii.gz file"));
    if (n < 0) throw Error(fmt(path, ": corrupt gzip data in the NIfTI header"));
    s.resize(static_cast<std::size_t>(n));
    return s;
}

// The fields of a NIfTI-1 or -2 header that place and decode the volume.
struct NiftiFields {
    long long dim[8];
    double pixdim[8];
    int datatype, bitpix, qformCode, sformCode, intentCode;
    double voxOffset, slope, inter;
    double quatern[3], qoffset[3], srow[3][4];
};

NiftiFields niftiFields(const HeaderBytes& h, int version) {
    NiftiFields n;
    if (version == 1) {
        for (int i = 0; i < 8; ++i) n.dim[i] = h.get<std::int16_t>(40 + 2 * i);
        for (int i = 0; i < 8; ++i) n.pixdim[i] = h.get<float>(76 + 4 * i);
        n.intentCode = h.get<std::int16_t>(68);
        n.datatype = h.get<std::int16_t>(70);
        n.bitpix = h.get<std::int16_t>(72);
        n.voxOffset = h.get<float>(108);
        n.slope = h.get<float>(112);
        n.inter = h.get<float>(116);
        n.qformCode = h.get<std::int16_t>(252);
        n.sformCode = h.get<std::int16_t>(254);
        for (int i = 0; i < 3; ++i) n.quatern[i] = h.get<float>(256 + 4 * i);
        for (int i = 0; i < 3; ++i) n.qoffset[i] = h.get<float>(268 + 4 * i);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) n.srow[r][c] = h.get<float>(280 + 16 * r + 4 * c);
    } else {
        for (int i = 0; i < 8; ++i) n.dim[i] = h.get<std::int64_t>(16 + 8 * i);
        for (int i = 0; i < 8; ++i) n.pixdim[i] = h.get<double>(104 + 8 * i);
        n.datatype = h.get<std::int16_t>(12);
        n.bitpix = h.get<std::int16_t>(14);
        n.voxOffset = static_cast<double>(h.get<std::int64_t>(168));
        n.slope = h.get<double>(176);
        n.inter = h.get<double>(184);
        n.qformCode = h.get<std::int32_t>(344);
        n.sformCode = h.get<std::int32_t>(348);
        n.intentCode = h.get<std::int32_t>(504);
        for (int i = 0; i < 3; ++i) n.quatern[i] = h.get<double>(352 + 8 * i);
        for (int i = 0; i < 3; ++i) n.qoffset[i] = h.get<double>(376 + 8 * i);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) n.srow[r][c] = h.get<double>(400 + 32 * r + 8 * c);
    }

    return n;
}

// The volume the fields describe: dims, steps, type, spacing and placement. Throws
// kdswap::Error naming the field.
VolumeInfo niftiInfo(const std::string& path, const NiftiFields& n, int headerSize) {
    // 3D volumes, or a time series of them along the fourth axis (n.dim[0] = 4); a vector field
    // (intent vector, 1007) has its 3 components along the fifth; every axis past those of
    // size 1.
    if (n.dim[0] < 3 || n.dim[0] > 7)
        throw Error(fmt(path, ": n.dim[0] ", n.dim[0], ": expected a 3D volume or a 4D series"));
    const bool vectors = n.dim[0] >= 5 && n.dim[5] == 3 && n.intentCode == kIntentVector;
    for (int i = vectors ? 6 : 5; i <= n.dim[0]; ++i)
        if (n.dim[i] != 1)
            throw Error(fmt(path, ": n.dim[", i, "] ", n.dim[i],
                            i == 5 ? ": expected 1, or 3 with intent vector (1007)"
                                   : ": expected 1 (only 3D volumes, 4D time series and vector "
                                     "fields are supported)"));
    const long long steps = n.dim[0] >= 4 ? std::max<long long>(n.dim[4], vectors ? 1 : 0) : 1;
    if (steps < 1 || steps > 100000)
        throw Error(fmt(path, ": n.dim[4] ", steps, ": expected 1 to 100000 time steps"));
    checkDims(path, "n.dim[1..3]", n.dim[1], n.dim[2], n.dim[3]);

    VolumeInfo info;
    info.path = path;
    info.format = "nifti";
    info.dims = glm::ivec3(static_cast<int>(n.dim[1]), static_cast<int>(n.dim[2]),
                           static_cast<int>(n.dim[3]));
    info.steps = static_cast<int>(steps);
    info.components = vectors ? 3 : 1;
    if (info.voxelCount() * steps * info.components > (1ll << 40))
        throw Error(fmt(path, ": ", info.voxelCount(), " voxels x ", steps,
                        " steps: expected at most 2^40 in all"));
    if (!niftiType(n.datatype, &info.type))
        throw Error(fmt(path, ": n.datatype ", n.datatype,
                        ": expected one of 2 (u8) 4 (i16) 8 (i32) 16 (f32) 64 (f64) 256 (i8) "
                        "512 (u16) 768 (u32)"));
    if (n.bitpix != static_cast<int>(8 * scalarTypeSize(info.type)))
        throw Error(fmt(path, ": n.bitpix ", n.bitpix, " disagrees with n.datatype ", n.datatype,
                        ": expected ", 8 * scalarTypeSize(info.type)));
    for (int i = 1; i <= 3; ++i) {
        const double s = std::fabs(n.pixdim[i]);
        if (!(s > 0.0) || !std::isfinite(s))
            throw Error(fmt(path, ": n.pixdim[", i, "] ", n.pixdim[i],
                            ": expected a non-zero finite voxel size"));
        info.spacing[i - 1] = s;
    }
    // Placement: the sform when its code is set (any affine: rotations, shears, flips), else
    // the qform (a rotation from the quaternion, qfac = sign of n.pixdim[0] flipping k), computed
    // by the reference NIfTI library; with neither, NIfTI's method 1: voxel sizes, origin 0.
    glm::dmat4 worldFromIndex(1.0);
    if (n.sformCode > 0) {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) worldFromIndex[c][r] = n.srow[r][c];
        setWorldFromIndex(info, worldFromIndex, fmt(path, ": sform (srow_x/y/z)"));
    } else if (n.qformCode > 0) {
        const nifti_dmat44 q = nifti_quatern_to_dmat44(
            n.quatern[0], n.quatern[1], n.quatern[2], n.qoffset[0], n.qoffset[1], n.qoffset[2],
            n.pixdim[1], n.pixdim[2], n.pixdim[3], n.pixdim[0] < 0.0 ? -1.0 : 1.0);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) worldFromIndex[c][r] = q.m[r][c];
        setWorldFromIndex(info, worldFromIndex, fmt(path, ": qform (quatern_b/c/d, n.qoffset)"));
    }
    if (!(n.voxOffset >= headerSize) || n.voxOffset != std::floor(n.voxOffset) ||
        n.voxOffset > 1e15)
        throw Error(
            fmt(path, ": vox_offset ", n.voxOffset, ": expected an integer >= ", headerSize));
    return info;
}

}  // namespace

std::unique_ptr<VolumeSource> openNifti(const std::string& path) {
    const bool gzip = endsWith(path, ".gz");
    const std::string bytes = readHeaderBytes(path, gzip, kHeader2);
    if (bytes.size() < 4)
        throw Error(fmt(path, ": truncated NIfTI header: ", bytes.size(), " bytes"));
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());

    // sizeof_hdr is 348 or 540 in the file's byte order; a swapped value means a swapped file.
    int version = 0;
    bool swap = false;
    for (bool s : {false, true}) {
        const int sizeofHdr = HeaderBytes{p, s}.get<std::int32_t>(0);
        if (sizeofHdr == kHeader1 || sizeofHdr == kHeader2) {
            version = sizeofHdr == kHeader1 ? 1 : 2;
            swap = s;
            break;
        }
    }
    if (version == 0)
        throw Error(fmt(path, ": sizeof_hdr ", HeaderBytes{p, false}.get<std::int32_t>(0),
                        ": expected 348 (NIfTI-1) or 540 (NIfTI-2); not a NIfTI file"));
    const int headerSize = version == 1 ? kHeader1 : kHeader2;
    if (static_cast<int>(bytes.size()) < headerSize)
        throw Error(fmt(path, ": truncated NIfTI-", version, " header: ", bytes.size(),
                        " bytes, expected ", headerSize));
    const HeaderBytes h{p, swap};
    const bool bigEndian = hostIsBigEndian() != swap;

    // Magic: "n+1\0" at 344 (NIfTI-1) or "n+2\0\r\n\032\n" at 4 (NIfTI-2).
    const std::string magic =
        version == 1 ? std::string(bytes.data() + 344, 4) : std::string(bytes.data() + 4, 8);
    const std::string wanted =
        version == 1 ? std::string("n+1\0", 4) : std::string("n+2\0\r\n\032\n", 8);
    if (magic != wanted) {
        if (magic.compare(0, 3, version == 1 ? "ni1" : "ni2") == 0)
            throw Error(fmt(path, ": NIfTI magic 'ni", version,
                            "' (a .hdr/.img pair): expected a single-file n+", version, " .nii"));
        throw Error(fmt(path, ": bad NIfTI-", version, " magic: expected 'n+", version, "'"));
    }
    const NiftiFields n = niftiFields(h, version);
    const VolumeInfo info = niftiInfo(path, n, headerSize);
    const double voxOffset = n.voxOffset, slope = n.slope, inter = n.inter;
    StoredLayout layout;
    layout.dataPath = path;
    layout.bigEndian = bigEndian;
    layout.slope = std::isfinite(slope) ? slope : 0.0;
    layout.inter = std::isfinite(inter) ? inter : 0.0;
    if (gzip) {
        layout.gzip = true;
        layout.skipAfterDecode = static_cast<long long>(voxOffset);
    } else {
        layout.offset = static_cast<long long>(voxOffset);
    }
    if (info.components == 3) {
        VolumeInfo planes = info;
        planes.components = 1;
        planes.steps *= 3;
        return std::make_unique<PlanarVectorSource>(makeStoredSource(planes, layout));
    }
    return makeStoredSource(info, layout);
}

// The qform of an index-to-world matrix (its rotation part; a shear is lost, which is why
// writers that need one use the sform): quaternion b, c, d and qfac.
struct QformOf {
    double quatern[3] = {0.0, 0.0, 0.0};
    double qfac = 1.0;
};
QformOf qformOf(const glm::dmat4& m) {
    nifti_dmat44 r;
    for (int row = 0; row < 4; ++row)
        for (int c = 0; c < 4; ++c) r.m[row][c] = m[c][row];
    QformOf q;
    double qx, qy, qz, dx, dy, dz;
    nifti_dmat44_to_quatern(r, &q.quatern[0], &q.quatern[1], &q.quatern[2], &qx, &qy, &qz, &dx, &dy,
                            &dz, &q.qfac);
    return q;
}

}  // namespace kdswap::detail

namespace kdswap {

void writeNifti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data) {
    writeNifti(path, info, data, NiftiWriteOptions{});
}

namespace detail {

std::vector<unsigned char> niftiHeader(const VolumeInfo& info, const NiftiWriteOptions& options) {
    KDSWAP_CHECK(options.version == 1 || options.version == 2);
    const int headerSize = options.version == 1 ? kHeader1 : kHeader2;
    const long long voxOffset = options.voxOffset > 0 ? options.voxOffset : headerSize + 4;
    KDSWAP_CHECK_GE(voxOffset, headerSize);
    std::vector<unsigned char> h(static_cast<std::size_t>(voxOffset), 0);
    const bool swap = options.bigEndian != hostIsBigEndian();
    auto put = [&](int offset, auto value) {
        unsigned char b[sizeof(value)];
        std::memcpy(b, &value, sizeof(value));
        if (swap) swapBytes(b, 1, sizeof(value));
        std::memcpy(h.data() + offset, b, sizeof(value));
    };
    const int datatype = niftiDatatype(info.type);
    const auto bitpix = static_cast<std::int16_t>(8 * scalarTypeSize(info.type));
    const glm::dvec3 o = info.origin, s = info.spacing;
    const glm::dmat4 m = info.worldFromIndexMatrix();
    const QformOf place = qformOf(m);
    if (options.version == 1) {
        put(0, std::int32_t{kHeader1});
        const bool vectors = info.components == 3;
        put(40, static_cast<std::int16_t>(vectors ? 5 : options.steps > 1 ? 4 : 3));
        for (int i = 0; i < 3; ++i) put(42 + 2 * i, static_cast<std::int16_t>(info.dims[i]));
        for (int i = 3; i < 7; ++i) put(42 + 2 * i, std::int16_t{1});
        put(48, static_cast<std::int16_t>(options.steps));
        if (vectors) put(50, std::int16_t{3}), put(68, std::int16_t{kIntentVector});
        put(70, static_cast<std::int16_t>(datatype));
        put(72, bitpix);
        for (int i = 0; i < 3; ++i) put(80 + 4 * i, static_cast<float>(s[i]));
        put(108, static_cast<float>(voxOffset));
        put(112, static_cast<float>(options.sclSlope));
        put(116, static_cast<float>(options.sclInter));
        put(123, char{2});  // xyzt_units: mm
        put(76, static_cast<float>(place.qfac));
        put(252, static_cast<std::int16_t>(options.useSform ? 0 : 1));
        put(254, static_cast<std::int16_t>(options.useSform ? 1 : 0));
        for (int i = 0; i < 3; ++i) put(256 + 4 * i, static_cast<float>(place.quatern[i]));
        for (int i = 0; i < 3; ++i) put(268 + 4 * i, static_cast<float>(o[i]));
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) put(280 + 16 * r + 4 * c, static_cast<float>(m[c][r]));
        std::memcpy(h.data() + 344, "n+1\0", 4);
    } else {
        put(0, std::int32_t{kHeader2});
        std::memcpy(h.data() + 4, "n+2\0\r\n\032\n", 8);
        put(12, static_cast<std::int16_t>(datatype));
        put(14, bitpix);
        const bool vectors = info.components == 3;
        put(16, std::int64_t{vectors ? 5 : options.steps > 1 ? 4 : 3});
        for (int i = 0; i < 3; ++i) put(24 + 8 * i, static_cast<std::int64_t>(info.dims[i]));
        for (int i = 3; i < 7; ++i) put(24 + 8 * i, std::int64_t{1});
        put(48, static_cast<std::int64_t>(options.steps));
        if (vectors) put(56, std::int64_t{3}), put(504, std::int32_t{kIntentVector});
        for (int i = 0; i < 3; ++i) put(112 + 8 * i, s[i]);
        put(168, static_cast<std::int64_t>(voxOffset));
        put(176, options.sclSlope);
        put(184, options.sclInter);
        put(104, place.qfac);
        put(344, std::int32_t{options.useSform ? 0 : 1});
        put(348, std::int32_t{options.useSform ? 1 : 0});
        for (int i = 0; i < 3; ++i) put(352 + 8 * i, place.quatern[i]);
        for (int i = 0; i < 3; ++i) put(376 + 8 * i, o[i]);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) put(400 + 32 * r + 8 * c, m[c][r]);
        put(500, std::int32_t{2});
    }
    return h;
}

}  // namespace detail

void writeNifti(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
                const NiftiWriteOptions& options) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    KDSWAP_CHECK_EQ(data.components, info.components);
    KDSWAP_CHECK_EQ(static_cast<long long>(data.values.size()),
                    info.voxelCount() * options.steps * info.components);
    const std::vector<unsigned char> h = niftiHeader(info, options);
    // A vector field's components are NIfTI's fifth axis: each a whole volume (of every step).
    std::vector<float> planar;
    if (info.components == 3) {
        const std::size_t n = data.values.size() / 3;
        planar.resize(data.values.size());
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t u = 0; u < 3; ++u) planar[u * n + i] = data.values[3 * i + u];
    }
    const std::vector<unsigned char> voxels =
        encodeValues(info.components == 3 ? planar : data.values, info.type, options.bigEndian,
                     options.sclSlope, options.sclInter);
    if (endsWith(path, ".gz")) {
        gzFile gz = ::gzopen(path.c_str(), "wb6");
        if (!gz) throw Error(fmt(path, ": cannot write"));
        bool ok =
            ::gzwrite(gz, h.data(), static_cast<unsigned>(h.size())) == static_cast<int>(h.size());
        ok = ok && (voxels.empty() ||
                    ::gzwrite(gz, voxels.data(), static_cast<unsigned>(voxels.size())) ==
                        static_cast<int>(voxels.size()));
        if (::gzclose(gz) != Z_OK || !ok) throw Error(fmt(path, ": write failed"));
        return;
    }
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
    out.write(reinterpret_cast<const char*>(voxels.data()),
              static_cast<std::streamsize>(voxels.size()));
    if (!out) throw Error(fmt(path, ": write failed"));
}

}  // namespace kdswap
