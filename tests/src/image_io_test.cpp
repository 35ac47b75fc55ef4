// Image files round-trip within their quantization (PNG: half an 8-bit step after compositing
// over the background; EXR float: exactly; EXR half: half's relative precision), unknown
// extensions are refused, and a failed write leaves nothing in the directory.
#include <gtest/gtest.h>
#include <turbojpeg.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "src/image.h"
#include "src/log.h"

namespace kdswap {
namespace {

// A fresh directory per test, removed with its contents afterwards.
struct TmpDir {
    explicit TmpDir(const std::string& name)
        : path(fmt(KDSWAP_TEST_TMP, "/image_io_", name, "_", ::getpid())) {
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TmpDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
    std::string path;
};

std::set<std::string> listDir(const std::string& dir) {
    std::set<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        names.insert(e.path().filename().string());
    return names;
}

// Random premultiplied RGBA (C ≤ α), with some fully transparent and opaque pixels, and depth.
Image randomImage(int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h, true);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float a = u(rng);
            if ((x + y) % 7 == 0) a = 0.0f;
            if ((x + y) % 5 == 0) a = 1.0f;
            img.at(x, y) = glm::vec4(u(rng) * a, u(rng) * a, u(rng) * a, a);
            img.depthAt(x, y) = a > 0.0f ? 1.0f + 100.0f * u(rng) : kNoDepth;
        }
    return img;
}

TEST(ImageIo, PngRoundTripIsTheCompositeWithinHalfAStep) {
    const TmpDir tmp("png");
    const std::string& dir = tmp.path;
    const Image img = randomImage(37, 23, 1);
    WriteOptions options;
    options.background = glm::vec3(0.2f, 0.5f, 0.9f);
    const std::string path = dir + "/round.PNG";  // extension is case-insensitive
    writeImage(path, img, options);
    const Image back = readImage(path);
    ASSERT_EQ(back.width(), img.width());
    ASSERT_EQ(back.height(), img.height());
    // Rounding to nearest of 255 steps errs by at most half a step; eps covers float rounding.
    const float bound = 0.5f / 255.0f + 1e-6f;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const glm::vec4 c = img.at(x, y);
            const glm::vec3 expect =
                glm::clamp(glm::vec3(c) + (1.0f - c.a) * options.background, 0.0f, 1.0f);
            for (int k = 0; k < 3; ++k)
                ASSERT_LE(std::abs(back.at(x, y)[k] - expect[k]), bound)
                    << "pixel " << x << "," << y << " channel " << k;
            ASSERT_EQ(back.at(x, y).a, 1.0f);
        }
    EXPECT_EQ(listDir(dir), std::set<std::string>{"round.PNG"});
}

// A PNG built by hand (signature, IHDR, one IDAT of unfiltered scanlines, IEND), so the
// reader is checked against the format rather than against our own writer.
void writeRawPng(const std::string& path, int w, int h, int bitDepth, int colorType,
                 const std::vector<unsigned char>& samples) {
    auto be32 = [](std::vector<unsigned char>& v, uint32_t x) {
        for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<unsigned char>(x >> s));
    };
    std::vector<unsigned char> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto chunk = [&](const char* type, const std::vector<unsigned char>& data) {
        be32(out, static_cast<uint32_t>(data.size()));
        std::vector<unsigned char> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        out.insert(out.end(), body.begin(), body.end());
        be32(out, static_cast<uint32_t>(::crc32(0, body.data(), body.size())));
    };
    std::vector<unsigned char> ihdr;
    be32(ihdr, w);
    be32(ihdr, h);
    ihdr.insert(ihdr.end(), {static_cast<unsigned char>(bitDepth),
                             static_cast<unsigned char>(colorType), 0, 0, 0});
    chunk("IHDR", ihdr);
    const std::size_t rowBytes = samples.size() / h;
    std::vector<unsigned char> raw;
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);  // filter type None
        raw.insert(raw.end(), samples.begin() + y * rowBytes, samples.begin() + (y + 1) * rowBytes);
    }
    uLongf zsize = ::compressBound(raw.size());
    std::vector<unsigned char> z(zsize);
    ASSERT_EQ(::compress(z.data(), &zsize, raw.data(), raw.size()), Z_OK);
    z.resize(zsize);
    chunk("IDAT", z);
    chunk("IEND", {});
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(out.data(), 1, out.size(), f);
    std::fclose(f);
}

// The viewer's in-memory PNG is the file writeImage writes, byte for byte.
TEST(ImageIo, EncodedPngIsTheWrittenFile) {
    const TmpDir tmp("png_memory");
    const Image img = randomImage(41, 19, 3);
    WriteOptions options;
    options.background = glm::vec3(0.1f, 0.2f, 0.3f);
    writeImage(tmp.path + "/file.png", img, options);
    std::FILE* f = std::fopen((tmp.path + "/file.png").c_str(), "rb");
    ASSERT_NE(f, nullptr);
    std::vector<unsigned char> file;
    for (int c; (c = std::fgetc(f)) != EOF;) file.push_back(static_cast<unsigned char>(c));
    std::fclose(f);
    EXPECT_EQ(encodePng(img, options.background), file);
}

// The viewer's JPEG decodes (libturbojpeg) to the composite over the background within what
// 4:2:0 quality-90 coding loses on a smooth image: mean error ≤ 2/255, max ≤ 24/255. A JPEG of
// the wrong image, rows flipped or channels swapped, errs by far more.
TEST(ImageIo, EncodedJpegDecodesToTheComposite) {
    Image img(64, 48);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            const float a = 0.5f + 0.5f * x / 63.0f;
            img.at(x, y) = glm::vec4(a * y / 47.0f, a * 0.5f, a * (1.0f - x / 63.0f), a);
        }
    const glm::vec3 bg(0.0f, 0.1f, 0.2f);
    const std::vector<unsigned char> jpeg = encodeJpeg(img, bg, 90);
    ASSERT_GT(jpeg.size(), 100u);
    tjhandle tj = tjInitDecompress();
    std::vector<unsigned char> rgb(64 * 48 * 3);
    ASSERT_EQ(tjDecompress2(tj, jpeg.data(), jpeg.size(), rgb.data(), 64, 0, 48, TJPF_RGB, 0), 0);
    tjDestroy(tj);
    double sum = 0.0, worst = 0.0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int k = 0; k < 3; ++k) {
                const glm::vec4 c = img.at(x, y);
                const double want = std::clamp(c[k] + (1.0f - c.a) * bg[k], 0.0f, 1.0f);
                const double e = std::abs(rgb[(y * 64 + x) * 3 + k] / 255.0 - want);
                sum += e;
                worst = std::max(worst, e);
            }
    EXPECT_LE(sum / (64 * 48 * 3), 2.0 / 255.0);
    EXPECT_LE(worst, 24.0 / 255.0);
}

TEST(ImageIo, ReadsGrayRgbRgbaAt8And16BitsTopRowFirst) {
    const TmpDir tmp("pngread");
    const std::string& dir = tmp.path;
    // Gray 16-bit, 1×2: top 0x1234, bottom 0xffff.
    writeRawPng(dir + "/g16.png", 1, 2, 16, 0, {0x12, 0x34, 0xff, 0xff});
    Image g = readImage(dir + "/g16.png");
    ASSERT_EQ(g.width(), 1);
    ASSERT_EQ(g.height(), 2);
    const float top = 0x1234 / 65535.0f;
    EXPECT_FLOAT_EQ(g.at(0, 0).r, top);
    EXPECT_FLOAT_EQ(g.at(0, 0).b, top);
    EXPECT_EQ(g.at(0, 0).a, 1.0f);
    EXPECT_EQ(g.at(0, 1), glm::vec4(1.0f));
    // RGB 8-bit, 2×1.
    writeRawPng(dir + "/rgb8.png", 2, 1, 8, 2, {255, 0, 51, 0, 102, 255});
    Image c = readImage(dir + "/rgb8.png");
    EXPECT_EQ(c.at(0, 0), glm::vec4(1.0f, 0.0f, 51 / 255.0f, 1.0f));
    EXPECT_EQ(c.at(1, 0), glm::vec4(0.0f, 102 / 255.0f, 1.0f, 1.0f));
    // RGBA 8-bit straight alpha → premultiplied: C = c·α.
    writeRawPng(dir + "/rgba8.png", 1, 1, 8, 6, {255, 102, 0, 51});
    const glm::vec4 p = readImage(dir + "/rgba8.png").at(0, 0);
    const float a = 51 / 255.0f;
    EXPECT_FLOAT_EQ(p.r, a);
    EXPECT_FLOAT_EQ(p.g, 102 / 255.0f * a);
    EXPECT_EQ(p.b, 0.0f);
    EXPECT_FLOAT_EQ(p.a, a);
    // RGBA 16-bit.
    writeRawPng(dir + "/rgba16.png", 1, 1, 16, 6, {0xff, 0xff, 0x80, 0x00, 0, 0, 0x80, 0x00});
    const glm::vec4 q = readImage(dir + "/rgba16.png").at(0, 0);
    const float qa = 0x8000 / 65535.0f;
    EXPECT_FLOAT_EQ(q.r, qa);
    EXPECT_FLOAT_EQ(q.g, qa * qa);
    EXPECT_FLOAT_EQ(q.a, qa);
}

TEST(ImageIo, PngWriterPutsRowZeroFirst) {
    const TmpDir tmp("pngrows");
    const std::string& dir = tmp.path;
    Image img(2, 3);
    for (int x = 0; x < 2; ++x) {
        img.at(x, 0) = glm::vec4(1, 0, 0, 1);
        img.at(x, 2) = glm::vec4(0, 0, 1, 1);
    }
    writeImage(dir + "/rows.png", img);
    const Image back = readImage(dir + "/rows.png");  // the reader is checked above
    EXPECT_EQ(back.at(0, 0), glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(back.at(1, 2), glm::vec4(0, 0, 1, 1));
    EXPECT_EQ(back.at(0, 1), glm::vec4(0, 0, 0, 1));  // transparent over the black default
}

TEST(ImageIo, ExrFloatRoundTripsExactlyWithDepth) {
    const TmpDir tmp("exrf");
    const std::string& dir = tmp.path;
    const Image img = randomImage(41, 19, 2);
    WriteOptions options;
    options.exrPixel = ExrPixel::Float;
    options.exrDepth = true;
    writeImage(dir + "/f.exr", img, options);
    const Image back = readImage(dir + "/f.exr");
    ASSERT_EQ(back.width(), img.width());
    ASSERT_EQ(back.height(), img.height());
    ASSERT_TRUE(back.hasDepth());
    EXPECT_EQ(maxAbsDifference(img, back), 0.0);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            ASSERT_EQ(back.depthAt(x, y), img.depthAt(x, y)) << x << "," << y;
}

TEST(ImageIo, ExrWithoutDepthOptionHasNoZ) {
    const TmpDir tmp("exrnoz");
    const std::string& dir = tmp.path;
    writeImage(dir + "/n.exr", randomImage(5, 4, 3));
    EXPECT_FALSE(readImage(dir + "/n.exr").hasDepth());
}

TEST(ImageIo, ExrHalfRoundTripsWithinHalfPrecision) {
    const TmpDir tmp("exrh");
    const std::string& dir = tmp.path;
    const Image img = randomImage(33, 17, 4);
    WriteOptions options;
    options.exrPixel = ExrPixel::Half;
    writeImage(dir + "/h.exr", img, options);
    const Image back = readImage(dir + "/h.exr");
    ASSERT_EQ(back.width(), img.width());
    // half has an 11-bit significand (10 stored): rounding to nearest errs by at most
    // 2^-11 relative for normal numbers; below 2^-14 (subnormal) the absolute step is 2^-24,
    // so the error is at most half of that.
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int k = 0; k < 4; ++k) {
                const float v = img.at(x, y)[k];
                const float bound =
                    std::max(std::abs(v) * std::ldexp(1.0f, -11), std::ldexp(1.0f, -25));
                ASSERT_LE(std::abs(back.at(x, y)[k] - v), bound)
                    << x << "," << y << " channel " << k << " value " << v;
            }
}

// A NaN pixel must fail a comparison: std::max would skip it and report the other pixels'
// difference, so a renderer that wrote NaN would pass every bound.
TEST(ImageIo, ComparisonsFailOnNaN) {
    Image a(4, 3), b(4, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) a.at(x, y) = b.at(x, y) = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
    b.at(1, 2) = glm::vec4(0.3f, 0.5f, 0.75f, 1.0f);
    EXPECT_NEAR(maxAbsDifference(a, b), 0.05, 1e-6);
    EXPECT_GT(psnr(a, b), 30.0);
    for (int c = 0; c < 4; ++c) {
        Image n = b;
        n.at(3, 0)[c] = std::nanf("");
        EXPECT_TRUE(std::isnan(maxAbsDifference(a, n))) << "channel " << c;
        EXPECT_TRUE(std::isnan(maxAbsDifference(n, a))) << "channel " << c;
        EXPECT_FALSE(maxAbsDifference(a, n) <= 1.0) << "channel " << c;
        EXPECT_FALSE(psnr(a, n) >= 0.0) << "channel " << c;
    }
}

TEST(ImageIo, UnknownExtensionIsRefused) {
    const TmpDir tmp("ext");
    const std::string& dir = tmp.path;
    try {
        writeImage(dir + "/a.jpg", Image(2, 2));
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("a.jpg: unknown image format; expected .png or .exr"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(writeImage(dir + "/noext", Image(2, 2)), Error);
    EXPECT_THROW(readImage(dir + "/a.tiff"), Error);
    EXPECT_TRUE(listDir(dir).empty());
}

TEST(ImageIo, FailedWritesLeaveNoFile) {
    const TmpDir tmp("fail");
    const std::string& dir = tmp.path;
    // Missing directory: names the path.
    for (const char* ext : {".png", ".exr"}) {
        const std::string path = dir + "/missing/out" + ext;
        try {
            writeImage(path, Image(3, 3));
            FAIL() << "expected an Error for " << path;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    // The target is a non-empty directory: the temporary is written, rename fails, and the
    // temporary must be gone.
    std::filesystem::create_directories(dir + "/busy.png/x");
    std::filesystem::create_directories(dir + "/busy.exr/x");
    EXPECT_THROW(writeImage(dir + "/busy.png", Image(3, 3)), Error);
    EXPECT_THROW(writeImage(dir + "/busy.exr", Image(3, 3)), Error);
    // An empty image fails inside the encoder (libpng refuses width 0) after the temporary
    // was opened.
    EXPECT_THROW(writeImage(dir + "/empty.png", Image(0, 0)), Error);
    EXPECT_EQ(listDir(dir), (std::set<std::string>{"busy.png", "busy.exr"}));
}

TEST(ImageIo, ReadErrorsAreErrors) {
    const TmpDir tmp("read");
    const std::string& dir = tmp.path;
    EXPECT_THROW(readImage(dir + "/none.png"), Error);
    EXPECT_THROW(readImage(dir + "/none.exr"), Error);
    const std::string junk = dir + "/junk.png";
    std::FILE* f = std::fopen(junk.c_str(), "wb");
    std::fputs("not a png at all", f);
    std::fclose(f);
    EXPECT_THROW(readImage(junk), Error);
    const std::string junkExr = dir + "/junk.exr";
    f = std::fopen(junkExr.c_str(), "wb");
    std::fputs("not an exr", f);
    std::fclose(f);
    EXPECT_THROW(readImage(junkExr), Error);
}

}  // namespace
}  // namespace kdswap
