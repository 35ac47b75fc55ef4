// Images: premultiplied RGBA float, row 0 at the top, optionally with a depth channel (view
// depth of the first opaque sample, +inf where none). Writers choose the format by the file
// extension (.png: 8-bit over a background; .exr: half or float RGBA, optional Z) and write to
// a temporary file that is renamed into place, so a failure never leaves half a file.
// Comparison helpers serve the tests.
#pragma once

#include <cstddef>
#include <glm/glm.hpp>
#include <limits>
#include <string>
#include <vector>

namespace kdswap {

// Half-open pixel rectangle [x0, x1) × [y0, y1), y down.
struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    int width() const { return x1 > x0 ? x1 - x0 : 0; }
    int height() const { return y1 > y0 ? y1 - y0 : 0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    long long area() const { return static_cast<long long>(width()) * height(); }
    Rect intersect(const Rect& o) const;
    Rect unite(const Rect& o) const;  // bounding rectangle; an empty operand is ignored
    bool operator==(const Rect& o) const {
        return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1;
    }
};

constexpr float kNoDepth = std::numeric_limits<float>::infinity();

class Image {
  public:
    Image() = default;
    Image(int width, int height, bool withDepth = false);

    int width() const { return width_; }
    int height() const { return height_; }
    Rect bounds() const { return {0, 0, width_, height_}; }
    bool hasDepth() const { return !depth_.empty(); }

    glm::vec4& at(int x, int y) { return rgba_[index(x, y)]; }
    const glm::vec4& at(int x, int y) const { return rgba_[index(x, y)]; }
    float& depthAt(int x, int y) { return depth_[index(x, y)]; }
    float depthAt(int x, int y) const { return depth_[index(x, y)]; }

    glm::vec4* rgba() { return rgba_.data(); }
    const glm::vec4* rgba() const { return rgba_.data(); }
    float* depth() { return depth_.data(); }
    const float* depth() const { return depth_.data(); }

    // Sets every pixel to transparent black (and depth to kNoDepth).
    void clear();

  private:
    std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width_ + x; }

    int width_ = 0;
    int height_ = 0;
    std::vector<glm::vec4> rgba_;
    std::vector<float> depth_;
};

// Premultiplied over, front onto back: C = Cf + (1 − αf)·Cb (the one definition; the
// compositor's vector kernels implement the same formula).
inline glm::vec4 over(const glm::vec4& front, const glm::vec4& back) {
    return front + (1.0f - front.a) * back;
}

enum class ExrPixel { Half, Float };

struct WriteOptions {
    glm::vec3 background{0.0f};  // PNG only: the image is composited over it
    ExrPixel exrPixel = ExrPixel::Float;
    bool exrDepth = false;  // write the Z channel (needs image.hasDepth())
};

// Writes by extension (.png or .exr; anything else throws kdswap::Error) via a temporary
// file renamed into place.
void writeImage(const std::string& path, const Image& image, const WriteOptions& options = {});
// In memory, for the viewer: 8-bit RGB over `background` as a PNG (libpng, fast deflate) or a
// JPEG (libturbojpeg, 4:2:0, `quality` 1–100). Throw kdswap::Error on an encoder failure.
std::vector<unsigned char> encodePng(const Image& image, const glm::vec3& background);
std::vector<unsigned char> encodeJpeg(const Image& image, const glm::vec3& background, int quality);
// 8-bit RGB over `background`, rows top to bottom, as PNG and JPEG encode it (the window's).
std::vector<unsigned char> encodeRgb8(const Image& image, const glm::vec3& background);
// Reads a PNG (as straight RGBA8 → premultiplied float) or an EXR (RGBA, and Z if present).
Image readImage(const std::string& path);

// Comparisons over RGBA channels, images of equal size. A NaN in either image makes each of
// them NaN, which fails every bound (`d <= bound`, `psnr >= floor`).
double meanSquaredError(const Image& a, const Image& b);
double maxAbsDifference(const Image& a, const Image& b);
// PSNR in dB for a peak value of 1; +inf for identical images.
double psnr(const Image& a, const Image& b);
// |a − b| per channel scaled by `gain`, opaque, for failure reports.
Image differenceImage(const Image& a, const Image& b, float gain);

}  // namespace kdswap
