// kdswap compare: two images read with src/image's readers, compared over RGBA.
#include "host/compare.h"

#include <algorithm>
#include <cstdio>

#include "src/image.h"
#include "src/log.h"

namespace kdswap::host {

int runCompare(const CompareOptions& o) {
    const Image a = readImage(o.a);
    const Image b = readImage(o.b);
    if (a.width() != b.width() || a.height() != b.height())
        throw Error(fmt(o.b, ": ", b.width(), "x", b.height(), "; expected the size of ", o.a, " (",
                        a.width(), "x", a.height(), ")"));
    long long over = 0;
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec4 d = glm::abs(a.rgba()[i] - b.rgba()[i]);
        over += std::max({d.r, d.g, d.b, d.a}) > o.threshold;
    }
    if (!o.diff.empty()) writeImage(o.diff, differenceImage(a, b, static_cast<float>(o.diffGain)));
    std::printf(
        "PSNR %.2f dB, max channel difference %.5f, %lld of %zu pixels differ by more "
        "than %g\n",
        psnr(a, b), maxAbsDifference(a, b), over, n, o.threshold);
    return 0;
}

}  // namespace kdswap::host
