// Image storage and rectangles; comparison helpers for the tests.
#include "src/image.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/log.h"

namespace kdswap {

Rect Rect::intersect(const Rect& o) const {
    Rect r{std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
    if (r.empty()) return {};
    return r;
}

Rect Rect::unite(const Rect& o) const {
    if (empty()) return o.empty() ? Rect{} : o;
    if (o.empty()) return *this;
    return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
}

Image::Image(int width, int height, bool withDepth) : width_(width), height_(height) {
    KDSWAP_CHECK(width >= 0 && height >= 0);
    rgba_.assign(static_cast<std::size_t>(width) * height, glm::vec4(0.0f));
    if (withDepth) depth_.assign(static_cast<std::size_t>(width) * height, kNoDepth);
}

void Image::clear() {
    std::fill(rgba_.begin(), rgba_.end(), glm::vec4(0.0f));
    std::fill(depth_.begin(), depth_.end(), kNoDepth);
}

double meanSquaredError(const Image& a, const Image& b) {
    KDSWAP_CHECK_EQ(a.width(), b.width());
    KDSWAP_CHECK_EQ(a.height(), b.height());
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec4 d = a.rgba()[i] - b.rgba()[i];
        sum += double(d.r) * d.r + double(d.g) * d.g + double(d.b) * d.b + double(d.a) * d.a;
    }
    return n ? sum / (4.0 * n) : 0.0;
}

double maxAbsDifference(const Image& a, const Image& b) {
    KDSWAP_CHECK_EQ(a.width(), b.width());
    KDSWAP_CHECK_EQ(a.height(), b.height());
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    double m = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec4 d = glm::abs(a.rgba()[i] - b.rgba()[i]);
        for (int c = 0; c < 4; ++c) {
            // A NaN in either image is a difference no bound accepts (std::max would drop it).
            if (std::isnan(d[c])) return std::numeric_limits<double>::quiet_NaN();
            m = std::max(m, double(d[c]));
        }
    }
    return m;
}

double psnr(const Image& a, const Image& b) {
    const double mse = meanSquaredError(a, b);
    if (mse <= 0.0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(1.0 / mse);
}

Image differenceImage(const Image& a, const Image& b, float gain) {
    KDSWAP_CHECK_EQ(a.width(), b.width());
    KDSWAP_CHECK_EQ(a.height(), b.height());
    Image d(a.width(), a.height());
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec4 e = glm::abs(a.at(x, y) - b.at(x, y)) * gain;
            const float m = std::min(1.0f, std::max({e.r, e.g, e.b, e.a}));
            d.at(x, y) = glm::vec4(std::min(1.0f, e.r + e.a), std::min(1.0f, e.g), m, 1.0f);
        }
    return d;
}

}  // namespace kdswap
