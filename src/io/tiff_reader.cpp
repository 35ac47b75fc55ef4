// TIFF stacks through libtiff: a multi-page TIFF (.tif, .tiff; page k is slice z = k) or a
// folder of single-page TIFFs (slice z = the z-th file by name). One grey sample a pixel of 8,
// 16, 32 or 64 bits (unsigned, signed or IEEE float), in strips or tiles, with any compression
// libtiff decodes; every page of the same size and type. Spacing: 1/XResolution and
// 1/YResolution (in mm for inch and centimetre units, as given otherwise) and ImageJ's
// "spacing=" for z, else 1. A region is read page by page, decoding only the strips or tiles
// its rows and columns fall in. Anything else (RGB, palettes, several samples, 1- or 12-bit
// pixels, pages that differ) is one kdswap::Error line.
#include <dirent.h>
#include <sys/stat.h>
#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail {
namespace {

// libtiff reports through handlers: the last error is kept and thrown with the file's name.
thread_local std::string lastTiffError;

void onTiffError(const char* module, const char* format, va_list args) {
    char text[512];
    std::vsnprintf(text, sizeof text, format, args);
    lastTiffError = module ? fmt(module, ": ", text) : std::string(text);
}
void onTiffWarning(const char*, const char*, va_list) {}

void installHandlers() {
    static const bool installed = [] {
        TIFFSetErrorHandler(onTiffError);
        TIFFSetWarningHandler(onTiffWarning);
        return true;
    }();
    (void)installed;
}

struct Page {
    std::uint32_t width = 0, height = 0;
    ScalarType type = ScalarType::U8;
    bool tiled = false;
    std::uint32_t rowsPerStrip = 0, tileWidth = 0, tileHeight = 0;
    double xSpacing = 1.0, ySpacing = 1.0, zSpacing = 1.0;
};

class Tiff {
  public:
    explicit Tiff(const std::string& path) : path_(path) {
        installHandlers();
        lastTiffError.clear();
        tif_ = TIFFOpen(path.c_str(), "rm");  // m: read, not memory-map (no file pages in RSS)
        if (!tif_)
            throw Error(fmt(path, ": not a readable TIFF",
                            lastTiffError.empty() ? "" : ": " + lastTiffError));
    }
    ~Tiff() {
        if (tif_) TIFFClose(tif_);
    }
    Tiff(const Tiff&) = delete;
    Tiff& operator=(const Tiff&) = delete;
    TIFF* get() const { return tif_; }

    int pages() {
        int n = 0;
        if (!TIFFSetDirectory(tif_, 0)) return 0;
        do ++n;
        while (TIFFReadDirectory(tif_) && n < 65536 + 1);
        return n;
    }

    void select(int page) {
        if (page == current_) return;
        lastTiffError.clear();
        if (!TIFFSetDirectory(tif_, static_cast<tdir_t>(page)))
            throw Error(fmt(path_, ": page ", page, ": cannot read its directory",
                            lastTiffError.empty() ? "" : ": " + lastTiffError));
        current_ = page;
    }

    // The current page's layout; throws for what kdswap cannot render.
    Page page(int index) const {
        const std::string where = fmt(path_, ": page ", index);
        Page p;
        std::uint16_t samples = 1, bits = 0, format = SAMPLEFORMAT_UINT, photometric = 0;
        if (!TIFFGetField(tif_, TIFFTAG_IMAGEWIDTH, &p.width) ||
            !TIFFGetField(tif_, TIFFTAG_IMAGELENGTH, &p.height))
            throw Error(fmt(where, ": no image width or length"));
        TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLESPERPIXEL, &samples);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_BITSPERSAMPLE, &bits);
        TIFFGetFieldDefaulted(tif_, TIFFTAG_SAMPLEFORMAT, &format);
        if (TIFFGetField(tif_, TIFFTAG_PHOTOMETRIC, &photometric) &&
            photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_MINISWHITE)
            throw Error(fmt(where, ": photometric interpretation ", photometric,
                            ": expected grey pixels (min-is-black); RGB and palettes are not "
                            "volumes"));
        if (samples != 1)
            throw Error(fmt(where, ": ", samples, " samples a pixel: expected 1 (grey)"));
        const bool isInt = format == SAMPLEFORMAT_UINT || format == SAMPLEFORMAT_INT;
        if (format == SAMPLEFORMAT_UINT && bits == 8)
            p.type = ScalarType::U8;
        else if (format == SAMPLEFORMAT_INT && bits == 8)
            p.type = ScalarType::I8;
        else if (format == SAMPLEFORMAT_UINT && bits == 16)
            p.type = ScalarType::U16;
        else if (format == SAMPLEFORMAT_INT && bits == 16)
            p.type = ScalarType::I16;
        else if (format == SAMPLEFORMAT_UINT && bits == 32)
            p.type = ScalarType::U32;
        else if (format == SAMPLEFORMAT_INT && bits == 32)
            p.type = ScalarType::I32;
        else if (format == SAMPLEFORMAT_IEEEFP && bits == 32)
            p.type = ScalarType::F32;
        else if (format == SAMPLEFORMAT_IEEEFP && bits == 64)
            p.type = ScalarType::F64;
        else
            throw Error(fmt(where, ": ", bits, "-bit ", isInt ? "integer" : "sample format ",
                            isInt ? "" : std::to_string(format),
                            " pixels: expected 8, 16 or 32-bit integers or 32/64-bit floats"));
        p.tiled = TIFFIsTiled(tif_) != 0;
        if (p.tiled) {
            TIFFGetField(tif_, TIFFTAG_TILEWIDTH, &p.tileWidth);
            TIFFGetField(tif_, TIFFTAG_TILELENGTH, &p.tileHeight);
            if (p.tileWidth == 0 || p.tileHeight == 0 || p.tileWidth > 65536 ||
                p.tileHeight > 65536)
                throw Error(fmt(where, ": tiles of ", p.tileWidth, "x", p.tileHeight,
                                ": expected 1 to 65536 a side"));
        } else {
            TIFFGetFieldDefaulted(tif_, TIFFTAG_ROWSPERSTRIP, &p.rowsPerStrip);
            p.rowsPerStrip = std::clamp<std::uint32_t>(p.rowsPerStrip, 1, p.height);
        }
        float xr = 0.0f, yr = 0.0f;
        std::uint16_t unit = RESUNIT_NONE;
        TIFFGetFieldDefaulted(tif_, TIFFTAG_RESOLUTIONUNIT, &unit);
        const double toMm = unit == RESUNIT_INCH ? 25.4 : unit == RESUNIT_CENTIMETER ? 10.0 : 1.0;
        if (TIFFGetField(tif_, TIFFTAG_XRESOLUTION, &xr) && std::isfinite(xr) && xr > 0.0f)
            p.xSpacing = toMm / xr;
        if (TIFFGetField(tif_, TIFFTAG_YRESOLUTION, &yr) && std::isfinite(yr) && yr > 0.0f)
            p.ySpacing = toMm / yr;
        // ImageJ writes the z spacing into its description: "spacing=2.5".
        char* description = nullptr;
        if (TIFFGetField(tif_, TIFFTAG_IMAGEDESCRIPTION, &description) && description) {
            const char* at = std::strstr(description, "\nspacing=");
            if (at) {
                const double z = std::strtod(at + 9, nullptr);
                if (std::isfinite(z) && z > 0.0) p.zSpacing = z;
            }
        }
        return p;
    }

    // Rows [y0, y1) and columns [x0, x1) of the current page as stored bytes, row after row.
    void readRows(const Page& p, int x0, int x1, int y0, int y1, unsigned char* out) const {
        const std::size_t size = scalarTypeSize(p.type);
        const std::size_t rowBytes = static_cast<std::size_t>(x1 - x0) * size;
        lastTiffError.clear();
        // A strip or tile is decoded whole: one that claims more than 256 MiB is refused before
        // its buffer exists.
        const tmsize_t unit = p.tiled ? TIFFTileSize(tif_) : TIFFStripSize(tif_);
        if (unit <= 0 || unit > (static_cast<tmsize_t>(256) << 20))
            throw Error(fmt(path_, ": a ", p.tiled ? "tile" : "strip", " of ", unit,
                            " bytes: expected 1 byte to 256 MiB"));
        if (!p.tiled) {
            std::vector<unsigned char> strip(static_cast<std::size_t>(unit));
            for (std::uint32_t s = static_cast<std::uint32_t>(y0) / p.rowsPerStrip;
                 s * p.rowsPerStrip < static_cast<std::uint32_t>(y1); ++s) {
                const tmsize_t got = TIFFReadEncodedStrip(tif_, s, strip.data(),
                                                          static_cast<tmsize_t>(strip.size()));
                const std::uint32_t first = s * p.rowsPerStrip;
                const std::uint32_t rows = std::min(p.rowsPerStrip, p.height - first);
                if (got < static_cast<tmsize_t>(rows * static_cast<std::size_t>(p.width) * size))
                    throw Error(fmt(path_, ": strip ", s, " does not decode",
                                    lastTiffError.empty() ? "" : ": " + lastTiffError));
                for (std::uint32_t r = 0; r < rows; ++r) {
                    const int y = static_cast<int>(first + r);
                    if (y < y0 || y >= y1) continue;
                    std::memcpy(out + static_cast<std::size_t>(y - y0) * rowBytes,
                                strip.data() + (r * static_cast<std::size_t>(p.width) +
                                                static_cast<std::size_t>(x0)) *
                                                   size,
                                rowBytes);
                }
            }
            return;
        }
        std::vector<unsigned char> tile(static_cast<std::size_t>(unit));
        const int tw = static_cast<int>(p.tileWidth), th = static_cast<int>(p.tileHeight);
        for (int ty = y0 / th * th; ty < y1; ty += th)
            for (int tx = x0 / tw * tw; tx < x1; tx += tw) {
                const ttile_t t = TIFFComputeTile(tif_, static_cast<std::uint32_t>(tx),
                                                  static_cast<std::uint32_t>(ty), 0, 0);
                const tmsize_t got =
                    TIFFReadEncodedTile(tif_, t, tile.data(), static_cast<tmsize_t>(tile.size()));
                if (got < static_cast<tmsize_t>(tile.size()))
                    throw Error(fmt(path_, ": tile ", t, " does not decode",
                                    lastTiffError.empty() ? "" : ": " + lastTiffError));
                for (int y = std::max(ty, y0); y < std::min(ty + th, y1); ++y) {
                    const int a = std::max(tx, x0), b = std::min(tx + tw, x1);
                    std::memcpy(out + static_cast<std::size_t>(y - y0) * rowBytes +
                                    static_cast<std::size_t>(a - x0) * size,
                                tile.data() + (static_cast<std::size_t>(y - ty) * tw +
                                               static_cast<std::size_t>(a - tx)) *
                                                  size,
                                static_cast<std::size_t>(b - a) * size);
                }
            }
    }

  private:
    std::string path_;
    TIFF* tif_ = nullptr;
    int current_ = -1;
};

class TiffSource final : public VolumeSource {
  public:
    // `files`: one multi-page file, or one file a slice.
    TiffSource(VolumeInfo info, std::vector<std::string> files, Page page)
        : info_(std::move(info)), files_(std::move(files)), page_(page) {}
    const VolumeInfo& info() const override { return info_; }
    long long bufferBytes() const override {
        // One strip or tile row of the page, decoded.
        return static_cast<long long>(info_.dims.x) * info_.dims.y *
               static_cast<long long>(scalarTypeSize(info_.type));
    }

    VolumeRegion read(const Box3i& box) override {
        checkRegion(info_, box);
        const glm::ivec3 e = box.extent();
        const std::size_t size = scalarTypeSize(info_.type);
        VolumeRegion region;
        region.box = box;
        region.values.resize(static_cast<std::size_t>(box.voxelCount()));
        std::vector<unsigned char> bytes(static_cast<std::size_t>(e.x) * e.y * size);
        for (int z = box.lo.z; z < box.hi.z; ++z) {
            const bool stack = files_.size() > 1;
            Tiff& tif = open(stack ? files_[static_cast<std::size_t>(z)] : files_[0]);
            tif.select(stack ? 0 : z);
            const Page p = tif.page(z);
            if (p.width != page_.width || p.height != page_.height || p.type != page_.type)
                throw Error(fmt(stack ? files_[static_cast<std::size_t>(z)] : files_[0], ": page ",
                                z, " is ", p.width, "x", p.height, " ", scalarTypeName(p.type),
                                ", expected ", page_.width, "x", page_.height, " ",
                                scalarTypeName(page_.type), " as the first"));
            tif.readRows(p, box.lo.x, box.hi.x, box.lo.y, box.hi.y, bytes.data());
            decodeValues(bytes.data(), static_cast<std::size_t>(e.x) * e.y, info_.type,
                         hostIsBigEndian(), 0.0, 0.0,
                         region.values.data() + static_cast<std::size_t>(z - box.lo.z) * e.x * e.y);
        }
        return region;
    }

  private:
    Tiff& open(const std::string& path) {
        if (!tif_ || openPath_ != path) {
            tif_.reset();
            tif_ = std::make_unique<Tiff>(path);
            openPath_ = path;
        }
        return *tif_;
    }
    VolumeInfo info_;
    std::vector<std::string> files_;
    Page page_;
    std::unique_ptr<Tiff> tif_;
    std::string openPath_;
};

bool isTiffName(const std::string& name) {
    return endsWith(name, ".tif") || endsWith(name, ".tiff") || endsWith(name, ".TIF") ||
           endsWith(name, ".TIFF");
}

}  // namespace

bool isTiffPath(const std::string& path) {
    struct stat st {};
    return isTiffName(path) || (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode));
}

std::unique_ptr<VolumeSource> openTiff(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) fileSize(path);  // missing: one line
    std::vector<std::string> files;
    if (S_ISDIR(st.st_mode)) {
        DIR* dir = ::opendir(path.c_str());
        if (!dir) throw Error(fmt(path, ": cannot read the folder"));
        for (dirent* e; (e = ::readdir(dir));)
            if (isTiffName(e->d_name)) files.push_back(fmt(path, "/", e->d_name));
        ::closedir(dir);
        if (files.empty())
            throw Error(fmt(path, ": a folder with no .tif or .tiff file: expected a TIFF stack"));
        std::sort(files.begin(), files.end());
        if (files.size() > 65536)
            throw Error(fmt(path, ": ", files.size(), " TIFF files: expected at most 65536"));
    } else {
        fileSize(path);
        files.push_back(path);
    }
    Tiff first(files[0]);
    const int pages = files.size() > 1 ? static_cast<int>(files.size()) : first.pages();
    if (pages < 1) throw Error(fmt(files[0], ": no readable page"));
    if (pages > 65536) throw Error(fmt(files[0], ": more than 65536 pages"));
    first.select(0);
    const Page page = first.page(0);
    VolumeInfo info;
    info.path = path;
    info.format = "tiff";
    info.type = page.type;
    checkDims(path, "pages", page.width, page.height, pages);
    info.dims = {static_cast<int>(page.width), static_cast<int>(page.height), pages};
    info.spacing = {page.xSpacing, page.ySpacing, page.zSpacing};
    // Every page's header now, so that a stack that disagrees fails before any frame.
    if (files.size() == 1) {
        for (int z = 1; z < pages; ++z) {
            first.select(z);
            const Page p = first.page(z);
            if (p.width != page.width || p.height != page.height || p.type != page.type)
                throw Error(fmt(path, ": page ", z, " is ", p.width, "x", p.height, " ",
                                scalarTypeName(p.type), ", expected ", page.width, "x", page.height,
                                " ", scalarTypeName(page.type), " as the first"));
        }
    } else {
        for (std::size_t z = 1; z < files.size(); ++z) {
            Tiff t(files[z]);
            t.select(0);
            const Page p = t.page(0);
            if (p.width != page.width || p.height != page.height || p.type != page.type)
                throw Error(fmt(files[z], ": ", p.width, "x", p.height, " ", scalarTypeName(p.type),
                                ", expected ", page.width, "x", page.height, " ",
                                scalarTypeName(page.type), " as ", files[0]));
        }
    }
    return std::make_unique<TiffSource>(info, files, page);
}

}  // namespace kdswap::detail

namespace kdswap {

void writeTiff(const std::string& path, const VolumeInfo& info, const VolumeRegion& data,
               const TiffWriteOptions& options) {
    using namespace detail;
    KDSWAP_CHECK(data.box == info.indexBox());
    installHandlers();
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    if (!tif) throw Error(fmt(path, ": cannot write"));
    const std::size_t size = scalarTypeSize(info.type);
    const bool isFloat = info.type == ScalarType::F32 || info.type == ScalarType::F64;
    const bool isSigned =
        info.type == ScalarType::I8 || info.type == ScalarType::I16 || info.type == ScalarType::I32;
    const glm::ivec3 d = info.dims;
    const std::vector<unsigned char> voxels =
        encodeValues(data.values, info.type, hostIsBigEndian());
    bool ok = true;
    for (int z = 0; z < d.z && ok; ++z) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(d.x));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(d.y));
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<int>(8 * size));
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT,
                     isFloat    ? SAMPLEFORMAT_IEEEFP
                     : isSigned ? SAMPLEFORMAT_INT
                                : SAMPLEFORMAT_UINT);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, options.compression);
        TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, RESUNIT_NONE);
        TIFFSetField(tif, TIFFTAG_XRESOLUTION, static_cast<float>(1.0 / info.spacing.x));
        TIFFSetField(tif, TIFFTAG_YRESOLUTION, static_cast<float>(1.0 / info.spacing.y));
        const std::string description =
            fmt("ImageJ=1.11a\nimages=", d.z, "\nslices=", d.z, "\nspacing=", info.spacing.z, "\n");
        TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, description.c_str());
        TIFFSetField(tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
        const unsigned char* page = voxels.data() + static_cast<std::size_t>(z) * d.x * d.y * size;
        if (options.tileSize > 0) {
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, static_cast<std::uint32_t>(options.tileSize));
            TIFFSetField(tif, TIFFTAG_TILELENGTH, static_cast<std::uint32_t>(options.tileSize));
            const int t = options.tileSize;
            std::vector<unsigned char> tile(static_cast<std::size_t>(t) * t * size, 0);
            for (int ty = 0; ty < d.y && ok; ty += t)
                for (int tx = 0; tx < d.x && ok; tx += t) {
                    std::fill(tile.begin(), tile.end(), 0);
                    for (int y = ty; y < std::min(ty + t, d.y); ++y)
                        std::memcpy(tile.data() + static_cast<std::size_t>(y - ty) * t * size,
                                    page + (static_cast<std::size_t>(y) * d.x + tx) * size,
                                    static_cast<std::size_t>(std::min(t, d.x - tx)) * size);
                    ok = TIFFWriteTile(tif, tile.data(), static_cast<std::uint32_t>(tx),
                                       static_cast<std::uint32_t>(ty), 0, 0) >= 0;
                }
        } else {
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP,
                         static_cast<std::uint32_t>(options.rowsPerStrip));
            for (int y = 0; y < d.y && ok; ++y)
                ok = TIFFWriteScanline(tif,
                                       const_cast<unsigned char*>(page) +
                                           static_cast<std::size_t>(y) * d.x * size,
                                       static_cast<std::uint32_t>(y), 0) >= 0;
        }
        ok = ok && TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
    if (!ok) throw Error(fmt(path, ": write failed: ", lastTiffError));
}

}  // namespace kdswap
