// The shared checks and helpers of the readers (src/io/volume_io_detail.h), and the source that
// reads stored voxels: by byte ranges (one pread per row of the requested box) from
// uncompressed files, and by decoding a gzip stream forward to the requested box, keeping only
// its voxels. Which reader opens a file is open_volume.cpp's.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "src/io/volume_io.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {
namespace detail {

long long storedOffset(const VolumeInfo& info, int step, int x, int y, int z) {
    const glm::ivec3 d = info.dims;
    return (((static_cast<long long>(step) * d.z + z) * d.y + y) * d.x + x) * info.voxelBytes();
}

void checkDims(const std::string& path, const std::string& field, long long x, long long y,
               long long z) {
    constexpr long long maxAxis = 65536;
    constexpr long long maxTotal = 1LL << 40;
    if (x < 1 || y < 1 || z < 1 || x > maxAxis || y > maxAxis || z > maxAxis)
        throw Error(fmt(path, ": ", field, " ", x, "x", y, "x", z, ": expected every axis in [1, ",
                        maxAxis, "]"));
    if (x * y * z > maxTotal)
        throw Error(
            fmt(path, ": ", field, " ", x, "x", y, "x", z, ": expected at most 2^40 voxels"));
}

void checkRegion(const VolumeInfo& info, const Box3i& region) {
    const Box3i all = info.indexBox();
    KDSWAP_CHECK(!region.empty());
    KDSWAP_CHECK(glm::all(glm::greaterThanEqual(region.lo, all.lo)));
    KDSWAP_CHECK(glm::all(glm::lessThanEqual(region.hi, all.hi)));
}

VolumeRegion readBySlices(const VolumeInfo& info, const Box3i& box, int step, bool bigEndian,
                          double slope, double inter,
                          const std::function<void(long long, unsigned char*, long long)>& bytes) {
    checkRegion(info, box);
    const std::size_t size = static_cast<std::size_t>(info.voxelBytes());
    const glm::ivec3 e = box.extent();
    const int c = info.components;
    const auto offsetOf = [&](int x, int y, int z) { return storedOffset(info, step, x, y, z); };
    VolumeRegion region;
    region.box = box;
    region.components = c;
    region.values.resize(static_cast<std::size_t>(box.voxelCount() * c));
    float* out = region.values.data();
    std::vector<unsigned char> span;
    for (int z = box.lo.z; z < box.hi.z; ++z) {
        const long long first = offsetOf(box.lo.x, box.lo.y, z);
        const long long end =
            offsetOf(box.lo.x, box.hi.y - 1, z) + static_cast<long long>(e.x) * size;
        span.resize(static_cast<std::size_t>(end - first));
        bytes(first, span.data(), end - first);
        for (int y = box.lo.y; y < box.hi.y; ++y, out += e.x * c)
            decodeValues(span.data() + (offsetOf(box.lo.x, y, z) - first),
                         static_cast<std::size_t>(e.x * c), info.type, bigEndian, slope, inter,
                         out);
    }
    return region;
}

long long fileSize(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw Error(fmt(path, ": cannot open: ", std::strerror(errno)));
    if (!S_ISREG(st.st_mode)) throw Error(fmt(path, ": cannot open: expected a regular file"));
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
    ::close(fd);
    return static_cast<long long>(st.st_size);
}

std::string readPrefix(const std::string& path, std::size_t maxBytes) {
    fileSize(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot read"));
    std::string s(maxBytes, '\0');
    in.read(&s[0], static_cast<std::streamsize>(maxBytes));
    s.resize(static_cast<std::size_t>(in.gcount()));
    return s;
}

namespace {

// A gzip stream read forward on demand: `skip` and `read` move through the decoded bytes
// (after the layout's byte skip), reopening the stream only to go back. Nothing is kept but
// zlib's own buffers, so a rank holds its region, not the file.
class GzipCursor {
  public:
    // Deflate reaches at most 1032:1 (a maximal match of 258 bytes in about 2 bits): a header
    // that claims more than that of the stream is refused here, when the volume is opened,
    // before any rank sizes a region by the claim or decodes a byte.
    GzipCursor(const StoredLayout& layout, long long expected)
        : layout_(layout), expected_(expected) {
        const long long stream = fileSize(layout_.dataPath) - layout_.offset;
        if (expected_ + layout_.skipAfterDecode > kDeflateMaxRatio * stream + 1024)
            throw Error(fmt(layout_.dataPath, ": the header claims ", expected_,
                            " bytes of voxel data, more than a gzip stream of ", stream,
                            " bytes can hold (deflate reaches at most ", kDeflateMaxRatio, ":1)"));
    }
    ~GzipCursor() { close(); }
    GzipCursor(const GzipCursor&) = delete;
    GzipCursor& operator=(const GzipCursor&) = delete;

    // Copies decoded voxel bytes [at, at + count) to dst; `at + count` ≤ the expected size.
    void read(long long at, unsigned char* dst, long long count) {
        if (!gz_ || at < position_) open();
        while (position_ < at) {
            const long long n = std::min<long long>(at - position_, kScratch);
            scratch_.resize(static_cast<std::size_t>(kScratch));
            pull(scratch_.data(), n);
        }
        pull(dst, count);
        // The rank that reads the last voxel byte also checks that nothing follows it: a
        // stream longer than the header claims (a bomb) stops one byte past the claim.
        if (position_ == expected_) {
            unsigned char extra = 0;
            if (readSome(&extra, 1) > 0)
                throw Error(fmt(layout_.dataPath,
                                ": header sizes disagree with the data: the gzip stream holds "
                                "more than the ",
                                expected_, " bytes of voxel data the header expects"));
        }
    }

    // zlib's window and buffers while a stream is open (inflate: 32 KiB window + state;
    // gzread: in and out buffers of 2 × 8 KiB), and the skip scratch.
    static constexpr long long kBufferBytes = (64 + 32 + 16) << 10;

  private:
    static constexpr long long kScratch = 64 << 10;

    void open() {
        close();
        const std::string& path = layout_.dataPath;
        const int fd = ::open(path.c_str(), O_RDONLY);
        if (fd < 0) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
        if (::lseek(fd, static_cast<off_t>(layout_.offset), SEEK_SET) < 0) {
            ::close(fd);
            throw Error(fmt(path, ": cannot seek to byte ", layout_.offset));
        }
        gz_ = ::gzdopen(fd, "rb");
        if (!gz_) {
            ::close(fd);
            throw Error(fmt(path, ": cannot open the gzip stream"));
        }
        position_ = -layout_.skipAfterDecode;  // the byte skip comes first
        while (position_ < 0) {
            scratch_.resize(static_cast<std::size_t>(kScratch));
            pull(scratch_.data(), std::min<long long>(-position_, kScratch));
        }
    }

    void close() {
        if (gz_) ::gzclose(gz_);
        gz_ = nullptr;
    }

    // Exactly `count` decoded bytes, or one line saying why not.
    void pull(unsigned char* dst, long long count) {
        const long long got = readSome(dst, count);
        if (::gzdirect(gz_) != 0)
            throw Error(
                fmt(layout_.dataPath, ": expected gzip-compressed voxel data, found plain bytes"));
        if (got < count)
            throw Error(fmt(layout_.dataPath, ": truncated: header expects ", expected_,
                            " bytes of voxel data, the gzip stream holds ",
                            std::max<long long>(0, position_)));
    }

    long long readSome(unsigned char* dst, long long want) {
        long long total = 0;
        while (total < want) {
            const unsigned chunk =
                static_cast<unsigned>(std::min<long long>(want - total, 1 << 30));
            const int n = ::gzread(gz_, dst + total, chunk);
            if (n < 0) {
                int code = 0;
                const std::string failure = ::gzerror(gz_, &code);
                throw Error(fmt(layout_.dataPath, ": corrupt gzip data: ", failure));
            }
            if (n == 0) break;
            total += n;
            position_ += n;
        }
        return total;
    }

    StoredLayout layout_;
    long long expected_ = 0;
    gzFile gz_ = nullptr;
    long long position_ = 0;  // decoded voxel bytes consumed (negative: inside the byte skip)
    std::vector<unsigned char> scratch_;
};

class StoredSource final : public VolumeSource {
  public:
    StoredSource(VolumeInfo info, StoredLayout layout)
        : info_(std::move(info)), layout_(std::move(layout)) {
        if (layout_.gzip) {
            gzip_ = std::make_unique<GzipCursor>(
                layout_, info_.voxelCount() * info_.steps * info_.voxelBytes());
        } else {
            fd_ = ::open(layout_.dataPath.c_str(), O_RDONLY);
            if (fd_ < 0)
                throw Error(fmt(layout_.dataPath, ": cannot read: ", std::strerror(errno)));
        }
    }
    ~StoredSource() override {
        if (fd_ >= 0) ::close(fd_);
    }
    StoredSource(const StoredSource&) = delete;
    StoredSource& operator=(const StoredSource&) = delete;

    const VolumeInfo& info() const override { return info_; }

    long long bufferBytes() const override {
        if (!layout_.gzip) return 0;
        return GzipCursor::kBufferBytes +
               static_cast<long long>(info_.dims.x) * info_.dims.y * info_.voxelBytes();
    }

    bool sequential() const override { return layout_.gzip; }

    VolumeRegion read(const Box3i& box) override { return readStep(box, 0); }

    // Row by row: one pread a row from an uncompressed file; from a gzip stream, each slice's
    // span of rows [lo.y, hi.y) decoded in one pull (the stream is sequential, so the bytes
    // between the rows are decoded either way) and only the box's voxels kept.
    VolumeRegion readStep(const Box3i& box, int step) override {
        checkRegion(info_, box);
        KDSWAP_CHECK(step >= 0 && step < info_.steps);
        const glm::ivec3 e = box.extent();
        const int c = info_.components;
        const std::size_t rowBytes = static_cast<std::size_t>(e.x * info_.voxelBytes());
        if (layout_.gzip)
            return readBySlices(info_, box, step, layout_.bigEndian, layout_.slope, layout_.inter,
                                [&](long long first, unsigned char* dst, long long count) {
                                    gzip_->read(first, dst, count);
                                });
        VolumeRegion region;
        region.box = box;
        region.components = c;
        region.values.resize(static_cast<std::size_t>(box.voxelCount() * c));
        float* out = region.values.data();
        std::vector<unsigned char> bytes;
        for (int z = box.lo.z; z < box.hi.z; ++z) {
            bytes.resize(rowBytes);
            for (int y = box.lo.y; y < box.hi.y; ++y, out += e.x * c) {
                preadAll(bytes.data(), rowBytes,
                         layout_.offset + storedOffset(info_, step, box.lo.x, y, z));
                decodeValues(bytes.data(), static_cast<std::size_t>(e.x * c), info_.type,
                             layout_.bigEndian, layout_.slope, layout_.inter, out);
            }
        }
        return region;
    }

  private:
    void preadAll(unsigned char* dst, std::size_t count, long long offset) const {
        while (count > 0) {
            const ssize_t n = ::pread(fd_, dst, count, static_cast<off_t>(offset));
            if (n < 0 && errno == EINTR) continue;
            if (n < 0)
                throw Error(fmt(layout_.dataPath, ": read failed at byte ", offset, ": ",
                                std::strerror(errno)));
            if (n == 0)
                throw Error(
                    fmt(layout_.dataPath, ": truncated: expected voxel data at byte ", offset));
            dst += n;
            count -= static_cast<std::size_t>(n);
            offset += n;
        }
    }

    VolumeInfo info_;
    StoredLayout layout_;
    int fd_ = -1;
    std::unique_ptr<GzipCursor> gzip_;  // gzip: the stream, read forward as regions need it
};

}  // namespace

std::unique_ptr<VolumeSource> makeStoredSource(const VolumeInfo& info, const StoredLayout& layout) {
    checkDims(info.path, "dims", info.dims.x, info.dims.y, info.dims.z);
    if (!layout.gzip) {
        const long long dataBytes = info.voxelCount() * info.steps * info.voxelBytes();
        const long long size = fileSize(layout.dataPath);
        if (size < layout.offset + dataBytes)
            throw Error(fmt(layout.dataPath, ": truncated: file has ", size,
                            " bytes, expected at least ", layout.offset + dataBytes, " (",
                            layout.offset, " + ", info.dims.x, "x", info.dims.y, "x", info.dims.z,
                            info.steps > 1 ? fmt("x", info.steps) : std::string(), " ",
                            scalarTypeName(info.type), " voxels)"));
        if (layout.exactSize && size != layout.offset + dataBytes)
            throw Error(fmt(layout.dataPath, ": file has ", size, " bytes, expected exactly ",
                            layout.offset + dataBytes, " (", layout.offset, " + ", info.dims.x, "x",
                            info.dims.y, "x", info.dims.z, " ", scalarTypeName(info.type),
                            " voxels)"));
    } else {
        fileSize(layout.dataPath);
    }
    return std::make_unique<StoredSource>(info, layout);
}

std::unique_ptr<VolumeSource> openRaw(const std::string& path, const RawLayout& layout) {
    VolumeInfo info;
    info.path = path;
    info.format = "raw";
    info.dims = layout.dims;
    info.type = layout.type;
    info.components = layout.components;
    info.spacing = glm::abs(layout.spacing);
    checkDims(path, "raw dims", layout.dims.x, layout.dims.y, layout.dims.z);
    if (layout.skipBytes < 0)
        throw Error(fmt(path, ": raw header skip ", layout.skipBytes, ": expected >= 0"));
    if (layout.components != 1 && layout.components != 3)
        throw Error(fmt(path, ": raw components ", layout.components,
                        ": expected 1 (scalars) or 3 (vectors, x y z of a voxel together)"));
    if (!(glm::all(glm::greaterThan(info.spacing, glm::dvec3(0.0)))) ||
        !std::isfinite(info.spacing.x + info.spacing.y + info.spacing.z))
        throw Error(fmt(path, ": raw spacing: expected positive finite values"));
    StoredLayout stored;
    stored.dataPath = path;
    stored.offset = layout.skipBytes;
    stored.bigEndian = layout.bigEndian;
    stored.exactSize = true;
    return makeStoredSource(info, stored);
}

}  // namespace detail

void writeRaw(const std::string& path, const RawLayout& layout, const VolumeRegion& data) {
    KDSWAP_CHECK(data.box == (Box3i{glm::ivec3(0), layout.dims}));
    KDSWAP_CHECK_EQ(data.components, layout.components);
    const std::vector<unsigned char> voxels =
        detail::encodeValues(data.values, layout.type, layout.bigEndian);
    std::ofstream out(path, std::ios::binary);
    const std::string skip(static_cast<std::size_t>(layout.skipBytes), '\0');
    out.write(skip.data(), static_cast<std::streamsize>(skip.size()));
    out.write(reinterpret_cast<const char*>(voxels.data()),
              static_cast<std::streamsize>(voxels.size()));
    if (!out) throw Error(fmt(path, ": write failed"));
}

ValueRange valueRange(const VolumeRegion& region) {
    ValueRange r;
    r.min = std::numeric_limits<float>::infinity();
    r.max = -std::numeric_limits<float>::infinity();
    for (float v : region.values) {
        if (!std::isfinite(v)) {
            ++r.nonFinite;
            continue;
        }
        r.min = std::min(r.min, v);
        r.max = std::max(r.max, v);
    }
    if (r.min > r.max) r.min = r.max = 0.0f;  // no finite voxel
    return r;
}

VolumeRegion VolumeSource::readStep(const Box3i& box, int step) {
    if (step != 0) throw Error(fmt(info().path, ": has one time step, not step ", step));
    return read(box);
}

}  // namespace kdswap
