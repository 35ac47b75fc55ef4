// VTK XML image data (.vti), ParaView's own format for volumes: a strict reader of one piece
// with one point-data array of one component (scalars) or three (vectors), in any of the encodings
// VTK writes — appended (raw bytes or base64), inline binary (base64) or ASCII — uncompressed or in
// blocks compressed with zlib or lz4 (vtkZLibDataCompressor, vtkLZ4DataCompressor), with a UInt32
// or UInt64 header, either byte order, and Direction. A region is read by byte ranges: raw bytes by
// pread, base64 by the quads that hold them, compressed blocks by decompressing only the blocks its
// rows fall in, so a render rank decodes its brick's share of the file. ASCII arrays are parsed
// whole. Anything else (several pieces, cell data only, 64-bit integers, other compressors) is one
// kdswap::Error line. A file with several arrays is read for the one <PointData> names as its
// Scalars (or, failing that, its Vectors), else its first.
#include <fcntl.h>
#include <lz4.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "src/io/volume_io_detail.h"
#include "src/io/vti_xml.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

using namespace vti;  // the XML header (src/io/vti_xml.h)

// ---- byte streams: where an array's stored bytes are ----

// A stream of bytes, read at any offset.
class Stream {
  public:
    virtual ~Stream() = default;
    // Exactly [at, at + count), or one line naming the file.
    virtual void read(long long at, unsigned char* dst, long long count) = 0;
};

// Raw bytes in the file from `start`.
class FileStream final : public Stream {
  public:
    FileStream(std::string path, int fd, long long start)
        : path_(std::move(path)), fd_(fd), start_(start) {}
    void read(long long at, unsigned char* dst, long long count) override {
        long long offset = start_ + at;
        while (count > 0) {
            const ssize_t n = ::pread(fd_, dst, static_cast<std::size_t>(count), offset);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0)
                throw Error(fmt(path_, ": truncated: expected appended data at byte ", offset));
            dst += n, count -= n, offset += n;
        }
    }

  private:
    std::string path_;
    int fd_;
    long long start_;
};

// The characters of a base64 text: in the file from `start`, or held.
class Base64Stream final : public Stream {
  public:
    Base64Stream(std::string path, Stream* chars, long long start)
        : path_(std::move(path)), chars_(chars), start_(start) {}
    // Byte b lies in quad b/3: characters [4·(b/3), 4·(b/3) + 4).
    void read(long long at, unsigned char* dst, long long count) override {
        if (count <= 0) return;
        const long long q0 = at / 3, q1 = (at + count + 2) / 3;
        std::vector<unsigned char> text(static_cast<std::size_t>(4 * (q1 - q0)));
        chars_->read(start_ + 4 * q0, text.data(), static_cast<long long>(text.size()));
        std::vector<unsigned char> bytes;
        bytes.reserve(static_cast<std::size_t>(3 * (q1 - q0)));
        for (std::size_t q = 0; q < text.size(); q += 4) {
            unsigned v = 0;
            int pad = 0;
            for (std::size_t k = 0; k < 4; ++k) {
                const int c = sextet(text[q + k]);
                if (c == -2) {
                    ++pad;
                    v <<= 6;
                    continue;
                }
                if (c < 0 || pad > 0)
                    throw Error(fmt(path_, ": corrupt base64 data at character ",
                                    start_ + 4 * q0 + static_cast<long long>(q + k)));
                v = (v << 6) | static_cast<unsigned>(c);
            }
            if (pad > 2) throw Error(fmt(path_, ": corrupt base64 data (padding)"));
            for (int k = 0; k < 3 - pad; ++k)
                bytes.push_back(static_cast<unsigned char>(v >> (16 - 8 * k)));
        }
        const std::size_t skip = static_cast<std::size_t>(at - 3 * q0);
        if (bytes.size() < skip + static_cast<std::size_t>(count))
            throw Error(fmt(path_, ": truncated base64 data"));
        std::memcpy(dst, bytes.data() + skip, static_cast<std::size_t>(count));
    }

  private:
    static int sextet(unsigned char c) {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+') return 62;
        if (c == '/') return 63;
        if (c == '=') return -2;
        return -1;
    }
    std::string path_;
    Stream* chars_;
    long long start_;
};

// Bytes held in memory (an inline array's text).
class HeldStream final : public Stream {
  public:
    HeldStream(std::string path, std::string bytes)
        : path_(std::move(path)), bytes_(std::move(bytes)) {}
    void read(long long at, unsigned char* dst, long long count) override {
        if (at < 0 || at + count > static_cast<long long>(bytes_.size()))
            throw Error(fmt(path_, ": truncated: the inline array ends at byte ", bytes_.size()));
        std::memcpy(dst, bytes_.data() + at, static_cast<std::size_t>(count));
    }

  private:
    std::string path_;
    std::string bytes_;
};

// ---- the source ----

constexpr long long kMaxBlockBytes = 256LL << 20;

struct ArrayLayout {
    std::string path;
    ScalarType type = ScalarType::U8;
    bool bigEndian = false;
    bool header64 = false;
    std::string compressor;      // "", "zlib" or "lz4"
    long long payloadBytes = 0;  // what the volume needs
};

class VtiSource final : public VolumeSource {
  public:
    // `start`: where the array begins in the file (raw, base64) or the held text; `available`:
    // the stream's bytes from there to its end, which no block may claim past.
    VtiSource(VolumeInfo info, ArrayLayout layout, int fd, std::unique_ptr<Stream> chars,
              bool base64, bool appendedRaw, long long start, long long available)
        : info_(std::move(info)), layout_(std::move(layout)), fd_(fd), chars_(std::move(chars)) {
        // The header: one size uncompressed; nblocks, block size, last block size and the
        // compressed sizes in blocks. Base64: a compressed array's header is its own text.
        const long long word = layout_.header64 ? 8 : 4;
        const auto streamAt = [&](long long charsOrBytes) -> std::unique_ptr<Stream> {
            if (base64)
                return std::make_unique<Base64Stream>(layout_.path, chars_.get(), charsOrBytes);
            if (appendedRaw) return std::make_unique<FileStream>(layout_.path, fd_, charsOrBytes);
            KDSWAP_CHECK(false);
            return nullptr;
        };
        header_ = streamAt(start);
        if (layout_.compressor.empty()) {
            const long long size = word_(0);
            if (size < layout_.payloadBytes)
                throw Error(fmt(layout_.path, ": the array holds ", size, " bytes, expected ",
                                layout_.payloadBytes, " (", info_.dims.x, "x", info_.dims.y, "x",
                                info_.dims.z, " ", scalarTypeName(info_.type), ")"));
            if (word + layout_.payloadBytes > available)
                throw Error(fmt(layout_.path, ": truncated: the array needs ", layout_.payloadBytes,
                                " bytes, the file holds at most ", available - word));
            data_ = std::move(header_);
            dataOffset_ = word;  // the size, then the bytes, in one stream
            return;
        }
        const long long blocks = word_(0);
        blockBytes_ = word_(1);
        const long long last = word_(2);
        if (blocks < 1 || blocks > (1LL << 32) || blockBytes_ < 1 || blockBytes_ > kMaxBlockBytes ||
            last < 0 || last > blockBytes_)
            throw Error(fmt(layout_.path, ": compressed array header: ", blocks, " blocks of ",
                            blockBytes_, " bytes (last ", last,
                            "): expected 1 or more blocks of 1 to ", kMaxBlockBytes, " bytes"));
        lastBytes_ = last == 0 ? blockBytes_ : last;
        const long long total = (blocks - 1) * blockBytes_ + lastBytes_;
        if (total < layout_.payloadBytes)
            throw Error(fmt(layout_.path, ": the compressed array holds ", total,
                            " bytes, expected ", layout_.payloadBytes));
        if (blocks > (1 << 24)) throw Error(fmt(layout_.path, ": ", blocks, " blocks: too many"));
        std::vector<unsigned char> sizes(static_cast<std::size_t>(blocks * word));
        header_->read(3 * word, sizes.data(), static_cast<long long>(sizes.size()));
        long long at = 0;
        for (long long b = 0; b < blocks; ++b) {
            const long long size = decodeWord(sizes.data() + b * word);
            if (size < 1 || size > 2 * blockBytes_ + 1024)
                throw Error(fmt(layout_.path, ": compressed block ", b, " of ", size,
                                " bytes: expected 1 to about its ", blockBytes_,
                                " decompressed bytes"));
            blockAt_.push_back(at);
            blockSize_.push_back(size);
            at += size;
        }
        const long long headerBytes = (3 + blocks) * word;
        if (headerBytes + at > available)
            throw Error(fmt(layout_.path, ": truncated: the blocks claim ", at,
                            " compressed bytes, the file holds at most ", available - headerBytes));
        data_ =
            base64 ? streamAt(start + 4 * ((headerBytes + 2) / 3)) : streamAt(start + headerBytes);
        dataOffset_ = 0;
    }
    ~VtiSource() override {
        if (fd_ >= 0) ::close(fd_);
    }
    VtiSource(const VtiSource&) = delete;
    VtiSource& operator=(const VtiSource&) = delete;

    const VolumeInfo& info() const override { return info_; }
    long long bufferBytes() const override {
        return layout_.compressor.empty() ? 0 : 2 * blockBytes_;
    }

    VolumeRegion read(const Box3i& box) override {
        return readBySlices(info_, box, 0, layout_.bigEndian, 0.0, 0.0,
                            [&](long long first, unsigned char* dst, long long count) {
                                payload(first, dst, count);
                            });
    }

  private:
    long long decodeWord(const unsigned char* p) const {
        unsigned char b[8] = {};
        const std::size_t n = layout_.header64 ? 8 : 4;
        std::memcpy(b, p, n);
        if (layout_.bigEndian != hostIsBigEndian()) swapBytes(b, 1, n);
        if (n == 4) {
            std::uint32_t v;
            std::memcpy(&v, b, 4);
            return v;
        }
        std::uint64_t v;
        std::memcpy(&v, b, 8);
        return v > (1ULL << 62) ? -1 : static_cast<long long>(v);
    }
    long long word_(int i) {
        const long long word = layout_.header64 ? 8 : 4;
        unsigned char b[8];
        header_->read(i * word, b, word);
        return decodeWord(b);
    }

    // The array's decoded bytes [at, at + count).
    void payload(long long at, unsigned char* dst, long long count) {
        if (layout_.compressor.empty()) {
            data_->read(dataOffset_ + at, dst, count);
            return;
        }
        while (count > 0) {
            const long long b = at / blockBytes_;
            const std::vector<unsigned char>& block = decoded(b);
            const long long within = at - b * blockBytes_;
            const long long n = std::min(count, static_cast<long long>(block.size()) - within);
            std::memcpy(dst, block.data() + within, static_cast<std::size_t>(n));
            dst += n, at += n, count -= n;
        }
    }

    const std::vector<unsigned char>& decoded(long long b) {
        if (b == cachedBlock_) return block_;
        const long long want =
            b + 1 == static_cast<long long>(blockAt_.size()) ? lastBytes_ : blockBytes_;
        // zlib reaches at most 1032:1, lz4 255:1: a block that claims more is refused before
        // its buffer exists.
        const long long ratio = layout_.compressor == "zlib" ? kDeflateMaxRatio : 255;
        if (want > ratio * blockSize_[b] + 64)
            throw Error(fmt(layout_.path, ": corrupt ", layout_.compressor, " block ", b,
                            ": it claims ", want, " bytes from ", blockSize_[b],
                            ", more than the compressor can hold"));
        std::vector<unsigned char> packed(static_cast<std::size_t>(blockSize_[b]));
        data_->read(blockAt_[b], packed.data(), blockSize_[b]);
        block_.assign(static_cast<std::size_t>(want), 0);
        bool ok = false;
        if (layout_.compressor == "zlib") {
            uLongf got = static_cast<uLongf>(want);
            ok = ::uncompress(block_.data(), &got, packed.data(),
                              static_cast<uLong>(packed.size())) == Z_OK &&
                 static_cast<long long>(got) == want;
        } else {
            ok = ::LZ4_decompress_safe(reinterpret_cast<const char*>(packed.data()),
                                       reinterpret_cast<char*>(block_.data()),
                                       static_cast<int>(packed.size()),
                                       static_cast<int>(want)) == want;
        }
        if (!ok)
            throw Error(fmt(layout_.path, ": corrupt ", layout_.compressor, " block ", b,
                            ": expected ", want, " bytes from its ", blockSize_[b]));
        cachedBlock_ = b;
        return block_;
    }

    VolumeInfo info_;
    ArrayLayout layout_;
    int fd_ = -1;
    std::unique_ptr<Stream> chars_;   // inline text, or the file (base64)
    std::unique_ptr<Stream> header_;  // the array's header words
    std::unique_ptr<Stream> data_;    // its data (uncompressed: after the size word)
    long long dataOffset_ = 0;
    long long blockBytes_ = 0, lastBytes_ = 0;
    std::vector<long long> blockAt_, blockSize_;
    long long cachedBlock_ = -1;
    std::vector<unsigned char> block_;
};

// An ASCII array: parsed whole.
class AsciiArraySource final : public VolumeSource {
  public:
    AsciiArraySource(VolumeInfo info, const std::string& text) : info_(std::move(info)) {
        std::istringstream in(text);
        const long long n = info_.voxelCount() * info_.components;
        // Each value takes two characters at least: no more than the text can hold is reserved.
        values_.reserve(static_cast<std::size_t>(
            std::min<long long>(n, static_cast<long long>(text.size()) / 2 + 1)));
        for (std::string w; static_cast<long long>(values_.size()) < n && in >> w;) {
            double v = 0.0;
            if (!parseDouble(w, &v))
                throw Error(fmt(info_.path, ": ASCII value ", values_.size(), " '", w,
                                "' is not a number"));
            values_.push_back(std::isfinite(v) ? static_cast<float>(v)
                                               : std::numeric_limits<float>::quiet_NaN());
        }
        if (static_cast<long long>(values_.size()) < n)
            throw Error(fmt(info_.path, ": truncated: expected ", n, " ASCII values, found ",
                            values_.size()));
    }
    const VolumeInfo& info() const override { return info_; }
    VolumeRegion read(const Box3i& box) override {
        checkRegion(info_, box);
        VolumeRegion region;
        region.box = box;
        const int c = info_.components;
        region.components = c;
        region.values.reserve(static_cast<std::size_t>(box.voxelCount() * c));
        const glm::ivec3 d = info_.dims;
        for (int z = box.lo.z; z < box.hi.z; ++z)
            for (int y = box.lo.y; y < box.hi.y; ++y)
                for (int x = box.lo.x; x < box.hi.x; ++x)
                    for (int k = 0; k < c; ++k)
                        region.values.push_back(values_[static_cast<std::size_t>(
                            ((static_cast<long long>(z) * d.y + y) * d.x + x) * c + k)]);
        return region;
    }

  private:
    VolumeInfo info_;
    std::vector<float> values_;
};
// The <VTKFile> element's byte order, header type and compressor.
ArrayLayout fileLayout(const std::string& path, const Tag& fileTag) {
    const Tag* file = &fileTag;
    ArrayLayout layout;
    layout.path = path;
    const std::string order = optional(*file, "byte_order", "LittleEndian");
    if (order != "LittleEndian" && order != "BigEndian")
        throw Error(fmt(path, ": byte_order '", order, "': expected LittleEndian or BigEndian"));
    layout.bigEndian = order == "BigEndian";
    const std::string headerType = optional(*file, "header_type", "UInt32");
    if (headerType != "UInt32" && headerType != "UInt64")
        throw Error(fmt(path, ": header_type '", headerType, "': expected UInt32 or UInt64"));
    layout.header64 = headerType == "UInt64";
    const std::string compressor = optional(*file, "compressor", "");
    if (compressor == "vtkZLibDataCompressor")
        layout.compressor = "zlib";
    else if (compressor == "vtkLZ4DataCompressor")
        layout.compressor = "lz4";
    else if (!compressor.empty())
        throw Error(fmt(path, ": compressor '", compressor,
                        "': expected vtkZLibDataCompressor or vtkLZ4DataCompressor"));
    return layout;
}

// The <ImageData> element's extent, origin, spacing and direction into `info`; returns the
// whole extent.
std::vector<double> placeImage(const std::string& path, const Tag& imageTag, VolumeInfo& info) {
    const Tag* image = &imageTag;
    const std::vector<double> whole =
        numbers(path, "WholeExtent", attribute(path, *image, "WholeExtent"), 6);
    glm::dvec3 lo(0.0);
    for (int a = 0; a < 3; ++a) {
        const std::size_t at = 2 * static_cast<std::size_t>(a);
        const double l = whole[at], h = whole[at + 1];
        if (l != std::floor(l) || h != std::floor(h) || h < l || h - l > 65535)
            throw Error(fmt(path, ": WholeExtent '", attribute(path, *image, "WholeExtent"),
                            "': expected integer ranges lo hi with hi ≥ lo"));
        lo[a] = l;
        info.dims[a] = static_cast<int>(h - l) + 1;
    }
    checkDims(path, "WholeExtent", info.dims.x, info.dims.y, info.dims.z);
    const std::vector<double> origin =
        numbers(path, "Origin", optional(*image, "Origin", "0 0 0"), 3);
    const std::vector<double> spacing =
        numbers(path, "Spacing", optional(*image, "Spacing", "1 1 1"), 3);
    const std::vector<double> direction =
        numbers(path, "Direction", optional(*image, "Direction", "1 0 0 0 1 0 0 0 1"), 9);
    for (double s : spacing)
        if (!(s > 0.0)) throw Error(fmt(path, ": Spacing: expected positive values"));
    // VTK: world = Origin + Direction·(Spacing ∘ (extent lo + index)); Direction row-major.
    glm::dmat4 worldFromIndex(1.0);
    glm::dvec3 first(origin[0], origin[1], origin[2]);
    for (int a = 0; a < 3; ++a) {
        const std::size_t column = static_cast<std::size_t>(a);
        glm::dvec3 axis(direction[column], direction[3 + column], direction[6 + column]);
        axis *= spacing[static_cast<std::size_t>(a)];
        worldFromIndex[a] = glm::dvec4(axis, 0.0);
        first += axis * lo[a];
    }
    worldFromIndex[3] = glm::dvec4(first, 1.0);
    setWorldFromIndex(info, worldFromIndex, fmt(path, ": Direction"));
    return whole;
}

// The one piece's point-data scalar array (its type into `info`).
const Tag* findArray(const std::string& path, const std::vector<Tag>& tags,
                     const std::vector<double>& whole, VolumeInfo& info) {
    const auto find = [&](const std::string& name, std::size_t from = 0) -> const Tag* {
        for (std::size_t i = from; i < tags.size(); ++i)
            if (tags[i].name == name) return &tags[i];
        return nullptr;
    };
    int pieces = 0;
    for (const Tag& t : tags) pieces += t.name == "Piece";
    if (pieces != 1) throw Error(fmt(path, ": ", pieces, " <Piece> elements: expected one"));
    const Tag* piece = find("Piece");
    if (numbers(path, "Piece Extent", optional(*piece, "Extent", ""), 6) != whole)
        throw Error(fmt(path,
                        ": the piece's Extent differs from WholeExtent: expected one piece "
                        "holding the whole image"));
    std::size_t at = 0;
    while (at < tags.size() && &tags[at] != piece) ++at;
    const Tag* pointData = find("PointData", at);
    std::size_t pointIndex = 0;
    while (pointData && &tags[pointIndex] != pointData) ++pointIndex;
    const Tag* array = nullptr;
    if (pointData && !pointData->selfClosing) {
        std::string wanted = optional(*pointData, "Scalars", "");
        if (wanted.empty()) wanted = optional(*pointData, "Vectors", "");
        for (std::size_t i = pointIndex + 1; i < tags.size() && tags[i].name != "/PointData"; ++i)
            if (tags[i].name == "DataArray" &&
                (wanted.empty() || optional(tags[i], "Name", "") == wanted)) {
                array = &tags[i];
                break;
            }
    }
    if (!array)
        throw Error(fmt(path,
                        ": no point-data array: expected a <DataArray> in <PointData> (cell "
                        "data is not rendered)"));
    if (!vtiType(optional(*array, "type", ""), &info.type))
        throw Error(fmt(path, ": DataArray type '", optional(*array, "type", ""),
                        "': expected Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32 or "
                        "Float64"));
    const std::string components = optional(*array, "NumberOfComponents", "1");
    if (components != "1" && components != "3")
        throw Error(fmt(path, ": DataArray with ", components,
                        " components: expected 1 (scalars) or 3 (vectors)"));
    info.components = components == "3" ? 3 : 1;
    return array;
}

// An inline array (ascii, or base64 "binary") of `text`, whose tag ends at array.end.
std::unique_ptr<VolumeSource> inlineSource(const std::string& path, const std::string& text,
                                           const Tag& arrayTag, const std::string& format,
                                           const VolumeInfo& info, const ArrayLayout& layout) {
    const Tag* array = &arrayTag;
    if (array->selfClosing) throw Error(fmt(path, ": the inline DataArray is empty"));
    const std::size_t close = text.find("</DataArray>", array->end);
    if (close == std::string::npos)
        throw Error(fmt(path, ": truncated: no </DataArray> after the inline array"));
    const std::string content = text.substr(array->end, close - array->end);
    if (format == "ascii") return std::make_unique<AsciiArraySource>(info, content);
    std::string compact;
    for (char c : content)
        if (!std::isspace(static_cast<unsigned char>(c))) compact += c;
    const long long available = static_cast<long long>(compact.size()) / 4 * 3;
    auto chars = std::make_unique<HeldStream>(path, std::move(compact));
    return std::make_unique<VtiSource>(info, layout, -1, std::move(chars), true, false, 0,
                                       available);
}

// The appended array: raw bytes or base64 after the '_' of <AppendedData>, at the array's
// offset.
std::unique_ptr<VolumeSource> appendedSource(const std::string& path, const std::string& text,
                                             const Tag* appended, const Tag& arrayTag,
                                             long long fileBytes, const VolumeInfo& info,
                                             const ArrayLayout& layout) {
    const Tag* array = &arrayTag;
    if (!appended) throw Error(fmt(path, ": truncated: no <AppendedData> for the appended array"));
    const std::string encoding = optional(*appended, "encoding", "");
    if (encoding != "raw" && encoding != "base64")
        throw Error(fmt(path, ": AppendedData encoding '", encoding, "': expected raw or base64"));
    std::size_t underscore = appended->end;
    while (underscore < text.size() && std::isspace(static_cast<unsigned char>(text[underscore])))
        ++underscore;
    if (underscore >= text.size() || text[underscore] != '_')
        throw Error(fmt(path, ": <AppendedData>: expected '_' before the data"));
    const std::string offsetText = optional(*array, "offset", "");
    long long offset = 0;
    if (!parseLong(offsetText, &offset) || offset < 0)
        throw Error(fmt(path, ": DataArray offset '", offsetText, "': expected an integer ≥ 0"));
    const long long start = static_cast<long long>(underscore) + 1 + offset;
    if (start >= fileBytes)
        throw Error(fmt(path, ": truncated: the array's data would start at byte ", start, " of ",
                        fileBytes));
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
    std::unique_ptr<Stream> chars;
    if (encoding == "base64") chars = std::make_unique<FileStream>(path, fd, 0);
    try {
        const long long available =
            encoding == "base64" ? (fileBytes - start) / 4 * 3 : fileBytes - start;
        return std::make_unique<VtiSource>(info, layout, fd, std::move(chars), encoding == "base64",
                                           encoding == "raw", start, available);
    } catch (...) {
        ::close(fd);  // the source closes it once made; a constructor that threw made none
        throw;
    }
}

}  // namespace

std::unique_ptr<VolumeSource> openVti(const std::string& path) {
    const long long fileBytes = fileSize(path);
    // The XML up to the appended data (or the whole file when the arrays are inline).
    const std::string text =
        readPrefix(path, static_cast<std::size_t>(std::min<long long>(fileBytes, 256LL << 20)));
    const std::vector<Tag> tags = scanTags(path, text, "AppendedData");
    const auto find = [&](const std::string& name) -> const Tag* {
        for (const Tag& t : tags)
            if (t.name == name) return &t;
        return nullptr;
    };
    const Tag* file = find("VTKFile");
    if (!file) throw Error(fmt(path, ": not VTK XML: expected a <VTKFile> element"));
    if (optional(*file, "type", "") != "ImageData")
        throw Error(fmt(path, ": VTKFile type '", optional(*file, "type", ""),
                        "': expected ImageData (.vti)"));
    ArrayLayout layout = fileLayout(path, *file);
    const Tag* image = find("ImageData");
    if (!image) throw Error(fmt(path, ": no <ImageData> element"));
    VolumeInfo info;
    info.path = path;
    info.format = "vti";
    const std::vector<double> whole = placeImage(path, *image, info);
    const Tag* array = findArray(path, tags, whole, info);
    layout.type = info.type;
    layout.payloadBytes = info.voxelCount() * info.voxelBytes();
    const std::string format = optional(*array, "format", "");
    if (format == "ascii" || format == "binary")
        return inlineSource(path, text, *array, format, info, layout);
    if (format != "appended")
        throw Error(
            fmt(path, ": DataArray format '", format, "': expected appended, binary or ascii"));
    return appendedSource(path, text, find("AppendedData"), *array, fileBytes, info, layout);
}

}  // namespace kdswap::detail
