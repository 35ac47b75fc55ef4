// Image files: PNG (libpng, 8-bit RGB over a background) and OpenEXR (half or float premultiplied
// RGBA, optional Z), chosen by extension. Writers go through a temporary file in the target's
// directory that is renamed into place, so readers of the path never see half a file and a
// failure leaves nothing behind. libpng reports errors by longjmp, so its calls live in small
// functions that hold no C++ objects with destructors; everything else is ordinary C++.
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <vector>

#include "src/image.h"
#include "src/log.h"

namespace kdswap {
namespace {

enum class Format { Png, Exr };

Format formatOf(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    const std::size_t dot = path.find_last_of('.');
    std::string ext;
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
        ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == "png") return Format::Png;
    if (ext == "exr") return Format::Exr;
    throw Error(fmt(path, ": unknown image format; expected .png or .exr"));
}

// ---- libpng: error handling by longjmp into the function that set it up ----

struct PngJump {
    std::jmp_buf jump;
    char message[256] = {};
};

void pngError(png_structp png, png_const_charp message) {
    PngJump* j = static_cast<PngJump*>(png_get_error_ptr(png));
    std::snprintf(j->message, sizeof(j->message), "%s", message);
    std::longjmp(j->jump, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // e.g. unknown chunks: not worth a log line

void pngAppend(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}
void pngFlushNothing(png_structp) {}

// Writes 8-bit RGB rows to `file`, or appended to `memory` when file is null. Returns false with
// j.message set on a libpng error.
bool pngWriteRows(PngJump& j, std::FILE* file, png_uint_32 width, png_uint_32 height,
                  png_bytep* rows, std::vector<unsigned char>* memory = nullptr) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &j, pngError, pngWarning);
    if (!png) {
        std::snprintf(j.message, sizeof(j.message), "out of memory");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (setjmp(j.jump)) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    if (!info) png_error(png, "out of memory");
    if (file)
        png_init_io(png, file);
    else
        png_set_write_fn(png, memory, pngAppend, pngFlushNothing);
    // Fast deflate and one row filter (SUB) instead of libpng's adaptive choice among five: a
    // frame writes an order of magnitude faster for slightly larger files
    // (docs/PERFORMANCE.md#why-the-code-is-as-it-is).
    png_set_compression_level(png, 2);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

struct PngReader {
    png_structp png = nullptr;
    png_infop info = nullptr;
    png_uint_32 width = 0, height = 0;
    int bitDepth = 0;
    std::size_t rowBytes = 0;
};

// Reads the header and sets transforms so that rows come out as RGBA at 8 or 16 bits
// (16-bit samples big-endian, as stored).
bool pngReadHeader(PngJump& j, std::FILE* file, int signatureBytes, PngReader& r) {
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &j, pngError, pngWarning);
    if (!r.png) {
        std::snprintf(j.message, sizeof(j.message), "out of memory");
        return false;
    }
    r.info = png_create_info_struct(r.png);
    if (setjmp(j.jump)) return false;
    if (!r.info) png_error(r.png, "out of memory");
    png_init_io(r.png, file);
    png_set_sig_bytes(r.png, signatureBytes);
    png_read_info(r.png, r.info);
    const int colorType = png_get_color_type(r.png, r.info);
    if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
    if (png_get_valid(r.png, r.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(r.png);
    if (colorType == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(r.png, r.info) < 8)
        png_set_expand_gray_1_2_4_to_8(r.png);
    if (colorType == PNG_COLOR_TYPE_GRAY || colorType == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(r.png);
    if (!(colorType & PNG_COLOR_MASK_ALPHA) && !png_get_valid(r.png, r.info, PNG_INFO_tRNS)) {
        const png_uint_32 opaque = png_get_bit_depth(r.png, r.info) == 16 ? 0xffff : 0xff;
        png_set_add_alpha(r.png, opaque, PNG_FILLER_AFTER);
    }
    png_set_interlace_handling(r.png);
    png_read_update_info(r.png, r.info);
    r.width = png_get_image_width(r.png, r.info);
    r.height = png_get_image_height(r.png, r.info);
    r.bitDepth = png_get_bit_depth(r.png, r.info);
    r.rowBytes = png_get_rowbytes(r.png, r.info);
    return true;
}

bool pngReadRows(PngJump& j, PngReader& r, png_bytep* rows) {
    if (setjmp(j.jump)) return false;
    png_read_image(r.png, rows);
    png_read_end(r.png, nullptr);
    return true;
}

// ---- writers into an open temporary path; they throw kdswap::Error on failure ----

// 8-bit RGB rows over the background: out = C + (1 − α)·bg, clamped, rounded to nearest of 255
// steps.
std::vector<png_byte> rgb8(const Image& image, const glm::vec3& background,
                           std::vector<png_bytep>* rows) {
    const int w = image.width(), h = image.height();
    std::vector<png_byte> pixels(static_cast<std::size_t>(w) * h * 3);
    rows->resize(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        png_bytep row = pixels.data() + static_cast<std::size_t>(y) * w * 3;
        (*rows)[static_cast<std::size_t>(y)] = row;
        for (int x = 0; x < w; ++x) {
            const glm::vec4 c = image.at(x, y);
            for (int k = 0; k < 3; ++k) {
                const float v = std::clamp(c[k] + (1.0f - c.a) * background[k], 0.0f, 1.0f);
                row[3 * x + k] = static_cast<png_byte>(std::lround(v * 255.0f));
            }
        }
    }
    return pixels;
}

void writePng(const std::string& tmpPath, const std::string& path, const Image& image,
              const WriteOptions& options) {
    const int w = image.width(), h = image.height();
    std::vector<png_bytep> rows;
    const std::vector<png_byte> pixels = rgb8(image, options.background, &rows);
    std::FILE* file = std::fopen(tmpPath.c_str(), "wb");
    if (!file) throw Error(fmt(path, ": cannot write: ", std::strerror(errno)));
    PngJump j;
    const bool ok = pngWriteRows(j, file, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h),
                                 rows.data());
    const bool closed = std::fclose(file) == 0;
    if (!ok) throw Error(fmt(path, ": cannot write PNG: ", j.message));
    if (!closed) throw Error(fmt(path, ": cannot write: ", std::strerror(errno)));
}

void writeExr(const std::string& tmpPath, const std::string& path, const Image& image,
              const WriteOptions& options) {
    // Premultiplied RGBA as stored, no background: EXR is for further compositing, and
    // premultiplied is what OpenEXR itself specifies for RGBA. Z (written when asked for and
    // the image has depth) is always FLOAT: a half would quantize view depth far too coarsely;
    // +inf marks pixels without an opaque sample.
    const bool withDepth = options.exrDepth && image.hasDepth();
    const Imf::PixelType rgbaType = options.exrPixel == ExrPixel::Half ? Imf::HALF : Imf::FLOAT;
    try {
        Imf::Header header(image.width(), image.height());
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const char* name : {"R", "G", "B", "A"})
            header.channels().insert(name, Imf::Channel(rgbaType));
        if (withDepth) header.channels().insert("Z", Imf::Channel(Imf::FLOAT));

        // Float pixels are written from the image in place; half ones from a converted copy
        // (OpenEXR converts on read but not on write), rounded to nearest by Imath::half.
        Imf::FrameBuffer frame;
        const char* names[4] = {"R", "G", "B", "A"};
        const std::size_t w = static_cast<std::size_t>(image.width());
        const std::size_t n = w * static_cast<std::size_t>(image.height());
        std::vector<Imath::half> halves;
        if (rgbaType == Imf::HALF) {
            halves.resize(4 * n);
            for (std::size_t i = 0; i < n; ++i)
                for (int k = 0; k < 4; ++k) halves[4 * i + k] = Imath::half(image.rgba()[i][k]);
            char* base = reinterpret_cast<char*>(halves.data());
            const std::size_t xStride = 4 * sizeof(Imath::half);
            for (int k = 0; k < 4; ++k)
                frame.insert(names[k], Imf::Slice(Imf::HALF, base + k * sizeof(Imath::half),
                                                  xStride, xStride * w));
        } else {
            // OpenEXR's Slice takes a non-const pointer but only reads through it here.
            char* base = reinterpret_cast<char*>(const_cast<glm::vec4*>(image.rgba()));
            const std::size_t xStride = sizeof(glm::vec4);
            for (int k = 0; k < 4; ++k)
                frame.insert(names[k], Imf::Slice(Imf::FLOAT, base + k * sizeof(float), xStride,
                                                  xStride * w));
        }
        if (withDepth) {
            char* depth = reinterpret_cast<char*>(const_cast<float*>(image.depth()));
            frame.insert("Z", Imf::Slice(Imf::FLOAT, depth, sizeof(float), sizeof(float) * w));
        }
        Imf::OutputFile file(tmpPath.c_str(), header);
        file.setFrameBuffer(frame);
        file.writePixels(image.height());
    } catch (const std::exception& e) {
        throw Error(fmt(path, ": cannot write EXR: ", e.what()));
    }
}

// ---- readers ----

Image readPng(const std::string& path) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw Error(fmt(path, ": cannot read: ", std::strerror(errno)));
    png_byte signature[8] = {};
    if (std::fread(signature, 1, 8, file) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
        std::fclose(file);
        throw Error(fmt(path, ": not a PNG file"));
    }
    PngJump j;
    PngReader r;
    bool ok = false;
    std::vector<png_byte> pixels;
    std::vector<png_bytep> rows;
    if (pngReadHeader(j, file, 8, r)) {
        pixels.resize(r.rowBytes * r.height);
        rows.resize(r.height);
        for (png_uint_32 y = 0; y < r.height; ++y) rows[y] = pixels.data() + y * r.rowBytes;
        ok = pngReadRows(j, r, rows.data());
    }
    png_destroy_read_struct(&r.png, &r.info, nullptr);
    std::fclose(file);
    if (!ok) throw Error(fmt(path, ": cannot read PNG: ", j.message));

    // Straight alpha in the file → premultiplied floats: C = c·α.
    Image image(static_cast<int>(r.width), static_cast<int>(r.height));
    const bool wide = r.bitDepth == 16;
    const float maxValue = wide ? 65535.0f : 255.0f;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            glm::vec4 c;
            for (int k = 0; k < 4; ++k) {
                const png_byte* p = rows[y] + (wide ? 8 : 4) * x + (wide ? 2 : 1) * k;
                const unsigned v = wide ? (unsigned(p[0]) << 8 | p[1]) : p[0];
                c[k] = static_cast<float>(v) / maxValue;  // correctly rounded
            }
            image.at(x, y) = glm::vec4(glm::vec3(c) * c.a, c.a);
        }
    return image;
}

Image readExr(const std::string& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        const bool withDepth = file.header().channels().findChannel("Z") != nullptr;
        Image image(w, h, withDepth);
        Imf::FrameBuffer frame;
        const std::size_t xStride = sizeof(glm::vec4);
        const std::size_t yStride = xStride * static_cast<std::size_t>(w);
        char* base = reinterpret_cast<char*>(image.rgba());
        const char* names[4] = {"R", "G", "B", "A"};
        for (int k = 0; k < 4; ++k)  // a missing A reads as opaque, a missing colour as 0
            frame.insert(names[k], Imf::Slice::Make(Imf::FLOAT, base + k * sizeof(float), dw,
                                                    xStride, yStride, 1, 1, k == 3 ? 1.0 : 0.0));
        if (withDepth)
            frame.insert("Z", Imf::Slice::Make(Imf::FLOAT, image.depth(), dw, sizeof(float),
                                               sizeof(float) * w));
        file.setFrameBuffer(frame);
        file.readPixels(dw.min.y, dw.max.y);
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(fmt(path, ": cannot read EXR: ", e.what()));
    }
}

}  // namespace

void writeImage(const std::string& path, const Image& image, const WriteOptions& options) {
    const Format format = formatOf(path);
    // Same directory as the target, so rename() is atomic (no cross-device move).
    const std::string tmpPath = fmt(path, ".tmp.", ::getpid());
    try {
        if (format == Format::Png)
            writePng(tmpPath, path, image, options);
        else
            writeExr(tmpPath, path, image, options);
        if (std::rename(tmpPath.c_str(), path.c_str()) != 0)
            throw Error(
                fmt(path, ": cannot rename the temporary file into place: ", std::strerror(errno)));
    } catch (...) {
        std::remove(tmpPath.c_str());
        throw;
    }
}

Image readImage(const std::string& path) {
    return formatOf(path) == Format::Png ? readPng(path) : readExr(path);
}

std::vector<unsigned char> encodeRgb8(const Image& image, const glm::vec3& background) {
    std::vector<png_bytep> rows;
    return rgb8(image, background, &rows);
}

std::vector<unsigned char> encodePng(const Image& image, const glm::vec3& background) {
    std::vector<png_bytep> rows;
    const std::vector<png_byte> pixels = rgb8(image, background, &rows);
    std::vector<unsigned char> out;
    PngJump j;
    if (!pngWriteRows(j, nullptr, static_cast<png_uint_32>(image.width()),
                      static_cast<png_uint_32>(image.height()), rows.data(), &out))
        throw Error(fmt("PNG encoding: ", j.message));
    return out;
}

std::vector<unsigned char> encodeJpeg(const Image& image, const glm::vec3& background,
                                      int quality) {
    std::vector<png_bytep> rows;
    std::vector<png_byte> pixels = rgb8(image, background, &rows);
    tjhandle tj = tjInitCompress();
    if (!tj) throw Error("JPEG encoding: cannot start libturbojpeg");
    unsigned char* jpeg = nullptr;
    unsigned long size = 0;
    const int status = tjCompress2(tj, pixels.data(), image.width(), 0, image.height(), TJPF_RGB,
                                   &jpeg, &size, TJSAMP_420, quality, TJFLAG_FASTDCT);
    std::vector<unsigned char> out;
    if (status == 0) out.assign(jpeg, jpeg + size);
    const std::string reason = status == 0 ? "" : tjGetErrorStr2(tj);
    tjFree(jpeg);
    tjDestroy(tj);
    if (status != 0) throw Error(fmt("JPEG encoding: ", reason));
    return out;
}

}  // namespace kdswap
