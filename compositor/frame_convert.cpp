// Frame ⇄ Image conversions (contract in compositor/frame_convert.h). The half conversion is
// the kernels' (compositor/pixel_kernels.h), so that a Frame and the Image it came from agree
// with what the engine blends.
#include "compositor/frame_convert.h"

#include <algorithm>
#include <cstring>

#include "compositor/frame_clear.h"
#include "compositor/pixel_kernels.h"
#include "src/log.h"

namespace kdswap::comp {

void clearOutsideActive(Frame& image) {
    const Rect frame{0, 0, image.width, image.height};
    clearAround(image, frame, image.active.intersect(frame));
    image.active = {0, 0, image.width, image.height};
}

Frame toFrame(const Image& image, const Rect& active, PixelFormat format, bool withDepth) {
    Frame out;
    out.format = format, out.width = image.width(), out.height = image.height();
    out.active = active.intersect(image.bounds());
    const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
    out.color.resize(n * bytesPerPixel(format));
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec4 p = image.rgba()[i];
        for (int c = 0; c < 4; ++c) {
            const float v = p[c];
            if (format == PixelFormat::Rgba32f) {
                std::memcpy(out.color.data() + (4 * i + c) * 4, &v, 4);
            } else if (format == PixelFormat::Rgba16f) {
                const std::uint16_t h = floatToHalf(v);
                std::memcpy(out.color.data() + (4 * i + c) * 2, &h, 2);
            } else {
                const float s = std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f;
                out.color[4 * i + c] = static_cast<std::uint8_t>(s);
            }
        }
    }
    if (withDepth) {
        out.depth.assign(n, kNoDepth);
        if (image.hasDepth()) std::copy_n(image.depth(), n, out.depth.data());
    }
    return out;
}

void copyInto(const Image& image, const Rect& active, Frame& frame) {
    static_assert(sizeof(glm::vec4) == 16, "an Image pixel is rgba32f");
    KDSWAP_CHECK(frame.format == PixelFormat::Rgba32f);
    KDSWAP_CHECK_EQ(frame.width, image.width());
    KDSWAP_CHECK_EQ(frame.height, image.height());
    KDSWAP_CHECK(frame.depth.empty() || image.hasDepth());
    const Rect a = active.intersect(image.bounds());
    const std::size_t w = static_cast<std::size_t>(frame.width);
    for (int y = a.y0; y < a.y1 && !a.empty(); ++y) {
        const std::size_t at = y * w + a.x0;
        std::memcpy(frame.color.data() + at * 16, image.rgba() + at, a.width() * 16);
        if (!frame.depth.empty())
            std::copy_n(image.depth() + at, a.width(), frame.depth.data() + at);
    }
    frame.active = a;
}

Image toImage(const Frame& image) {
    Image out(image.width, image.height, !image.depth.empty());
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    if (image.format == PixelFormat::Rgba32f) {
        std::memcpy(out.rgba(), image.color.data(), n * 16);
        if (!image.depth.empty()) std::copy_n(image.depth.data(), n, out.depth());
        return out;
    }
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) {
            float v = 0.0f;
            if (image.format == PixelFormat::Rgba32f) {
                std::memcpy(&v, image.color.data() + (4 * i + c) * 4, 4);
            } else if (image.format == PixelFormat::Rgba16f) {
                std::uint16_t h;
                std::memcpy(&h, image.color.data() + (4 * i + c) * 2, 2);
                v = halfToFloat(h);
            } else {
                v = image.color[4 * i + c] / 255.0f;
            }
            out.rgba()[i][c] = v;
        }
    if (!image.depth.empty()) std::copy_n(image.depth.data(), n, out.depth());
    return out;
}

}  // namespace kdswap::comp
