// Blend kernels: contiguous row loops over glm::vec4 that the compiler turns into one packed
// multiply-add per pixel.
#include "compositor/blend.h"

#include <algorithm>

namespace kdswap::comp {

PixelView viewOf(Image& image) {
    return {image.rgba(), image.hasDepth() ? image.depth() : nullptr, 0, 0, image.width()};
}

ConstPixelView viewOf(const Image& image) {
    return {image.rgba(), image.hasDepth() ? image.depth() : nullptr, 0, 0, image.width()};
}

namespace {

template <typename View>
std::ptrdiff_t offset(const View& v, int x, int y) {
    return static_cast<std::ptrdiff_t>(y - v.y0) * v.stride + (x - v.x0);
}

// One row. Each pixel reads both inputs before it writes, so `out` may equal `f` or `b`.
void blendRow(const glm::vec4* f, const glm::vec4* b, glm::vec4* out, int n) {
    for (int i = 0; i < n; ++i) {
        const glm::vec4 front = f[i];
        const glm::vec4 back = b[i];
        out[i] = over(front, back);
    }
}

void minRow(const float* f, const float* b, float* out, int n) {
    for (int i = 0; i < n; ++i) out[i] = std::min(f[i], b[i]);
}

}  // namespace

void blendRect(ConstPixelView front, ConstPixelView back, const Rect& rect, PixelView into) {
    if (rect.empty()) return;
    const int n = rect.width();
    const bool withDepth = front.depth && back.depth && into.depth;
    for (int y = rect.y0; y < rect.y1; ++y) {
        blendRow(front.rgba + offset(front, rect.x0, y), back.rgba + offset(back, rect.x0, y),
                 into.rgba + offset(into, rect.x0, y), n);
        if (withDepth)
            minRow(front.depth + offset(front, rect.x0, y), back.depth + offset(back, rect.x0, y),
                   into.depth + offset(into, rect.x0, y), n);
    }
}

namespace {

// Transparent black (depth kNoDepth) on `rect`.
void clearRect(PixelView into, const Rect& rect) {
    if (rect.empty()) return;
    for (int y = rect.y0; y < rect.y1; ++y) {
        glm::vec4* row = into.rgba + offset(into, rect.x0, y);
        std::fill(row, row + rect.width(), glm::vec4(0.0f));
        if (into.depth) {
            float* z = into.depth + offset(into, rect.x0, y);
            std::fill(z, z + rect.width(), kNoDepth);
        }
    }
}

}  // namespace

void clearOutside(PixelView into, const Rect& outer, const Rect& inner) {
    if (outer.empty()) return;
    const Rect in = inner.intersect(outer);
    if (in.empty()) {
        clearRect(into, outer);
        return;
    }
    clearRect(into, {outer.x0, outer.y0, outer.x1, in.y0});  // above
    clearRect(into, {outer.x0, in.y1, outer.x1, outer.y1});  // below
    clearRect(into, {outer.x0, in.y0, in.x0, in.y1});        // left
    clearRect(into, {in.x1, in.y0, outer.x1, in.y1});        // right
}

}  // namespace kdswap::comp
